"""A node process whose teardown hangs still exits, within its bound, saying so: with its orchestrator gone (killed,
not stopping it), nothing else would ever end it."""
import os
import subprocess
import sys

from landing_common.testing import process_domain_id

HANGING_TEARDOWN = '''
import threading
import rclpy
from landing_common.node_process import run_node
stop = threading.Event()
stop.set()
run_node('hanging', lambda: rclpy.create_node('hanging'), (), stop=stop,
         at_stop=lambda node: threading.Event().wait(), teardown_timeout=0.5)
'''


def test_a_teardown_that_never_returns_ends_the_process_with_a_reason():
    env = {**os.environ, 'ROS_DOMAIN_ID': str(process_domain_id(11))}
    done = subprocess.run([sys.executable, '-c', HANGING_TEARDOWN], env=env, capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 1, done.stderr
    assert 'hanging: the teardown did not finish within 0.5 s' in done.stdout
