"""What the packages' node tests share: nodes spun in a context of their own, waiting on a condition (never a sleep
standing in for one), and setting a parameter the way `ros2 param set` does, over the node's parameter service."""
from __future__ import annotations

import os
import threading
import time
from contextlib import contextmanager
from typing import Any, Callable, Iterator

import rclpy
from rclpy.context import Context
from rclpy.executors import SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.parameter_client import AsyncParameterClient


def process_domain_id(salt: int = 1) -> int:
    """A ROS_DOMAIN_ID for this test process (TEST_ROS_DOMAIN_ID when set), so parallel runs never hear each other;
    salt spreads the packages' suites over different domains."""
    return int(os.environ.get('TEST_ROS_DOMAIN_ID', 1 + (os.getpid() * salt) % 100))


def peer_node(context: Context) -> Node:
    """The node whose publishers and subscribers stand in for the rest of the graph."""
    return rclpy.create_node('peer', context=context)


@contextmanager
def spun_nodes(domain_id: int, *makers: Callable[[Context], Node]) -> Iterator[list[Node]]:
    """The nodes makers(context) build, in a context of their own on domain_id, spun by one executor on a
    background thread; executor, nodes and context shut down on leaving, whatever happened."""
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    executor = SingleThreadedExecutor(context=context)
    nodes: list[Node] = []
    thread = threading.Thread(target=executor.spin, daemon=True)
    try:
        for make in makers:
            nodes.append(make(context))
            executor.add_node(nodes[-1])
        thread.start()
        yield nodes
    finally:
        executor.shutdown()
        if thread.is_alive():
            thread.join(timeout=5)
        for node in nodes:
            node.destroy_node()
        rclpy.try_shutdown(context=context)


def wait_until(condition: Callable[[], Any], timeout: float = 10.0, poll: float = 0.02,
               meanwhile: Callable[[], Any] | None = None) -> bool:
    """True once condition() holds, polled every poll s (calling meanwhile() before each look: publishing again
    over a best-effort link); False when timeout s pass first."""
    end = time.monotonic() + timeout
    while True:
        if meanwhile is not None:
            meanwhile()
        if condition():
            return True
        if time.monotonic() > end:
            return False
        time.sleep(poll)


def set_parameter(client: AsyncParameterClient, name: str, value: Any, timeout: float = 10.0) -> tuple[bool, str]:
    """(successful, reason) of setting name to value on the client's node, as `ros2 param set` reports them."""
    future = client.set_parameters([Parameter(name, value=value)])
    if not wait_until(future.done, timeout):
        raise TimeoutError(f'no answer to setting {name}')
    result = future.result().results[0]
    return result.successful, result.reason
