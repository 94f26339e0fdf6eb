"""DroneLink on real loopback sockets with a bare-hands drone: wake-up, address filter, rejects counted, AT ticks."""
import socket
import time

from ardrone_driver.control import Controller
from ardrone_driver.link import WAKE_UP, DroneLink
from ardrone_driver.navdata import encode
from landing_common.testing import wait_until


def test_wake_up_address_filter_and_ticks():
    drone_nav = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    drone_nav.bind(('127.0.0.1', 0))
    drone_nav.settimeout(3.0)
    drone_at = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    drone_at.bind(('127.0.0.1', 0))
    drone_at.settimeout(3.0)
    stranger = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
    stranger.bind(('127.0.0.2', 0))
    packets = []
    link = DroneLink(Controller(None), '127.0.0.1', drone_at.getsockname()[1], drone_nav.getsockname()[1],
                     navdata_local_port=0, video=False, on_navdata=lambda p, t: packets.append(p))
    link.start()
    try:
        data, client = drone_nav.recvfrom(64)
        assert data == WAKE_UP and client[1] == link.navdata_local_port
        good = encode(1, 10, 1, {'demo': {'ctrl_state': 3 << 16, 'vbat_flying_percentage': 80}})
        stranger.sendto(encode(1, 11, 1, {}), ('127.0.0.1', link.navdata_local_port))
        drone_nav.sendto(good[:-1] + bytes([good[-1] ^ 1]), client)   # bad checksum
        drone_nav.sendto(good, client)
        drone_nav.sendto(good, client)                                # same sequence again: out of order
        assert wait_until(lambda: link.stats['navdata_out_of_order'] == 1)
        assert link.stats['navdata_foreign'] == 1 and link.stats['navdata_rejected'] == 1
        assert len(packets) == 1 and packets[0].ctrl_state == 'flying'
        # Every tick one datagram with REF (take-off kept: the drone said it flies) and a hover PCMD.
        text = drone_at.recvfrom(2048)[0].decode()
        while 'REF' not in text:
            text = drone_at.recvfrom(2048)[0].decode()
        assert ',290718208\r' in text and 'AT*PCMD=' in text and ',0,0,0,0,0\r' in text
        start, count = time.monotonic(), 0
        while time.monotonic() - start < 1.0:
            drone_at.recvfrom(2048)
            count += 1
        assert 25 <= count <= 40  # every 30 ms
        assert wait_until(lambda: link.stats['navdata_wake_ups'] >= 2, timeout=3.0)  # silence: woken again
    finally:
        link.stop()
        for s in (drone_nav, drone_at, stranger):
            s.close()
