"""bench_sim's figures: what counts as landed and unsafe, time per phase that adds up to the landing time, and a
small lockstep campaign end to end."""
import json

import pytest

from landing_bench import bench_sim
from landing_bench.bench_sim import as_trial, worth_keeping
from landing_bench.campaign import summarise, write_plots


def _summary(code, error, phases, unsafe=()):
    time = phases[-1][0] - phases[1][0] if code == 0 else None
    return {'outcome': 'landed' if code == 0 else 'timeout', 'exit_code': code, 'landing_error_m': error,
            'time_s': time, 'unsafe': list(unsafe), 'phases': phases, 'scenario': {'seed': len(phases)}}


def test_phase_times_are_per_landed_run_and_sum_to_its_time():
    trials = [as_trial(s) for s in (
        _summary(0, 0.01, [(0, 'idle'), (4, 'approach'), (6, 'align'), (8, 'descend'), (10, 'landed')]),
        _summary(0, 0.03, [(0, 'idle'), (3, 'approach'), (5, 'align'), (6, 'relocate'), (9, 'align'),
                           (10, 'descend'), (13, 'landed')]),
        _summary(1, None, [(0, 'idle'), (3, 'search'), (63, 'aborted')]))]
    table = summarise(trials)
    assert (table['runs'], table['landed'], table['unsafe']) == (3, 2, 0)
    assert table['success_rate'] == pytest.approx(2 / 3)
    assert table['error_m']['mean'] == pytest.approx(0.02) and table['error_m']['max'] == pytest.approx(0.03)
    assert table['time_s']['mean'] == pytest.approx(8.0)
    assert table['phase_mean_s'] == pytest.approx({'approach': 2.0, 'align': 2.0, 'relocate': 1.5, 'descend': 2.5})
    assert sum(table['phase_mean_s'].values()) == pytest.approx(table['time_s']['mean'])
    assert [t['outcome'] for t in trials] == ['landed', 'landed', 'timeout'] and trials[2]['scenario'] == {'seed': 3}


def test_an_unsafe_event_or_a_run_without_a_report_counts_as_unsafe():
    trials = [as_trial(_summary(0, 0.3, [(0, 'idle'), (1, 'descend'), (3, 'landed')],
                                ['touched down 0.30 m from the pad centre'])), as_trial({'exit_code': 3})]
    table = summarise(trials)
    assert table['unsafe'] == 2 and table['unsafe_events'] == [['touched down 0.30 m from the pad centre'],
                                                                ['no report']]


def test_the_run_folders_kept_are_those_that_failed_were_unsafe_or_landed_off_the_mark():
    assert not worth_keeping({'exit_code': 0, 'landing_error_m': 0.02, 'unsafe': []}, 0.04)
    assert worth_keeping({'exit_code': 0, 'landing_error_m': 0.055, 'unsafe': []}, 0.04)
    assert worth_keeping({'exit_code': 0, 'landing_error_m': 0.01, 'unsafe': ['touched the ground']}, 0.04)
    assert worth_keeping({'exit_code': 1, 'landing_error_m': None}, 0.04)


def test_a_lockstep_campaign_lands_and_reports_every_trial(tmp_path, capsys):
    out = tmp_path / 'bench_sim.json'
    assert bench_sim.main(['--lockstep', '--families', 'calm', '--paper-runs', '2', '--random-runs', '0',
                           '--workers', '2', '--out', str(out)]) == 0
    data = json.loads(out.read_text())
    trials = data['trials']["calm: paper's start"]
    assert [t['outcome'] for t in trials] == ['landed', 'landed'] and all(t['error_m'] < 0.05 for t in trials)
    assert data['sets']["calm: paper's start"]['phase_s']['descend']
    assert (tmp_path / 'bench_sim_plots' / 'phases.png').stat().st_size > 10_000
    assert 'calm: paper' in capsys.readouterr().out


def test_the_plots_of_a_campaign_where_nothing_landed_are_written_all_the_same(tmp_path):
    trials = {'calm: random starts': [as_trial({'exit_code': 3})]}
    sets = {name: summarise(ts) for name, ts in trials.items()}
    paths = write_plots(sets, trials, tmp_path, {'error_m': 0.06})
    assert all(p.stat().st_size > 5_000 for p in paths)
