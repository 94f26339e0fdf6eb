"""The results page is written from the benchmarks' JSON: a table block is rendered by its benchmark's own table
function, --check fails on a page that differs from its JSON, and a bad block or file is refused by name. Also
bench_dds end to end: its JSON and its table (it once ran a module that had moved, and nothing noticed)."""
import json
import os

from landing_bench.bench_dds import main as bench_dds
from landing_bench.bench_dds import table as dds_table
from landing_bench.docs_tables import main


def _page(tmp_path, body: str):
    page = tmp_path / 'results.md'
    page.write_text('# Results\n\nDDS:\n\n<!-- table bench_dds: results/bench_dds.json -->\n' + body +
                    '<!-- end table -->\n\nThe end.\n')
    return page


def test_bench_dds_writes_json_its_table_reads_and_the_page_is_rendered_from_it(tmp_path, capsys):
    out = tmp_path / 'results' / 'bench_dds.json'
    domain = 1 + (os.getpid() * 13) % 100
    assert bench_dds(['--count', '30', '--domain-id', str(domain), '--out', str(out)]) == 0
    data = json.loads(out.read_text())
    assert data['results']['config/fastdds.xml']['received'] >= 15  # best effort, on a machine maybe busy
    page = _page(tmp_path, '```\nold figures typed by hand\n```\n')
    assert main([str(page), '--check']) == 1
    assert 'bench_dds (results/bench_dds.json)' in capsys.readouterr().err
    assert main([str(page)]) == 0
    text = page.read_text()
    assert '```\n' + dds_table(data) + '\n```\n<!-- end table -->' in text
    assert text.startswith('# Results\n\nDDS:\n') and text.endswith('\n\nThe end.\n')
    assert main([str(page), '--check']) == 0


def test_a_block_of_an_unknown_benchmark_or_a_missing_file_is_refused_by_name(tmp_path, capsys):
    page = tmp_path / 'results.md'
    page.write_text('<!-- table bench_nothing: x.json -->\n<!-- end table -->\n')
    assert main([str(page)]) == 2
    assert "unknown benchmark 'bench_nothing'" in capsys.readouterr().err
    page = _page(tmp_path, '')
    assert main([str(page), '--check']) == 2
    assert 'bench_dds.json' in capsys.readouterr().err
    assert page.read_text().count('<!-- end table -->') == 1
