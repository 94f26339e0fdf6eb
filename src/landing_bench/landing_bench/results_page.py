"""Writes the benchmarks' tables into a results page from the JSON files they wrote, so the page shows what was
measured and nothing typed by hand. A table is a block of the page between

  <!-- table BENCH: FILE.json -->
  <!-- end table -->

(FILE relative to the page); each is rendered by that benchmark's own table function from the file.

  bench_results docs/results.md            # rewrite every table from its JSON
  bench_results docs/results.md --check    # exit 1, naming the tables, if the page is not what its JSON gives
"""
from __future__ import annotations

import argparse
import importlib
import json
import re
import sys
from pathlib import Path
from typing import Callable

# Each benchmark's table function: from the JSON the benchmark writes to the text it prints.
TABLES = {
    'bench_aruco': 'landing_bench.bench_aruco:table',
    'bench_driver': 'landing_bench.bench_driver:table',
    'bench_dds': 'landing_bench.bench_dds:table',
    'bench_ekf': 'landing_ekf.bench:table',
    'bench_landing': 'landing_bench.campaign:report_table',
    'bench_sim': 'landing_bench.campaign:report_table',
    'bench_replay': 'landing_bench.bench_replay:table',
    'bench_search_view': 'landing_bench.bench_search_view:table',
}
BLOCK = re.compile(r'(<!-- table (\S+): (\S+) -->\n)(.*?)(<!-- end table -->)', re.S)


class PageError(ValueError):
    """A table block that names no known benchmark, or a JSON file that is missing or does not parse."""


def table_function(bench: str) -> Callable[[dict], str]:
    """The table function of a benchmark named in a page's block."""
    if bench not in TABLES:
        raise PageError(f'unknown benchmark {bench!r} (known: {", ".join(TABLES)})')
    module, name = TABLES[bench].split(':')
    return getattr(importlib.import_module(module), name)


def render(page: Path) -> tuple[str, list[str]]:
    """The page with every table rendered from its JSON, and the names of the tables that changed."""
    text, changed = page.read_text(), []

    def block(match: re.Match) -> str:
        opening, bench, source, old, closing = match.groups()
        make_table, path = table_function(bench), page.parent / source
        try:
            data = json.loads(path.read_text())
        except (OSError, ValueError) as exc:
            raise PageError(f'{page}: table {bench}: {path}: {exc}') from exc
        new = '```\n' + make_table(data) + '\n```\n'
        if new != old:
            changed.append(f'{bench} ({source})')
        return opening + new + closing

    rendered = BLOCK.sub(block, text)
    return rendered, changed


def main(argv=None) -> int:
    """The bench_results command; exit code 1 when --check finds a difference, 2 for a bad block or file."""
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument('page', type=Path, help='the results page (docs/results.md)')
    parser.add_argument('--check', action='store_true', help='only say whether the page is what its JSON gives')
    args = parser.parse_args(argv)
    try:
        rendered, changed = render(args.page)
    except (PageError, OSError) as exc:
        print(f'bench_results: {exc}', file=sys.stderr)
        return 2
    if args.check:
        if changed:
            print(f'bench_results: {args.page} differs from its JSON in: {", ".join(changed)} '
                  f'(run bench_results {args.page})', file=sys.stderr)
            return 1
        print(f'{args.page}: every table is what its JSON gives')
        return 0
    args.page.write_text(rendered)
    print(f'{args.page}: {len(changed)} table(s) rewritten' + (f': {", ".join(changed)}' if changed else ''))
    return 0


if __name__ == '__main__':
    sys.exit(main())
