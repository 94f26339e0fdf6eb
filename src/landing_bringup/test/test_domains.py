"""A run's ROS domain: its own (a lock per domain id), and never one that already has a landing graph."""
import os
import threading

import pytest
import rclpy

from landing_bringup import domains


def test_two_claims_get_two_domains_and_a_held_one_is_refused():
    first = domains.claim(None, look_time=0.3)
    second = domains.claim(None, look_time=0.3)
    try:
        assert first.domain_id != second.domain_id
        with pytest.raises(domains.DomainInUse, match=f'process {os.getpid()}'):
            domains.claim(first.domain_id, look_time=0.3)
    finally:
        first.release()
        second.release()
    domains.claim(first.domain_id, look_time=0.3).release()  # released: free again


def test_the_default_domain_gives_way_to_a_free_one_and_says_why():
    """scripts/env.sh's 42 is a default, not a choice: a second run finds it held and takes a free domain."""
    held = domains.claim(None, look_time=0.3)
    try:
        other = domains.claim(held.domain_id, look_time=0.3, yielding=True)
        try:
            assert other.domain_id != held.domain_id and 'another landing run holds it' in other.passed_over
        finally:
            other.release()
    finally:
        held.release()


def test_a_domain_with_a_landing_node_on_it_is_refused_by_name():
    domain_id = 1 + (os.getpid() * 13) % 100
    context = rclpy.Context()
    rclpy.init(context=context, domain_id=domain_id)
    node = rclpy.create_node('landing_ekf', context=context)
    executor = rclpy.executors.SingleThreadedExecutor(context=context)
    executor.add_node(node)
    thread = threading.Thread(target=executor.spin, daemon=True)
    thread.start()
    try:
        with pytest.raises(domains.DomainInUse, match='/landing_ekf'):
            domains.claim(domain_id, look_time=3.0)
    finally:
        executor.shutdown()
        node.destroy_node()
        rclpy.try_shutdown(context=context)
        thread.join(timeout=5)


def test_a_domain_id_without_ports_is_refused_with_its_name():
    from landing_bringup.land import parse_args
    with pytest.raises(SystemExit):
        parse_args(['--domain-id', '300'])
    assert parse_args(['--domain-id', '232']).domain_id == 232
