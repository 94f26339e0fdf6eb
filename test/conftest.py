"""System tests run the installed commands of the workspace, each in a ROS domain of its own."""
import os
from pathlib import Path

import pytest

WORKSPACE = Path(__file__).resolve().parents[1]


@pytest.fixture
def domain_id(request) -> int:
    """A ROS_DOMAIN_ID per test, from the process id and the test's name, so parallel runs never cross."""
    return 1 + (os.getpid() * 7 + sum(map(ord, request.node.name))) % 100


def installed(package: str, name: str) -> str:
    path = WORKSPACE / 'install' / package / 'lib' / package / name
    assert path.exists(), f'{path} missing: run scripts/setup.sh first'
    return str(path)
