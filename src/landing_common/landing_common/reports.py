"""How a benchmark ends: its table printed, and its data written as the JSON that docs_tables renders the same table
from (docs/results/), so the page and the terminal never disagree."""
from __future__ import annotations

import json
from pathlib import Path
from typing import Callable


def print_and_write(data: dict, table: Callable[[dict], str], out: str | Path) -> Path:
    """Print table(data) and write data to out as JSON (parents made); the path written."""
    data = json.loads(json.dumps(data, default=str))  # as a reader of the file will see it (paths as strings)
    print(table(data))
    path = Path(out)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=1))
    print(f'written {path}')
    return path
