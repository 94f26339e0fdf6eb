"""The main job end to end: aruco_pose as its own process over DDS, fed a rendered approach, checked against truth."""
import json
import os
import subprocess

from conftest import WORKSPACE, installed


def test_demo_estimates_the_approach_within_tolerance(tmp_path, domain_id):
    run = subprocess.run([installed('landing_bringup', 'pose_demo'), '--seconds', '3.5', '--rate', '10',
                          '--runs-dir', str(tmp_path), '--domain-id', str(domain_id)],
                         capture_output=True, text=True, timeout=180, cwd=WORKSPACE)
    assert run.returncode == 0, run.stdout + run.stderr
    reports = list(tmp_path.glob('pose_demo-*/report.json'))
    assert len(reports) == 1
    report = json.loads(reports[0].read_text())
    summary = report['summary']
    assert summary['frames'] == 35 and summary['visible'] >= 20
    assert summary['detection_rate'] >= 0.9 and summary['gross_errors'] == 0
    assert summary['median_error_pct_of_range'] < 1.5
    bottom = [f for f in report['frames'] if f['camera'] == 'bottom' and f['error_m'] is not None]
    assert bottom and max(f['error_m'] for f in bottom) < 0.02
    assert (reports[0].parent / 'aruco_pose.log').read_text().count('pad ') == 1


def test_a_node_that_cannot_start_stops_the_demo_with_its_reason(tmp_path, domain_id):
    bad_pad = tmp_path / 'pad.yaml'
    bad_pad.write_text('dictionary: DICT_ARUCO_ORIGINAL\nmarkers: [{id: 1, size: -0.1}]\n')
    run = subprocess.run([installed('landing_bringup', 'pose_demo'), '--pad-file', str(bad_pad),
                          '--runs-dir', str(tmp_path), '--domain-id', str(domain_id)],
                         capture_output=True, text=True, timeout=60, cwd=WORKSPACE)
    assert run.returncode == 2
    assert 'markers[0].size: must be > 0' in run.stderr


def test_the_node_refuses_a_bad_parameter_by_name(tmp_path, domain_id):
    params = tmp_path / 'landing.yaml'
    params.write_text('aruco_pose:\n  ros__parameters:\n    corner_sigma_px: -1.0\n')
    run = subprocess.run([installed('aruco_pose', 'aruco_pose_node'), '--ros-args', '--params-file', str(params)],
                         capture_output=True, text=True, timeout=60,
                         env={**os.environ, 'ROS_DOMAIN_ID': str(domain_id)})
    assert run.returncode == 2
    assert 'corner_sigma_px' in run.stdout + run.stderr
