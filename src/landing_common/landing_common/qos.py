"""The commander's QoS, shared by the one who commands (landing_controller) and the one who obeys (ardrone_driver with
commander_only): liveliness asserted by each message, within a second. A publisher that offers less (every default
one) is incompatible with it, so the driver never matches it and never obeys it."""
from __future__ import annotations

from rclpy.duration import Duration
from rclpy.qos import LivelinessPolicy, QoSProfile, ReliabilityPolicy

COMMANDER_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE,
                           liveliness=LivelinessPolicy.MANUAL_BY_TOPIC,
                           liveliness_lease_duration=Duration(seconds=1.0))
