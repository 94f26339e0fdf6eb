"""The driver's parameters without ROS (DriverConfig's fields) and the configuration it sends the drone
when the link comes up. The node declares them; landing_bringup's lockstep run reads the same names from the YAML."""
from __future__ import annotations

from dataclasses import dataclass

from landing_common.parameters import Spec, param, specs_of

CODECS = {'360p': 0x81, '720p': 0x83}
ALL_OPTIONS = (1 << 28) - 1


@dataclass
class DriverConfig:
    """The driver's parameters, the one source of each default, unit, range and meaning. All read-only: the link
    and the drone's configuration are set up from them when the node starts."""

    drone_ip: str = param('192.168.1.1', 'address of the drone')
    at_port: int = param(5556, 'UDP port of AT commands on the drone', low=1, high=65535)
    navdata_port: int = param(5554, 'UDP port of navdata on the drone', low=1, high=65535)
    video_port: int = param(5555, 'TCP port of the video stream on the drone', low=1, high=65535)
    navdata_local_port: int = param(5554, 'local UDP port navdata arrives on (0: any free port)', low=0, high=65535)
    navdata_full: bool = param(True, 'all navdata options at 200 Hz (false: demo at 15 Hz)')
    navdata_rate: float = param(50.0, "ardrone/imu, velocity and sonar are published at most this often (as "
                                "ardrone_autonomy's looprate; 0: every packet, its realtime_navdata)", unit='Hz',
                                low=0.0, high=1000.0)
    video: bool = param(True, 'receive and publish the video stream')
    video_codec: str = param('360p', "the H.264 stream's size (config/landing.yaml sets 720p: the paper's start "
                             'needs it to read the marker from 2.7 m)', choices=tuple(CODECS))
    euler_angle_max: float = param(0.21, 'largest tilt a full roll or pitch command asks for', unit='rad', low=0.05,
                                   high=0.52)
    control_vz_max: float = param(0.7, 'climb rate of a full gaz command', unit='m/s', low=0.2, high=2.0)
    control_yaw: float = param(1.75, 'turn rate of a full yaw command', unit='rad/s', low=0.7, high=6.11)
    altitude_max: float = param(3.0, 'highest altitude the drone climbs to', unit='m', low=0.5, high=100.0)
    outdoor: bool = param(False, "outdoor flight (the drone's own limits differ)")
    flight_without_shell: bool = param(False, 'flying without the indoor hull')
    command_timeout: float = param(0.5, 'no cmd_vel for this long: hover', unit='s', low=0.05, high=5.0)
    commander_only: bool = param(False, 'obey cmd_vel, takeoff and reset only from the landing controller (its '
                                 'QoS), ignoring and counting every other publisher (land sets it; false: anyone, '
                                 'for manual flying)')
    navdata_timeout: float = param(1.0, 'no navdata for this long: disconnected', unit='s', low=0.2, high=10.0)
    video_min_latency: float = param(0.075, 'smallest delay from capture to arrival of a frame', unit='s', low=0.0,
                                     high=1.0)
    switch_settle: float = param(0.25, 'frames are dropped for this long after a camera switch is acknowledged (the '
                                 'largest video latency)', unit='s', low=0.0, high=2.0)
    front_calibration: str = param('', 'front camera calibration YAML (empty: the installed one)')
    bottom_calibration: str = param('', 'bottom camera calibration YAML (empty: the installed one)')
    base_frame: str = param('base_link', 'frame of Imu, velocity and sonar')
    front_camera_frame: str = param('ardrone_front_optical', 'frame_id of front images')
    bottom_camera_frame: str = param('ardrone_bottom_optical', 'frame_id of bottom images')
    orientation_variance: float = param(1e-4, 'Imu orientation variance', unit='rad^2', low=1e-9, high=10.0)
    angular_velocity_variance: float = param(1e-4, 'Imu angular velocity variance', unit='(rad/s)^2', low=1e-9,
                                             high=10.0)
    linear_acceleration_variance: float = param(1e-2, 'Imu linear acceleration variance', unit='(m/s^2)^2',
                                                low=1e-9, high=100.0)
    velocity_variance: float = param(1e-2, 'optical-flow velocity variance', unit='(m/s)^2', low=1e-9, high=100.0)


def parameter_specs() -> list[Spec]:
    """The driver's parameters, in declaration order."""
    return specs_of(DriverConfig)


def initial_configs(p: dict, ids: tuple[str, str, str]) -> list[tuple[str, object]]:
    """The CONFIG keys and values the driver sends a drone that (re)started, from its parameters p."""
    session, profile, application = ids
    return [
        ('custom:session_id', session), ('custom:profile_id', profile), ('custom:application_id', application),
        ('general:navdata_demo', not p['navdata_full']),
        ('general:navdata_options', ALL_OPTIONS if p['navdata_full'] else 65537),
        ('control:outdoor', p['outdoor']), ('control:flight_without_shell', p['flight_without_shell']),
        ('control:euler_angle_max', f"{p['euler_angle_max']:.4f}"),
        ('control:control_vz_max', int(round(p['control_vz_max'] * 1000))),
        ('control:control_yaw', f"{p['control_yaw']:.4f}"),
        ('control:altitude_max', int(round(p['altitude_max'] * 1000))),
        ('video:video_codec', CODECS[p['video_codec']]), ('video:video_channel', 0),
    ]
