"""Where the real AR.Drone captures are: test/fixtures/ardrone of the workspace that holds this package."""
from pathlib import Path

import pytest


def _fixtures() -> Path:
    for parent in Path(__file__).resolve().parents:
        candidate = parent / 'test' / 'fixtures' / 'ardrone'
        if (parent / 'config' / 'pads').is_dir() and candidate.is_dir():
            return candidate
    raise RuntimeError(f'test/fixtures/ardrone not found in a workspace above {__file__}')


@pytest.fixture(scope='session')
def captures() -> Path:
    return _fixtures()
