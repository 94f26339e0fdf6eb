"""The campaign engine on real Dask workers: order kept, failures kept, the interval, and a small closed-loop
campaign end to end (table, JSON with every trial, plots)."""
import json
import math

import pytest

from landing_bench import bench_landing
from landing_bench.campaign import Campaign, wilson


def test_the_wilson_interval_matches_its_published_values():
    assert wilson(10, 10) == pytest.approx((0.7225, 1.0), abs=1e-4)   # the paper's 10 of 10
    assert wilson(0, 10) == pytest.approx((0.0, 0.2775), abs=1e-4)
    assert wilson(50, 100) == pytest.approx((0.4038, 0.5962), abs=1e-4)
    assert wilson(0, 0) == (0.0, 1.0)


def test_trials_come_back_in_order_and_one_that_raises_is_kept_as_a_failure():
    with Campaign(workers=2) as campaign:
        assert campaign.workers == 2
        results = campaign.map(math.sqrt, [4.0, -1.0, 9.0, 16.0], 'sqrt')
    assert results[0] == 2.0 and results[2:] == [3.0, 4.0]
    assert results[1] == {'failed': 'ValueError: math domain error'}


def test_a_small_closed_loop_campaign_writes_its_table_trials_and_plots(tmp_path, capsys):
    out = tmp_path / 'bench_landing.json'
    assert bench_landing.main(['--runs', '4', '--paper-runs', '2', '--families', 'calm', '--workers', '2',
                               '--out', str(out)]) == 0
    data = json.loads(out.read_text())
    sets = data['sets']
    assert [len(v) for v in data['trials'].values()] == [4, 2, 2] and data['workers'] == 2
    paper = sets["calm: paper's start"]
    assert paper['landed'] == 2 and paper['success_ci95'][1] == 1.0 and paper['error_m']['max'] < 0.06
    assert all(t['touchdown'] is not None for t in data['trials']["calm: paper's start"])
    assert 'calm: random starts' in capsys.readouterr().out
    for name in ('errors.png', 'touchdowns.png', 'phases.png'):
        assert (tmp_path / 'bench_landing_plots' / name).stat().st_size > 10_000
