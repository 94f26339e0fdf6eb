"""The blur limit the approach keeps to: a pitching drone's marker 2.5 m away stops reading well before 0.5 rad/s."""
import json

import pytest

from landing_bench.bench_blur import limits, main


def test_a_fast_pitch_smears_the_far_marker_past_reading(tmp_path):
    out = tmp_path / 'blur.json'
    assert main(['--axes', 'pitch', '--rates', '0', '0.5', '--distances', '2.5', '--frames', '4', '--out',
                 str(out)]) == 0
    data = json.loads(out.read_text())
    read = {c['rate']: 0 for c in data['cells']}
    for c in data['cells']:
        read[c['rate']] += c['detected']
    assert read[0.0] >= 6 and read[0.5] <= 1, read
    assert data['limits'] == {'pitch': None}


def test_the_limit_is_the_last_rate_every_distance_still_reads_at():
    def cell(rate, distance, detected):
        return {'axis': 'yaw', 'rate': rate, 'distance_m': distance, 'gain': 1.0, 'frames': 10,
                'detected': detected}
    cells = [cell(0.0, 2.0, 10), cell(0.0, 3.0, 8), cell(0.1, 2.0, 10), cell(0.1, 3.0, 8),
             cell(0.2, 2.0, 10), cell(0.2, 3.0, 7), cell(0.3, 2.0, 10), cell(0.3, 3.0, 8)]
    assert limits(cells) == {'yaw': 0.1}  # 7 of 10 is under 90 % of 8; a later recovery does not count


def test_rates_must_start_from_the_still_drone(tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_:
        main(['--rates', '0.1', '0.2', '--out', str(tmp_path / 'x.json')])
    assert exit_.value.code == 2 and '--rates must start with 0' in capsys.readouterr().err
