"""Ports for an emulated drone: free for UDP and TCP, and outside the range the kernel hands to port-0 binds (where a
DDS participant starting beside the simulator once took one of them first)."""
import socket

from landing_bringup.processes import EPHEMERAL_RANGE, PORT_CEILING, free_ports


def test_ports_are_distinct_bindable_and_above_the_ephemeral_range():
    high = int(EPHEMERAL_RANGE.read_text().split()[1])
    ports = free_ports(4)
    assert len(set(ports)) == 4 and all(high < p < PORT_CEILING for p in ports)
    for port in ports:
        for kind in (socket.SOCK_DGRAM, socket.SOCK_STREAM):
            with socket.socket(socket.AF_INET, kind) as s:
                s.bind(('127.0.0.1', port))


def test_a_port_in_use_is_not_handed_out():
    held = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    held.bind(('127.0.0.1', free_ports(1)[0]))
    try:
        taken = held.getsockname()[1]
        assert all(taken not in free_ports(8) for _ in range(50))
    finally:
        held.close()
