"""Shared test fixtures: where the workspace's config and test/fixtures are, and a ROS domain of this run's own."""
import os
from pathlib import Path

import pytest


def _workspace() -> Path:
    for parent in Path(__file__).resolve().parents:
        if (parent / 'config' / 'pads').is_dir():
            return parent
    raise RuntimeError('workspace root (with config/pads) not found above ' + __file__)


WORKSPACE = _workspace()


@pytest.fixture(scope='session')
def config_dir() -> Path:
    return WORKSPACE / 'config'


@pytest.fixture(scope='session')
def fixtures_dir() -> Path:
    path = WORKSPACE / 'test' / 'fixtures'
    assert path.is_dir(), f'the real-data fixtures are missing from the workspace: {path}'
    return path


@pytest.fixture(scope='session')
def domain_id() -> int:
    """A ROS_DOMAIN_ID for this test process, so parallel runs never see each other's traffic."""
    return int(os.environ.get('TEST_ROS_DOMAIN_ID', 1 + os.getpid() % 100))
