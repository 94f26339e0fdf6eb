"""Every tunable of the landing (landing_controller's parameters): each default, unit, range and meaning in one
place; docs/nodes.md's table is written from it."""
from __future__ import annotations

from dataclasses import dataclass, field

from landing_common.parameters import param

from .guidance import DroneLimits


@dataclass
class ControllerConfig:
    """Every tunable of the landing, each a parameter of landing_controller (its unit, range and meaning here, in
    one place; docs/nodes.md's table is written from it). All of them apply in flight (`ros2 param set`)."""

    approach_altitude: float = param(0.75, 'height of the approach, flown to a point above the pad', unit='m',
                                     low=0.3, high=3.0, live=True)
    switch_distance: float = param(0.9, 'horizontal distance from the pad at which the bottom camera takes over',
                                   unit='m', low=0.1, high=5.0, live=True)
    acceptance_radius: float = param(0.08, 'the descent starts only this close to the pad', unit='m', low=0.01,
                                     high=1.0, live=True)
    retreat_radius: float = param(0.25, 'farther than this in the descent, back to align (above acceptance_radius)',
                                  unit='m', low=0.02, high=2.0, live=True)
    still_speed: float = param(0.12, 'the descent starts only slower than this', unit='m/s', low=0.01, high=1.0,
                               live=True)
    still_time: float = param(0.4, 'and only after this long inside acceptance_radius and still', unit='s', low=0.0,
                              high=10.0, live=True)
    descent_rate: float = param(0.5, 'descent rate over the pad at zero error', unit='m/s', low=0.05, high=1.5,
                                live=True)
    cutoff_height: float = param(0.34, 'the touchdown gate: the lowest height where the bottom camera still has the '
                                 'whole marker', unit='m', low=0.05, high=1.0, live=True)
    final_descent_rate: float = param(0.6, 'descent rate through the gate and down, holding the position on the '
                                      'filter', unit='m/s', low=0.05, high=1.5, live=True)
    vz_response: float = param(0.8, "time constant of the drone's climb rate (protocol reference: 0.7-1.25)",
                               unit='s', low=0.05, high=5.0, live=True)
    response_lag: float = param(0.12, "how long the drone's tilt takes to follow its command (protocol reference: "
                                '0.1-0.14)', unit='s', low=0.0, high=1.0, live=True)
    land_height: float = param(0.09, 'the land command goes below this height (the skids a few centimetres up)',
                               unit='m', low=0.0, high=1.0, live=True)
    land_lead: float = param(0.15, "the height is led by the descent over this: the command's way to the drone, and "
                             "the dead-reckoned height below the sonar's 0.2 m", unit='s', low=0.0, high=1.0,
                             live=True)
    touchdown_radius: float = param(0.02, "the gate passes only when the landing manoeuvre will end this close to "
                                    'the hold point', unit='m', low=0.005, high=0.5, live=True)
    touchdown_speed: float = param(0.03, 'and the drone is slower than this', unit='m/s', low=0.005, high=1.0,
                                   live=True)
    touchdown_lead: float = param(0.3, "the landing manoeuvre carries the velocity over the floor on about this long "
                                  '(the firmware brakes to a stop as it comes down)', unit='s', low=0.0, high=2.0,
                                  live=True)
    contact_time: float = param(0.35, 'from the land command to the skids on the pad: a moving pad drives on this '
                                'long, so the drone leads it by its velocity over that (less what the manoeuvre '
                                'carries on)', unit='s', low=0.0, high=2.0, live=True)
    touchdown_sigma: float = param(0.02, 'and the estimate had a fix just now (a fix gives under 0.015)', unit='m',
                                   low=0.001, high=1.0, live=True)
    centre_timeout: float = param(5.0, 'this long at the cut-off height without passing the gate is a retry',
                                  unit='s', low=0.5, high=60.0, live=True)
    approach_speed: float = param(0.9, 'largest horizontal speed asked for', unit='m/s', low=0.1, high=3.0,
                                  live=True)
    switch_speed: float = param(0.3, 'largest speed at the switch distance and in align (the blind stretch)',
                                unit='m/s', low=0.05, high=3.0, live=True)
    front_view_down: float = param(0.35, "below the front camera's axis where its view ends, the drone level (the "
                                   "calibration's 21.5 degrees less 1.5 for the marker's size); the pitch last "
                                   'asked for tilts it', unit='rad', low=0.05, high=1.0, live=True)
    front_view_side: float = param(0.45, "the front camera's view to each side (the calibration's 29 degrees, "
                                   'less 3)', unit='rad', low=0.05, high=1.2, live=True)
    dropout_time: float = param(3.0, 'a marker lost while the pad is inside the front view is waited for this long, '
                                'flying on', unit='s', low=0.0, high=30.0, live=True)
    front_tilt_rate: float = param(0.15, 'how fast the tilt may change while the front camera reads the marker (the '
                                   "approach, the relocation's front look): faster pitching smears the far marker "
                                   'over the 12 ms exposure (bench_blur)', unit='rad/s', low=0.01, high=5.0,
                                   live=True)
    front_yaw_rate: float = param(0.15, 'largest turn rate then (bench_blur)', unit='rad/s', low=0.01, high=5.0,
                                  live=True)
    slow_distance: float = param(1.0, 'the approach slows to switch_speed over this distance before the switch',
                                 unit='m', low=0.0, high=5.0, live=True)
    kp: float = param(12.0, 'proportional gain over the pad: a gust of 0.1 m/s^2 moves the drone under 1 cm',
                      unit='m/s^2 per m', low=0.0, high=20.0, live=True)
    ki: float = param(8.0, 'integral gain over the pad: a steady wind is trimmed out within a second or two',
                      unit='m/s^2 per m s', low=0.0, high=10.0, live=True)
    kd: float = param(5.0, 'derivative gain over the pad, on the measured velocity (damping about 0.7)',
                      unit='m/s^2 per m/s', low=0.0, high=20.0, live=True)
    integral_limit: float = param(0.8, "largest contribution of the integral", unit='m/s^2', low=0.0, high=5.0,
                                  live=True)
    transit_kp: float = param(1.4, 'proportional gain away from the pad (approach, relocation, the blind stretch)',
                              unit='m/s^2 per m', low=0.0, high=20.0, live=True)
    transit_ki: float = param(0.15, 'integral gain away from the pad', unit='m/s^2 per m s', low=0.0, high=10.0,
                              live=True)
    transit_kd: float = param(1.7, 'derivative gain away from the pad', unit='m/s^2 per m/s', low=0.0, high=20.0,
                              live=True)
    integral_zone: float = param(0.3, 'the integral works only this close to its target (it trims the hover, not '
                                 'the transit)', unit='m', low=0.0, high=10.0, live=True)
    max_accel: float = param(1.5, 'largest horizontal acceleration asked for', unit='m/s^2', low=0.1, high=10.0,
                             live=True)
    kp_z: float = param(1.2, 'height gain: climb rate per metre of height error', unit='1/s', low=0.0, high=10.0,
                        live=True)
    kp_yaw: float = param(1.5, "yaw gain: turn rate per radian of heading error", unit='1/s', low=0.0, high=10.0,
                          live=True)
    align_yaw: bool = param(True, "turn to the pad's axes over the pad", live=True)
    search_yaw_rate: float = param(1.75, 'turn rate of the front-camera search between its looks (control_yaw: the '
                                   "camera's turn limit is for reading, not for turning between looks)",
                                   unit='rad/s', low=0.05, high=3.0, live=True)
    search_step_time: float = param(0.5, "each search step's turn (50 degrees at 1.75 rad/s, inside the 58 degree "
                                    'view with the marker whole in one look or the next)', unit='s', low=0.05,
                                    high=10.0, live=True)
    search_pause_time: float = param(0.5, 'looking still after each step (a turn smears the marker over the 12 ms '
                                     'exposure)', unit='s', low=0.0, high=10.0, live=True)
    search_look_time: float = param(1.0, 'looking ahead with the front camera before anything else', unit='s',
                                    low=0.0, high=30.0, live=True)
    search_wide_altitude: float = param(2.8, 'height of the bottom-camera look (its footprint about 1.2 m round)',
                                        unit='m', low=0.3, high=3.0, live=True)
    search_wide_yaw_rate: float = param(1.0, 'turn rate of the bottom-camera look, in the same steps (29 degrees)',
                                        unit='rad/s', low=0.05, high=3.0, live=True)
    search_wide_turn: float = param(2.5, 'how far the bottom-camera look turns: its footprint reaches farthest to '
                                    'the sides (24 degrees, against 17 ahead and 11 behind), so turned by 143 degrees '
                                    'its two sides sweep every bearing within about 1.1 m (a full turn took 13 s)',
                                    unit='rad', low=0.1, high=6.3, live=True)
    search_brake: float = param(1.5, 'braking on the flow velocity while searching', unit='1/s', low=0.0, high=10.0,
                                live=True)
    search_hold_kp: float = param(1.0, 'pull back to where the search began (damped by search_brake)',
                                  unit='1/s^2', low=0.0, high=10.0, live=True)
    search_hold_reach: float = param(1.0, 'the pull grows no further than this far off (no dash back)', unit='m',
                                     low=0.05, high=10.0, live=True)
    search_climb_time: float = param(2.5, 'time given to reach the next search height', unit='s', low=0.0,
                                     high=30.0, live=True)
    # The front camera reads the marker only about 10-15 degrees below the horizon (blur, gain, noise, 1.5 Mbit/s):
    # higher, the pad is under the view (it ends about 18 degrees down); lower, the marker is too foreshortened.
    search_far_altitude: float = param(0.75, 'front-camera search height for pads about 2.5-4 m away', unit='m',
                                       low=0.25, high=3.0, live=True)
    search_mid_altitude: float = param(0.5, 'front-camera search height for pads about 1.6-2.5 m away', unit='m',
                                       low=0.25, high=3.0, live=True)
    search_low_altitude: float = param(0.3, 'front-camera search height for pads about 1.2-1.8 m away (nearer ones: '
                                       'the bottom-camera look)', unit='m', low=0.25, high=3.0, live=True)
    search_kp_z: float = param(0.6, 'height gain while searching (no overshoot on the way down from high)',
                               unit='1/s', low=0.05, high=5.0, live=True)
    sigma_known: float = param(0.15, 'the pad counts as known below this position sigma', unit='m', low=0.01,
                               high=5.0, live=True)
    descend_sigma_max: float = param(0.04, 'never descend on a vaguer estimate', unit='m', low=0.005, high=1.0,
                                     live=True)
    lost_sigma: float = param(0.08, 'the marker counts as lost above this position sigma', unit='m', low=0.01,
                              high=5.0, live=True)
    lost_hold: float = param(1.0, 'a lost marker is held for this long before climbing and retrying', unit='s',
                             low=0.0, high=30.0, live=True)
    unseen_sigma: float = param(0.03, 'above this sigma the filter has had no fix for a while (a fix gives under '
                                '0.01)', unit='m', low=0.005, high=1.0, live=True)
    bottom_view: float = param(0.15, "footprint radius per metre of height where the bottom camera sees a pad",
                               unit='m/m', low=0.01, high=2.0, live=True)
    align_view_margin: float = param(0.7, 'align comes down from a search height no lower than where the pad lies '
                                     'within this share of the bottom footprint', low=0.1, high=1.0, live=True)
    view_ahead: float = param(0.055, "the bottom image's centre lies this far ahead of the camera per metre of "
                              'height', unit='m/m', low=-0.5, high=0.5, live=True)
    blind_time: float = param(4.0, 'align flies to the pad on dead reckoning this long at most (the switch distance '
                              'at switch_speed is 3 s)', unit='s', low=0.1, high=30.0, live=True)
    relocate_look_time: float = param(8.0, "the relocation's climb to search_wide_altitude, looking down and "
                                      "turning in steps", unit='s', low=0.0, high=60.0, live=True)
    relocate_front_look_time: float = param(4.0, "a relocation's first look, with the front camera at where the "
                                            'pad should be, when the drone is far enough from it for that camera '
                                            '(1.2 m or more)', unit='s', low=0.0, high=60.0, live=True)
    found_sigma: float = param(0.06, 'a relocation counts the pad found again below this sigma (under lost_sigma: a '
                               'fix, not the estimate passing by)', unit='m', low=0.005, high=1.0, live=True)
    max_retries: int = param(3, 'retries (climb back and start over) before aborting', low=0, high=20, live=True)
    estimate_timeout: float = param(0.3, 'an estimate older than this is stale: hover', unit='s', low=0.05,
                                    high=5.0, live=True)
    takeoff_timeout: float = param(10.0, 'longest take-off', unit='s', low=1.0, high=120.0, live=True)
    search_timeout: float = param(90.0, 'longest search (the look, three turns and the wide look take about 45 s)',
                                  unit='s', low=1.0, high=600.0, live=True)
    approach_timeout: float = param(30.0, 'longest approach', unit='s', low=1.0, high=600.0, live=True)
    align_timeout: float = param(20.0, 'longest align', unit='s', low=1.0, high=600.0, live=True)
    relocate_timeout: float = param(70.0, 'longest relocation (the front look, the wide look and the front turns '
                                    'at three heights take about 60 s)', unit='s', low=1.0, high=600.0, live=True)
    descend_timeout: float = param(20.0, 'longest descent', unit='s', low=1.0, high=600.0, live=True)
    touchdown_retreat: float = param(0.06, 'farther than this off the pad in the touchdown before the land command '
                                     '(a gust, or a link drop that left it hovering near the floor): back to align',
                                     unit='m', low=0.01, high=1.0, live=True)
    touchdown_keep: float = param(0.09, 'with no retry left, a touchdown this near the pad lands on it rather than '
                                  "aborting (an abort lands where the drone is, too): the A4 sheet's half-width is "
                                  '10.5 cm', unit='m', low=0.01, high=1.0, live=True)
    touchdown_timeout: float = param(6.0, 'longest touchdown: then the land command (again), wherever the height '
                                     'estimate says the drone is', unit='s', low=0.5, high=60.0, live=True)
    battery_min: float = param(0.15, 'below this battery fraction, land now', low=0.0, high=0.9, live=True)
    geofence: float = param(6.0, "farther than this from where the landing began (take-off, or the start request "
                            "in the air), dead-reckoned on the drone's own flow and heading whatever the pad's "
                            'estimate says: hover, then land there', unit='m', low=0.5, high=100.0, live=True)
    pad_follow_tilt: float = param(0.7, "how much of the tilt limit a moving pad's own motion may take (its speed "
                                   'and its acceleration or turn: what the drone needs only to keep up); beyond '
                                   'it the pad is too fast to land on: the drone follows without descending, and '
                                   'aborts after fast_pad_timeout', low=0.05, high=1.0, live=True)
    fast_pad_timeout: float = param(10.0, 'how long a pad may stay too fast to land on before the landing is '
                                    'aborted', unit='s', low=0.5, high=600.0, live=True)
    link_quiet: float = param(0.3, 'no IMU from the drone for this long: hover and decide nothing new until it '
                              'comes back (navdata comes at 50 Hz: 15 packets in a row lost)', unit='s', low=0.05,
                              high=5.0, live=True)
    link_loss_time: float = param(5.0, 'a link drop (no navdata) shorter than this is ridden out hovering, then the '
                                  'landing resumes; longer, abort (the failsafe). The firmware hovers 2 s after its '
                                  'last command; in 5 s a hovering drone drifts 15 cm on its flow bias (3 cm/s), '
                                  'still under the bottom view at the approach height', unit='s', low=0.0,
                                  high=60.0, live=True)
    failsafe: str = param('land', 'what an abort does: land in place, or hover', choices=('land', 'hover'),
                          live=True)
    command_rate_limit: float = param(4.0, 'how fast a command may change', unit='1/s', low=0.1, high=100.0,
                                      live=True)
    limits: DroneLimits = field(default_factory=DroneLimits)

    def check(self) -> None:
        """The cross-checks of the fields; ValueError naming the parameter."""
        if self.retreat_radius <= self.acceptance_radius:
            raise ValueError('parameter retreat_radius: must exceed acceptance_radius')
        if self.found_sigma >= self.lost_sigma:
            raise ValueError('parameter found_sigma: must be below lost_sigma')
