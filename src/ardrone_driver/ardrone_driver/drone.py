"""What the driver asks of the drone, behind one lock: commands, the camera switch and which camera each frame
shows, flat trim, the link's state. The lock is the one the link's threads take when they touch the controller
(DroneLink gets it from here); the node maps messages onto these calls, and a lockstep run drives the same calls
without threads."""
from __future__ import annotations

import dataclasses
import threading

from .camera_switch import CameraSwitch
from .control import Controller, LinkStatus
from .conversions import Pcmd
from .state_bits import StateBit


class Drone:
    """The controller's AT command state and the camera switch, changed only through these calls."""

    def __init__(self, controller: Controller, switch: CameraSwitch):
        self.controller = controller
        self.switch = switch
        self.lock = threading.Lock()
        self._configs_before_switch = 0  # the configs acknowledged when the last switch was asked for

    def takeoff(self) -> None:
        """Take off (AT*REF with the take-off bit, until the drone says it flies)."""
        with self.lock:
            self.controller.takeoff()

    def land(self) -> None:
        """Land (AT*REF without the take-off bit)."""
        with self.lock:
            self.controller.land()

    def emergency(self, now: float) -> None:
        """Toggle the emergency state (cut the motors in flight, or reset it on the ground)."""
        with self.lock:
            self.controller.emergency(now)

    def command(self, pcmd: Pcmd, now: float) -> None:
        """The movement command to send from now on (AT*PCMD), hover after the command timeout."""
        with self.lock:
            self.controller.set_command(pcmd, now)

    def switch_camera(self, camera: str) -> None:
        """Ask for the stream of camera ('front' or 'bottom'); asking again is harmless on the drone."""
        with self.lock:
            self.controller.configs.put('video:video_channel', 1 if camera == 'bottom' else 0)
            if self.switch.request(camera):
                self._configs_before_switch = len(self.controller.configs.done)

    def camera_of(self, stream_id: int, received: float, now: float) -> tuple[str | None, bool]:
        """(the camera a frame of stream_id received at `received` shows, None while a switch is in progress;
        whether that camera is a new one). The switch counts as acknowledged once the drone has taken the config."""
        with self.lock:
            before = self.switch.camera
            if self.switch.pending is not None and \
                    'video:video_channel' in self.controller.configs.done[self._configs_before_switch:]:
                self.switch.acknowledged(now)
            camera = self.switch.label(stream_id, received)
        return camera, camera is not None and camera != before

    def flat_trim(self) -> bool:
        """Send a flat trim (AT*FTRIM) if the drone is on the ground; whether it was sent."""
        with self.lock:
            flying = bool((self.controller.state or 0) & StateBit.FLY)
            if not flying:
                self.controller.flat_trim()
        return not flying

    def config_report(self) -> tuple[int, list[float], int]:
        """(CONFIG round trips measured so far, the last of them in s, CONFIGs never acknowledged)."""
        with self.lock:
            configs = self.controller.configs
            return configs.measured, list(configs.round_trips), len(configs.failed)

    def link_status(self) -> LinkStatus:
        """A copy of what the controller knows of the link (connected, gaps, when the last one began and ended)."""
        with self.lock:
            return dataclasses.replace(self.controller.link)

    @property
    def connected(self) -> bool:
        """Whether navdata is arriving (the controller's watchdog)."""
        with self.lock:
            return self.controller.link.connected
