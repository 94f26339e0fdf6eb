"""Where the real AR.Drone captures are (../shared/fixtures/ardrone beside the workspace)."""
from pathlib import Path

import pytest


def _fixtures() -> Path:
    for parent in Path(__file__).resolve().parents:
        candidate = parent / 'shared' / 'fixtures' / 'ardrone'
        if candidate.is_dir():
            return candidate
    raise RuntimeError('../shared/fixtures/ardrone not found beside the workspace')


@pytest.fixture(scope='session')
def captures() -> Path:
    return _fixtures()
