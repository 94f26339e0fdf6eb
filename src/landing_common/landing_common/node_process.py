"""A node as its own process: rclpy started without its signal handlers (they would shut the context down under
callbacks still publishing: "publisher's context is invalid"), the node spun until a stop is asked for, then
destroyed before ROS shuts down. Exit 0 when stopped, 2 when the node refused to start.

The teardown is given `teardown_timeout` seconds, then the process exits anyway, saying so: once, with its
orchestrator killed, a node's teardown never returned (the middleware waiting on peers that were going too), and
nothing was left to kill it."""
from __future__ import annotations

import os
import sys
import threading
from typing import Callable

import rclpy
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.signals import SignalHandlerOptions

from .signals import stop_on_signals


def run_node(name: str, make_node: Callable[[], Node], refusals: tuple[type[Exception], ...], args=None,
             stop: threading.Event | None = None, at_stop: Callable[[Node], None] | None = None,
             teardown_timeout: float = 3.0) -> int:
    """Run make_node() until stop is set (SIGINT or SIGTERM, taken within 0.1 s); a refusal (a bad parameter, a
    port in use) is printed with the node's name. The teardown's bound is below the orchestrator's 5 s grace."""
    stop = stop or stop_on_signals()
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    try:
        node = make_node()
    except refusals as exc:
        print(f'{name}: cannot start: {exc}', flush=True)
        rclpy.try_shutdown()
        return 2
    executor = SingleThreadedExecutor()
    executor.add_node(node)
    try:
        while rclpy.ok() and not stop.is_set():
            executor.spin_once(timeout_sec=0.1)
    except ExternalShutdownException:
        pass
    finally:
        _exit_if_stuck(name, teardown_timeout)
        if at_stop is not None:
            at_stop(node)
        executor.remove_node(node)
        node.destroy_node()
        executor.shutdown(timeout_sec=1.0)  # its guard conditions now, not in a __del__ after ROS is shut down
        rclpy.try_shutdown()
    return 0


def _exit_if_stuck(name: str, timeout: float) -> None:
    """Exit the process, with a line saying why, if it is still here timeout seconds from now."""
    def exit_now() -> None:
        print(f'{name}: the teardown did not finish within {timeout:g} s: exiting without it', flush=True)
        sys.stdout.flush()
        os._exit(1)
    timer = threading.Timer(timeout, exit_now)
    timer.daemon = True
    timer.start()
