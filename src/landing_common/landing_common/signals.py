"""Ctrl-C (SIGINT) and SIGTERM as a request to stop, from a process's first line on. The handler only sets a flag:
an exception raised wherever the signal lands (in an import, a node's constructor, or rclpy's C++ taking a message:
'Unable to convert call argument') would end the process with a traceback and a non-zero exit."""
from __future__ import annotations

import signal
import threading


def stop_on_signals() -> threading.Event:
    """An event set by SIGINT or SIGTERM, both handled from now on (also when the shell started us with SIGINT
    ignored, as a background job)."""
    stop = threading.Event()
    for number in (signal.SIGINT, signal.SIGTERM):
        signal.signal(number, lambda *_: stop.set())
    return stop
