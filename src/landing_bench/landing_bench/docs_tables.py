"""Writes the tables of the docs from their sources, so a page shows what was measured or declared and nothing
typed by hand: a benchmark's table from the JSON it wrote, a node's parameter table from its config dataclass.

  <!-- table BENCH: FILE.json -->        (FILE relative to the page, or FILE.json.gz; rendered by the benchmark's
  <!-- end table -->                       own table function)
  <!-- parameters NODE -->               (every parameter NODE declares: default, unit, range, live, meaning)
  <!-- end parameters -->

  docs_tables docs/results.md docs/nodes.md            # rewrite every table from its source
  docs_tables docs/results.md docs/nodes.md --check    # exit 1, naming the tables, if a page is not what they give
"""
from __future__ import annotations

import argparse
import gzip
import importlib
import json
import re
import sys
from pathlib import Path
from typing import Callable

from landing_common.parameters import markdown_table

# Each benchmark's table function: from the JSON the benchmark writes to the text it prints.
TABLES = {
    'bench_aruco': 'landing_bench.bench_aruco:table',
    'bench_driver': 'landing_bench.bench_driver:table',
    'bench_dds': 'landing_bench.bench_dds:table',
    'bench_ekf': 'landing_bench.bench_ekf:table',
    'bench_landing': 'landing_bench.campaign:report_table',
    'bench_sim': 'landing_bench.campaign:report_table',
    'bench_link': 'landing_bench.bench_link:table',
    'bench_replay': 'landing_bench.bench_replay:table',
    'bench_search_view': 'landing_bench.bench_search_view:table',
    'bench_blur': 'landing_bench.bench_blur:table',
}
# Each node's parameters: its specs, from the config dataclasses that are their one source.
PARAMETERS = {
    'ardrone_driver': 'ardrone_driver.parameters:parameter_specs',
    'aruco_pose': 'aruco_pose.stream:parameter_specs',
    'landing_ekf': 'landing_ekf.inputs:parameter_specs',
    'landing_controller': 'landing_controller.parameters:parameter_specs',
    'ardrone_sim': 'ardrone_sim.build:parameter_specs',
}
BLOCK = re.compile(r'(<!-- table (\S+): (\S+) -->\n)(.*?)(<!-- end table -->)', re.S)
PARAMETER_BLOCK = re.compile(r'(<!-- parameters (\S+) -->\n)(.*?)(<!-- end parameters -->)', re.S)


class PageError(ValueError):
    """A block that names no known benchmark or node, or a JSON file that is missing or does not parse."""


def _load(where: str) -> Callable:
    module, name = where.split(':')
    return getattr(importlib.import_module(module), name)


def table_function(bench: str) -> Callable[[dict], str]:
    """The table function of a benchmark named in a page's block."""
    if bench not in TABLES:
        raise PageError(f'unknown benchmark {bench!r} (known: {", ".join(TABLES)})')
    return _load(TABLES[bench])


def parameter_table(node: str) -> str:
    """The parameter table of a node named in a page's block."""
    if node not in PARAMETERS:
        raise PageError(f'unknown node {node!r} (known: {", ".join(PARAMETERS)})')
    return markdown_table(_load(PARAMETERS[node])())


def render(page: Path) -> tuple[str, list[str]]:
    """The page with every table rendered from its source, and the names of the tables that changed."""
    text, changed = page.read_text(), []

    def block(match: re.Match) -> str:
        opening, bench, source, old, closing = match.groups()
        make_table, path = table_function(bench), page.parent / source
        try:
            data = json.loads(gzip.decompress(path.read_bytes()) if path.suffix == '.gz' else path.read_text())
        except (OSError, ValueError) as exc:
            raise PageError(f'{page}: table {bench}: {path}: {exc}') from exc
        new = '```\n' + make_table(data) + '\n```\n'
        if new != old:
            changed.append(f'{bench} ({source})')
        return opening + new + closing

    def parameters(match: re.Match) -> str:
        opening, node, old, closing = match.groups()
        new = parameter_table(node) + '\n'
        if new != old:
            changed.append(f'parameters of {node}')
        return opening + new + closing

    rendered = PARAMETER_BLOCK.sub(parameters, BLOCK.sub(block, text))
    return rendered, changed


def main(argv=None) -> int:
    """The docs_tables command; exit code 1 when --check finds a difference, 2 for a bad block or file."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('pages', type=Path, nargs='+', help='the pages (docs/results.md, docs/nodes.md)')
    parser.add_argument('--check', action='store_true', help='only say whether each page is what its sources give')
    args = parser.parse_args(argv)
    differ = []
    for page in args.pages:
        try:
            rendered, changed = render(page)
        except (PageError, OSError) as exc:
            print(f'docs_tables: {exc}', file=sys.stderr)
            return 2
        if changed and args.check:
            differ.append(f'{page}: {", ".join(changed)}')
        elif not args.check:
            page.write_text(rendered)
            print(f'{page}: {len(changed)} table(s) rewritten' + (f': {", ".join(changed)}' if changed else ''))
    if differ:
        print('docs_tables: not what the sources give (run docs_tables without --check): ' + '; '.join(differ),
              file=sys.stderr)
        return 1
    if args.check:
        print('every table is what its source gives')
    return 0


if __name__ == '__main__':
    sys.exit(main())
