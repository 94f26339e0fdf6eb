"""The driver's parameters without ROS (name: default, description, range) and the configuration it sends the drone
when the link comes up. The node declares them; landing_bringup's lockstep run reads the same names from the YAML."""
from __future__ import annotations

CODECS = {'360p': 0x81, '720p': 0x83}
ALL_OPTIONS = (1 << 28) - 1


def parameter_specs() -> dict[str, tuple]:
    """name: (default, description, (low, high) or None)."""
    return {
        'drone_ip': ('192.168.1.1', 'address of the drone', None),
        'at_port': (5556, 'UDP port of AT commands on the drone', (1, 65535)),
        'navdata_port': (5554, 'UDP port of navdata on the drone', (1, 65535)),
        'video_port': (5555, 'TCP port of the video stream on the drone', (1, 65535)),
        'navdata_local_port': (5554, 'local UDP port navdata arrives on (0 = any free port)', (0, 65535)),
        'navdata_full': (True, 'all navdata options at 200 Hz (false: demo at 15 Hz)', None),
        'navdata_rate': (50.0, 'ardrone/imu, velocity and sonar published at most this often (as '
                               'ardrone_autonomy\'s looprate; 0: every packet, its realtime_navdata), Hz',
                         (0.0, 1000.0)),
        'video': (True, 'receive and publish the video stream', None),
        'video_codec': ('360p', '360p or 720p H.264 stream', None),
        'euler_angle_max': (0.21, 'largest tilt a full roll/pitch command asks, rad', (0.05, 0.52)),
        'control_vz_max': (0.7, 'vertical speed of a full gaz command, m/s', (0.2, 2.0)),
        'control_yaw': (1.75, 'yaw rate of a full yaw command, rad/s', (0.7, 6.11)),
        'altitude_max': (3.0, 'highest altitude the drone climbs to, m', (0.5, 100.0)),
        'outdoor': (False, 'outdoor flight (the drone\'s own limits differ)', None),
        'flight_without_shell': (False, 'flying without the indoor hull', None),
        'command_timeout': (0.5, 'no cmd_vel for this long -> hover, s', (0.05, 5.0)),
        'commander_only': (False, 'obey cmd_vel, takeoff and reset only from the landing controller (its '
                                  'QoS), ignoring and counting every other publisher (land sets it; false: '
                                  'anyone, for manual flying)', None),
        'navdata_timeout': (1.0, 'no navdata for this long -> disconnected, s', (0.2, 10.0)),
        'video_min_latency': (0.075, 'smallest delay from capture to arrival of a frame, s', (0.0, 1.0)),
        'switch_settle': (0.25, 'frames dropped for this long after a camera switch is acknowledged (the '
                                'largest video latency), s', (0.0, 2.0)),
        'front_calibration': ('', 'front camera calibration YAML (empty: the installed one)', None),
        'bottom_calibration': ('', 'bottom camera calibration YAML (empty: the installed one)', None),
        'base_frame': ('base_link', 'frame of Imu, velocity and sonar', None),
        'front_camera_frame': ('ardrone_front_optical', 'frame_id of front images', None),
        'bottom_camera_frame': ('ardrone_bottom_optical', 'frame_id of bottom images', None),
        'orientation_variance': (1e-4, 'Imu orientation variance, rad^2', (1e-9, 10.0)),
        'angular_velocity_variance': (1e-4, 'Imu angular velocity variance, (rad/s)^2', (1e-9, 10.0)),
        'linear_acceleration_variance': (1e-2, 'Imu linear acceleration variance, (m/s^2)^2', (1e-9, 100.0)),
        'velocity_variance': (1e-2, 'optical-flow velocity variance, (m/s)^2', (1e-9, 100.0)),
    }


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
