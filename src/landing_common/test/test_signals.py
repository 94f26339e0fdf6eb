"""SIGINT and SIGTERM only set the stop flag: no exception lands wherever the process was."""
import os
import signal

import pytest

from landing_common.signals import stop_on_signals


@pytest.fixture
def handlers():
    saved = {n: signal.getsignal(n) for n in (signal.SIGINT, signal.SIGTERM)}
    yield
    for number, handler in saved.items():
        signal.signal(number, handler)


@pytest.mark.parametrize('number', [signal.SIGINT, signal.SIGTERM])
def test_a_signal_sets_the_flag_and_raises_nothing(handlers, number):
    stop = stop_on_signals()
    assert not stop.is_set()
    os.kill(os.getpid(), number)  # delivered to this thread before kill returns to Python code
    assert stop.is_set()
