"""What the packages' node tests share: waiting on a condition (never a sleep standing in for one) and setting a
parameter the way `ros2 param set` does, over the node's parameter service."""
from __future__ import annotations

import time
from typing import Any, Callable

from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient


def wait_until(condition: Callable[[], Any], timeout: float = 10.0, poll: float = 0.02) -> bool:
    """True once condition() holds, polled every poll s; False when timeout s pass first."""
    end = time.monotonic() + timeout
    while not condition():
        if time.monotonic() > end:
            return False
        time.sleep(poll)
    return True


def set_parameter(client: AsyncParameterClient, name: str, value: Any, timeout: float = 10.0) -> tuple[bool, str]:
    """(successful, reason) of setting name to value on the client's node, as `ros2 param set` reports them."""
    future = client.set_parameters([Parameter(name, value=value)])
    if not wait_until(future.done, timeout):
        raise TimeoutError(f'no answer to setting {name}')
    result = future.result().results[0]
    return result.successful, result.reason
