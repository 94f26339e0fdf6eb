"""A ROS domain of this test process's own, and the environment the recorder and player processes run in."""
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))  # bags.py


@pytest.fixture(scope='session')
def domain_id() -> int:
    return int(os.environ.get('TEST_ROS_DOMAIN_ID', 1 + (os.getpid() * 3) % 100))


@pytest.fixture
def process_env(domain_id) -> dict:
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id), PYTHONUNBUFFERED='1')
    for parent in Path(__file__).resolve().parents:
        if (parent / 'config' / 'fastdds.xml').is_file():
            env['FASTRTPS_DEFAULT_PROFILES_FILE'] = env['FASTDDS_DEFAULT_PROFILES_FILE'] = str(
                parent / 'config' / 'fastdds.xml')
            break
    return env
