"""The sockets to the drone, each owned by its own thread so nothing that waits on I/O runs in the ROS executor.

- control: every 30 ms one UDP datagram to the AT port with what the Controller says (always PCMD, REF, ...).
- navdata: a UDP socket bound to the local navdata port; the wake-up packet starts the stream and is sent again
  after a second of silence; datagrams from any address but the drone's are dropped and counted.
- video: a TCP client that reconnects on its own, frames PaVE and decodes H.264.
Callbacks run in those threads; every counter is in `stats`.
"""
from __future__ import annotations

import socket
import threading
import time
from collections import Counter
from typing import Callable

from .at_commands import pack
from .control import Controller
from .navdata import Navdata, NavdataError, Sequencer, decode
from .video import DecodedFrame, PaveFramer, VideoDecoder

WAKE_UP = b'\x01\x00\x00\x00'


class DroneLink:
    """Runs the three threads against one drone at host; stop() ends them and closes the sockets."""

    def __init__(self, controller: Controller, host: str, at_port: int = 5556, navdata_port: int = 5554,
                 video_port: int = 5555, navdata_local_port: int = 5554, tick: float = 0.03,
                 on_navdata: Callable[[Navdata, float], None] | None = None,
                 on_frame: Callable[[DecodedFrame, float], None] | None = None,
                 on_error: Callable[[str], None] | None = None, video: bool = True,
                 lock: threading.Lock | None = None):
        self.controller = controller
        self.lock = lock or threading.Lock()  # taken around every use of the controller (drone.Drone's)
        self.host = socket.gethostbyname(host)
        self.at_address = (self.host, at_port)
        self.navdata_address = (self.host, navdata_port)
        self.video_address = (self.host, video_port)
        self.tick = tick
        self.on_navdata = on_navdata or (lambda packet, t: None)
        self.on_frame = on_frame or (lambda frame, t: None)
        self.on_error = on_error or (lambda text: None)
        self.stats: Counter = Counter()
        self._stop = threading.Event()
        self._at = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._nav = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self._nav.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        self._nav.bind(('', navdata_local_port))
        self._nav.settimeout(0.1)
        self.navdata_local_port = self._nav.getsockname()[1]
        self._threads = [threading.Thread(target=self._control_loop, name='ardrone-at', daemon=True),
                         threading.Thread(target=self._navdata_loop, name='ardrone-navdata', daemon=True)]
        if video:
            self._threads.append(threading.Thread(target=self._video_loop, name='ardrone-video', daemon=True))

    def start(self) -> None:
        """Start the AT, navdata and video threads."""
        for thread in self._threads:
            thread.start()

    def stop(self) -> None:
        """Stop the threads and close the sockets."""
        self._stop.set()
        for thread in self._threads:
            thread.join(timeout=3.0)
        self._at.close()
        self._nav.close()

    def _control_loop(self) -> None:
        next_tick = time.monotonic()
        while not self._stop.is_set():
            now = time.monotonic()
            with self.lock:
                commands = self.controller.tick(now)
            for datagram in pack(commands):
                try:
                    self._at.sendto(datagram, self.at_address)
                    self.stats['at_datagrams'] += 1
                except OSError as exc:
                    self.stats['at_send_errors'] += 1
                    self.on_error(f'AT send failed: {exc}')
            next_tick += self.tick
            self._stop.wait(max(0.0, next_tick - time.monotonic()))
            if time.monotonic() - next_tick > 1.0:
                next_tick = time.monotonic()  # the machine stalled: do not burst to catch up

    def _navdata_loop(self) -> None:
        sequencer = Sequencer()
        last_packet = last_wake = -1e9
        while not self._stop.is_set():
            now = time.monotonic()
            if now - last_packet > 1.0 and now - last_wake > 1.0:
                self._wake(sequencer)
                last_wake = now
            try:
                data, address = self._nav.recvfrom(65535)
            except socket.timeout:
                continue
            except OSError:
                if self._stop.is_set():
                    return
                raise
            received = time.monotonic()
            if address[0] != self.host:
                self.stats['navdata_foreign'] += 1
                continue
            try:
                packet = decode(data)
            except NavdataError as exc:
                self.stats['navdata_rejected'] += 1
                self.stats['navdata_rejected: ' + str(exc).split(':')[0].split(' at byte')[0]] += 1
                continue
            if not sequencer.accept(packet):
                self.stats['navdata_out_of_order'] += 1
                continue
            last_packet = received
            self.stats['navdata'] += 1
            self.stats['navdata_missing'] = sequencer.missing
            with self.lock:
                self.controller.on_navdata(packet, received)
            self.on_navdata(packet, received)

    def _wake(self, sequencer: Sequencer) -> None:
        sequencer.reset()
        try:
            self._nav.sendto(WAKE_UP, self.navdata_address)
            self.stats['navdata_wake_ups'] += 1
        except OSError as exc:
            self.stats['navdata_send_errors'] += 1
            self.on_error(f'navdata wake-up failed: {exc}')

    def _video_loop(self) -> None:
        while not self._stop.is_set():
            try:
                with socket.create_connection(self.video_address, timeout=1.0) as conn:
                    conn.settimeout(0.2)
                    self.stats['video_connections'] += 1
                    self._stream(conn)
            except OSError as exc:
                self.stats['video_connect_errors'] += 1
                if self.stats['video_connect_errors'] in (1, 10, 100):
                    self.on_error(f'video connection to {self.video_address}: {exc}')
            self._stop.wait(0.5)

    def _stream(self, conn: socket.socket) -> None:
        framer, decoder = PaveFramer(), VideoDecoder()
        idle_since = time.monotonic()
        while not self._stop.is_set():
            try:
                data = conn.recv(65536)
            except socket.timeout:
                if time.monotonic() - idle_since > 2.0:
                    self.stats['video_timeouts'] += 1
                    return
                continue
            if not data:
                return
            received = time.monotonic()
            idle_since = received
            for frame in framer.feed(data):
                for picture in decoder.decode(frame):
                    self.stats['video_frames'] += 1
                    self.on_frame(picture, received)
            self.stats['video_resyncs'] = framer.resyncs
            self.stats['video_decode_errors'] = decoder.errors
