"""System tests run the installed commands of the workspace, each in a ROS domain of its own."""
import os
from pathlib import Path

import pytest

WORKSPACE = Path(__file__).resolve().parents[1]
# Run from a shell that sourced scripts/env.sh (ROS_DOMAIN_ID=42), a land started without --domain-id would join the
# user's graph there; each test picks its own domain instead, and land without one claims a free one.
os.environ.pop('ROS_DOMAIN_ID', None)
os.environ.pop('LANDING_DEFAULT_DOMAIN', None)


@pytest.fixture
def domain_id(request) -> int:
    """A ROS_DOMAIN_ID per test, from the process id and the test's name, so parallel runs never cross."""
    return 1 + (os.getpid() * 7 + sum(map(ord, request.node.name))) % 100


def installed(package: str, name: str) -> str:
    path = WORKSPACE / 'install' / package / 'lib' / package / name
    assert path.exists(), f'{path} missing: run scripts/setup.sh first'
    return str(path)
