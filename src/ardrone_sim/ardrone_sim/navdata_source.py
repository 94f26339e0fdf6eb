"""The emulated drone's navdata: bootstrap packets until general:navdata_demo is set, then demo (15 Hz) or full
(200 Hz) packets with the room's sensor errors (flow bias and noise, attitude bias and noise, accelerometer noise,
lost sonar echoes), the state bits, and packets lost to a dropout or the link. A mixin of DroneEmulator: it reads
the motion model, the config and the command state there, under its lock; the packets go out through the driver's
encoder, which the tests check against real captures."""
from __future__ import annotations

import math

from ardrone_driver.navdata import encode
from ardrone_driver.state_bits import StateBit

from .motion import BASE_LINK_HEIGHT

CTRL_STATES = {'landed': 2, 'flying': 3, 'hovering': 4, 'taking_off': 6, 'landing': 8, 'emergency': 0}


class NavdataSource:
    """The drone's navdata datagrams, one at a time."""

    def full_navdata(self) -> bool:
        """Whether navdata goes out full (200 Hz) rather than demo (15 Hz)."""
        return self.configured and self.settings.get('general:navdata_demo') == 'FALSE'

    def navdata_packet(self) -> bytes | None:
        """The next navdata datagram, or None (counted) when a dropout or the link's loss takes it."""
        packet = self.packet(self.full_navdata())
        if not self.link_up() or self.config.disturbances.navdata_lost(self.flight_time()) or (
                self.config.navdata_loss > 0.0 and self._noise.random() < self.config.navdata_loss):
            self.stats['navdata_dropped'] += 1
            return None
        return packet

    def packet(self, full: bool) -> bytes:
        """The next navdata datagram: bootstrap until configured, else demo or full options."""
        with self.lock:
            self.sequence += 1
            s = self.model.state
            state = self.state_bits | (StateBit.FLY if s.mode in ('flying', 'hovering', 'taking_off', 'landing') else 0)
            state |= StateBit.EMERGENCY if s.mode == 'emergency' else 0
            if not self.configured:
                return encode(state | StateBit.NAVDATA_BOOTSTRAP, self.sequence, 0, {})
            state |= 0 if full else StateBit.NAVDATA_DEMO
            c, noise = self.config, self._noise
            v = self.model.body_velocity()
            if s.mode != 'landed':
                error = self.model.flow_error  # body forward, left
                v = v + noise.normal(0, c.flow_sigma, 3) + (error[0], -error[1], 0.0)
            v = v * 1000.0
            # Drone signs: theta is minus the REP-103 pitch, phi the roll.
            biased = (s.theta - c.attitude_bias[1], s.phi + c.attitude_bias[0], s.psi)
            att = [a + noise.normal(0, c.attitude_sigma) if c.attitude_sigma else a for a in biased]
            demo = {'ctrl_state': CTRL_STATES[s.mode] << 16, 'vbat_flying_percentage': int(100 * self.config.battery),
                    'theta': math.degrees(att[0]) * 1000, 'phi': math.degrees(att[1]) * 1000,
                    'psi': math.degrees(att[2]) * 1000, 'altitude': int(s.position[2] * 1000), 'vx': v[0], 'vy': v[1],
                    'vz': v[2]}
            options = {'demo': demo}
            if full:
                options.update(self._full_options(s))
            return encode(state, self.sequence, 1, options)

    def _full_options(self, s) -> dict:
        now = self.clock()
        force = self.model.specific_force() + self._noise.normal(0, self.config.accel_sigma, 3)
        accs = list(force * 1000.0 / 9.80665)  # mg, the drone's body axes
        sonar = max(0.0, s.position[2] + BASE_LINK_HEIGHT + self._noise.normal(0, self.config.sonar_sigma))
        if self.config.sonar_dropout > 0.0 and self._noise.random() < self.config.sonar_dropout:
            sonar = 0.0  # no echo
        seconds = int(now) & 0x7FF
        return {
            'time': {'time': seconds << 21 | int((now % 1) * 1e6) & 0x1FFFFF},
            'raw_measures': {'vbat_raw': int(11000 + 1600 * self.config.battery)},
            'phys_measures': {'phys_accs': accs, 'phys_gyros': [0.0, 0.0, -math.degrees(s.yaw_rate)]},
            'altitude': {'altitude_vision': int(s.position[2] * 1000), 'altitude_raw': int(sonar * 1000),
                         'altitude_vz': -s.velocity[2] * 1000},
            'pressure_raw': {'pression_meas': 101325},
            'wifi': {'link_quality': 1},
        }
