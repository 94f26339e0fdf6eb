"""The ROS domain of a run, its own: two landings on one machine must never hear each other (each controller would
follow both filters, each driver both controllers).

A run claims its domain with a lock file, one per domain id in the temporary directory, held while it runs (the
kernel drops the lock when the process dies, however it dies), and looks at the domain's graph before it starts
anything: a domain that already has a node of a landing graph is refused, naming the nodes it found. Without a
domain asked for, the first free one of FREE_DOMAINS is taken."""
from __future__ import annotations

import fcntl
import os
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import IO

import rclpy
from rclpy.context import Context

# The nodes of a landing graph (a replay's too), by name.
GRAPH_NODES = ('ardrone_driver', 'ardrone_sim', 'aruco_pose', 'landing_ekf', 'landing_controller',
               'landing_orchestrator', 'bag_player', 'bag_recorder')
# Domain ids that are valid on every platform and leave 0, everyone's default, to the others (ROS 2's domain id
# documentation: 0-101 map to ports no operating system hands out as ephemeral ones).
FREE_DOMAINS = range(1, 102)
MAX_DOMAIN = 232  # the highest id whose RTPS ports exist (7400 + 250 id + offsets < 65536)
LOOK_TIME = 1.0  # s of listening for the nodes of a domain (discovery on one host takes well under half of it)


class DomainInUse(RuntimeError):
    """The domain asked for already has a landing graph, or another run holds it."""


@dataclass
class Claim:
    """A domain this process holds until release() (or until it exits)."""

    domain_id: int
    lock: IO
    passed_over: str = ''  # why the default domain asked for was not taken (a yielding claim)

    def release(self) -> None:
        """Give the domain back."""
        self.lock.close()


def lock_path(domain_id: int) -> Path:
    """The lock file that claims a domain on this machine."""
    return Path(tempfile.gettempdir()) / f'ros_landing_domain_{domain_id}.lock'


def claim(domain_id: int | None, look_time: float = LOOK_TIME, yielding: bool = False) -> Claim:
    """The domain asked for (refused with DomainInUse if taken, unless yielding: then the first free one, saying
    why in passed_over), or the first free one when None."""
    if domain_id is not None:
        found = _try(domain_id, look_time)
        if isinstance(found, Claim):
            return found
        if not yielding:
            raise DomainInUse(f'ROS domain {domain_id} is in use: {found} (choose another with --domain-id, '
                              'or leave it out and a free one is taken)')
        free = claim(None, look_time)
        free.passed_over = found
        return free
    reasons = []
    for candidate in FREE_DOMAINS:
        found = _try(candidate, look_time)
        if isinstance(found, Claim):
            return found
        reasons.append(f'{candidate}: {found}')
    raise DomainInUse('no free ROS domain: ' + '; '.join(reasons[-3:]))


def _try(domain_id: int, look_time: float) -> Claim | str:
    """The claim of domain_id, or why not."""
    path = lock_path(domain_id)
    lock = open(path, 'a+')
    try:
        fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        lock.seek(0)
        holder = lock.read().strip() or 'unknown'
        lock.close()
        return f'another landing run holds it (process {holder}, lock {path})'
    nodes = landing_nodes(domain_id, look_time)
    if nodes:
        lock.close()
        return 'it already has the nodes ' + ', '.join(nodes)
    lock.seek(0)
    lock.truncate()
    lock.write(str(os.getpid()))
    lock.flush()
    return Claim(domain_id, lock)


def landing_nodes(domain_id: int, look_time: float = LOOK_TIME) -> list[str]:
    """The nodes of a landing graph seen on domain_id within look_time (full names; the first ones seen end the
    look), from a node of its own."""
    context = Context()
    rclpy.init(context=context, domain_id=domain_id)
    try:
        node = rclpy.create_node('landing_domain_probe', context=context, start_parameter_services=False,
                                 enable_rosout=False)
        found: set[str] = set()
        deadline = time.monotonic() + look_time
        while not found and time.monotonic() < deadline:
            found |= {f"{namespace.rstrip('/')}/{name}" for name, namespace in node.get_node_names_and_namespaces()
                      if name in GRAPH_NODES}
            time.sleep(0.05)
        node.destroy_node()
        return sorted(found)
    finally:
        rclpy.try_shutdown(context=context)
