"""The driver's messages built without rclpy, so the node and landing_bringup's lockstep run publish and hand on the
same: a navdata packet as ardrone_autonomy's sensor messages (ardrone/imu, ardrone/velocity, ardrone/sonar), and a
camera calibration as the camera_info of a stream's resolution."""
from __future__ import annotations

from dataclasses import dataclass

import yaml
from builtin_interfaces.msg import Time
from geometry_msgs.msg import TwistStamped
from sensor_msgs.msg import CameraInfo, Imu, Range

from . import conversions
from .navdata import Navdata


@dataclass(frozen=True)
class Variances:
    """The diagonal variances the driver reports (its orientation_, angular_velocity_ and linear_acceleration_
    variance parameters)."""
    orientation: float
    angular_velocity: float
    linear_acceleration: float


def sensor_messages(packet: Navdata, stamp: Time, frame: str,
                    variances: Variances) -> tuple[Imu | None, TwistStamped | None, Range | None]:
    """The IMU, flow velocity and sonar range the packet carries, each None when it does not (a demo packet has no
    sonar; a bootstrap packet nothing)."""
    imu = None
    att = conversions.attitude(packet)
    if att is not None:
        imu = Imu()
        imu.header.stamp, imu.header.frame_id = stamp, frame
        imu.orientation.x, imu.orientation.y, imu.orientation.z, imu.orientation.w = att.quaternion()
        imu.orientation_covariance = _diagonal(variances.orientation)
        gyro, acc = conversions.angular_velocity(packet), conversions.linear_acceleration(packet)
        if gyro is not None:
            imu.angular_velocity.x, imu.angular_velocity.y, imu.angular_velocity.z = gyro
            imu.angular_velocity_covariance = _diagonal(variances.angular_velocity)
        else:
            imu.angular_velocity_covariance[0] = -1.0
        if acc is not None:
            imu.linear_acceleration.x, imu.linear_acceleration.y, imu.linear_acceleration.z = acc
            imu.linear_acceleration_covariance = _diagonal(variances.linear_acceleration)
        else:
            imu.linear_acceleration_covariance[0] = -1.0
    twist = None
    velocity = conversions.velocity(packet)
    if velocity is not None:
        twist = TwistStamped()
        twist.header.stamp, twist.header.frame_id = stamp, frame
        twist.twist.linear.x, twist.twist.linear.y, twist.twist.linear.z = velocity
    sonar = None
    distance = conversions.sonar_range(packet)
    if distance is not None:
        sonar = Range(radiation_type=Range.ULTRASOUND, field_of_view=0.44, min_range=0.2, max_range=6.0,
                      range=float(distance))
        sonar.header.stamp, sonar.header.frame_id = stamp, frame
    return imu, twist, sonar


def _diagonal(variance: float) -> list[float]:
    return [variance, 0.0, 0.0, 0.0, variance, 0.0, 0.0, 0.0, variance]


def _scale_centre(c: float, scale: float) -> float:
    return (c + 0.5) * scale - 0.5  # pixel centres sit at integer coordinates


def camera_info_from_yaml(path: str, frame_id: str, scale: float = 1.0) -> CameraInfo:
    """A CameraInfo from a camera_calibration_parsers YAML, scaled for another stream resolution (2 for 720p)."""
    with open(path) as f:
        data = yaml.safe_load(f)
    k = [float(v) for v in data['camera_matrix']['data']]
    p = [float(v) for v in data['projection_matrix']['data']]
    k[0], k[1], k[4] = k[0] * scale, k[1] * scale, k[4] * scale
    k[2], k[5] = _scale_centre(k[2], scale), _scale_centre(k[5], scale)
    p[0], p[1], p[3], p[5], p[7] = (v * scale for v in (p[0], p[1], p[3], p[5], p[7]))
    p[2], p[6] = _scale_centre(p[2], scale), _scale_centre(p[6], scale)
    msg = CameraInfo(width=round(data['image_width'] * scale), height=round(data['image_height'] * scale),
                     distortion_model=data.get('distortion_model', 'plumb_bob'))
    msg.header.frame_id = frame_id
    msg.k, msg.p = k, p
    msg.d = [float(v) for v in data['distortion_coefficients']['data']]
    msg.r = [float(v) for v in data['rectification_matrix']['data']]
    return msg


def camera_info_for_image(path: str, frame_id: str, width: int, height: int) -> CameraInfo:
    """The calibration in `path` scaled to an image of width x height; ValueError for another aspect ratio."""
    with open(path) as f:
        data = yaml.safe_load(f)
    scale = width / data['image_width']
    if abs(height / data['image_height'] - scale) > 1e-3 * scale:
        raise ValueError(f'{path}: calibration {data["image_width"]}x{data["image_height"]} does not fit an image of '
                         f'{width}x{height} (another aspect ratio)')
    return camera_info_from_yaml(path, frame_id, scale)
