"""Starting installed ROS executables as child processes with the graph's environment, and stopping them all."""
from __future__ import annotations

import ctypes
import os
import random
import signal
import socket
import subprocess
from pathlib import Path

from ament_index_python.packages import PackageNotFoundError, get_package_prefix, get_package_share_directory


def executable(package: str, name: str) -> str:
    """Path of an installed executable, as `ros2 run package name` finds it."""
    try:
        path = Path(get_package_prefix(package)) / 'lib' / package / name
    except PackageNotFoundError as exc:
        raise FileNotFoundError(f'package {package!r} is not installed (source install/setup.bash)') from exc
    if not os.access(path, os.X_OK):
        raise FileNotFoundError(f'{path} is not an executable of {package}')
    return str(path)


def graph_environment(domain_id: int, localhost: bool = True) -> dict[str, str]:
    """The environment every process of the graph runs with: its own ROS_DOMAIN_ID, config/fastdds.xml, and
    discovery kept to this machine (localhost), or to its subnet (a real drone's ground station, which another
    computer on the network may watch)."""
    env = {k: v for k, v in os.environ.items() if k != 'ROS_LOCALHOST_ONLY'}  # deprecated; it would override
    profile = os.environ.get('FASTRTPS_DEFAULT_PROFILES_FILE') or str(
        Path(get_package_share_directory('landing_bringup')) / 'config' / 'fastdds.xml')
    env.update(ROS_DOMAIN_ID=str(domain_id), RMW_IMPLEMENTATION='rmw_fastrtps_cpp',
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST' if localhost else 'SUBNET',
               FASTRTPS_DEFAULT_PROFILES_FILE=profile, FASTDDS_DEFAULT_PROFILES_FILE=profile,
               PYTHONUNBUFFERED='1')
    return env


def join_graph(env: dict[str, str]) -> None:
    """Give this process the graph's DDS settings (before its own rclpy.init), so that it hears the graph."""
    os.environ.update({k: env[k] for k in ('ROS_DOMAIN_ID', 'ROS_AUTOMATIC_DISCOVERY_RANGE', 'RMW_IMPLEMENTATION',
                                           'FASTRTPS_DEFAULT_PROFILES_FILE', 'FASTDDS_DEFAULT_PROFILES_FILE')})
    os.environ.pop('ROS_LOCALHOST_ONLY', None)


EPHEMERAL_RANGE = Path('/proc/sys/net/ipv4/ip_local_port_range')
PORT_CEILING = 65000  # below Fast DDS's ports for the highest domain ids (7400 + 250 id + offsets)


def free_ports(count: int, host: str = '127.0.0.1') -> list[int]:
    """Ports free on host right now for both UDP and TCP, for emulated drones and tests, picked above the kernel's
    ephemeral range: a port the kernel handed out and took back would go to the next process that binds port 0 (a
    DDS participant starting beside the simulator took one: 'Address already in use')."""
    low = _above_ephemeral()
    if low is None:
        return _kernel_ports(count, host)
    ports: list[int] = []
    while len(ports) < count:
        port = random.randrange(low, PORT_CEILING)
        if port not in ports and _bindable(port, host):
            ports.append(port)
    return ports


def _above_ephemeral() -> int | None:
    """The first port above the ephemeral range, when that leaves room below PORT_CEILING."""
    try:
        high = int(EPHEMERAL_RANGE.read_text().split()[1])
    except (OSError, ValueError, IndexError):
        return None
    return high + 1 if PORT_CEILING - high > 1000 else None


def _bindable(port: int, host: str) -> bool:
    for kind in (socket.SOCK_DGRAM, socket.SOCK_STREAM):
        with socket.socket(socket.AF_INET, kind) as s:
            try:
                s.bind((host, port))
            except OSError:
                return False
    return True


def _kernel_ports(count: int, host: str) -> list[int]:
    sockets = [socket.socket(socket.AF_INET, socket.SOCK_DGRAM) for _ in range(count)]
    for s in sockets:
        s.bind((host, 0))
    ports = [s.getsockname()[1] for s in sockets]
    for s in sockets:
        s.close()
    return ports


PR_SET_PDEATHSIG = 1


def _stop_with_parent() -> None:
    """In the child before exec: SIGTERM when the orchestrator dies, however it dies (Linux prctl), so that no node
    outlives it and the recorder closes its bag."""
    ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)


class ProcessGroup:
    """Child processes that all stop together: SIGTERM first (every node takes it as Ctrl-C; one still in the
    interpreter's start, before its handler, ends silently instead of raising KeyboardInterrupt there), then
    SIGKILL after a grace period; SIGTERM too when this process dies without stopping them."""

    def __init__(self, log_dir: Path):
        self.log_dir = log_dir
        self.children: dict[str, subprocess.Popen] = {}

    def start(self, label: str, argv: list[str], env: dict[str, str]) -> subprocess.Popen:
        """Start a child process in a session of its own, its output in LABEL.log of the run folder."""
        self.log_dir.mkdir(parents=True, exist_ok=True)
        log = open(self.log_dir / f'{label}.log', 'wb')
        child = subprocess.Popen(argv, env=env, stdout=log, stderr=subprocess.STDOUT, start_new_session=True,
                                 preexec_fn=_stop_with_parent)
        log.close()
        self.children[label] = child
        return child

    def dead(self) -> dict[str, int]:
        """Children that have exited, with their exit codes."""
        return {label: c.returncode for label, c in self.children.items() if c.poll() is not None}

    def log_tail(self, label: str, lines: int = 5) -> str:
        """The last lines of a child's log."""
        path = self.log_dir / f'{label}.log'
        return '\n'.join(path.read_text(errors='replace').splitlines()[-lines:]) if path.exists() else ''

    def stop(self, grace: float = 5.0, last: tuple[str, ...] = ('record',)) -> None:
        """Stop the children; those labelled in last only once the others have exited (the recorder then has
        everything they published, the final phase and estimates included)."""
        first = [c for label, c in self.children.items() if label not in last]
        for group in (first, [c for label, c in self.children.items() if label in last]):
            for child in group:
                if child.poll() is None:
                    os.killpg(child.pid, signal.SIGTERM)
            for child in group:
                try:
                    child.wait(timeout=grace)
                except subprocess.TimeoutExpired:
                    os.killpg(child.pid, signal.SIGKILL)
                    child.wait()
