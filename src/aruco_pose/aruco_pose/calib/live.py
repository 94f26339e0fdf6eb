"""Views taken live from an image topic (remap `image`), as cameracalibrator takes them: each frame where the board
is found sharp and far enough from every view taken is kept, and the coverage printed; the AR.Drone's camera is
switched first through the driver's ardrone/camera service when asked."""
from __future__ import annotations

import numpy as np
import rclpy
from rclpy.node import Node
from rclpy.qos import qos_profile_sensor_data
from sensor_msgs.msg import Image
from std_srvs.srv import SetBool

from ..image import ImageError, to_gray
from .views import Collection

SERVICE_WAIT = 5.0  # s for the driver's camera service


class Collector(Node):
    """Feeds every frame of `image` to a Collection until its coverage is full or it has max_views."""

    def __init__(self, collection: Collection, max_views: int):
        super().__init__('calibrate')
        self.collection, self.max_views = collection, max_views
        self.frames, self.bad = 0, 0
        self.background: np.ndarray | None = None
        self.error: str | None = None
        self.create_subscription(Image, 'image', self.on_image, qos_profile_sensor_data)

    def on_image(self, msg: Image) -> None:
        """One frame: taken, refused, or (another image size) the end of the collection with its reason."""
        self.frames += 1
        try:
            gray = to_gray(msg.encoding, msg.width, msg.height, msg.step, msg.data)
        except ImageError as exc:
            self.bad += 1
            self.get_logger().warning(f'frame {self.frames} refused: {exc}', throttle_duration_sec=5.0)
            return
        try:
            view = self.collection.add(f'frame {self.frames}', np.array(gray))
        except ValueError as exc:
            self.error = str(exc)
            return
        if view is not None:
            self.background = self.background if self.background is not None else np.array(gray)
            print(self.collection.progress(), flush=True)

    def done(self) -> bool:
        """Full coverage, max_views, or an error."""
        return self.error is not None or self.collection.full() or len(self.collection.views) >= self.max_views

    def switch_camera(self, camera: str) -> None:
        """ardrone/camera (true: bottom); ValueError when the driver does not answer."""
        client = self.create_client(SetBool, 'ardrone/camera')
        if not client.wait_for_service(timeout_sec=SERVICE_WAIT):
            raise ValueError(f'--camera {camera}: no ardrone/camera service within {SERVICE_WAIT:.0f} s (is the '
                             f'driver running on this ROS_DOMAIN_ID?)')
        future = client.call_async(SetBool.Request(data=camera == 'bottom'))
        rclpy.spin_until_future_complete(self, future, timeout_sec=SERVICE_WAIT)
        if future.result() is None or not future.result().success:
            raise ValueError(f'--camera {camera}: the driver did not switch the stream')
        print(f'switched the stream to the {camera} camera', flush=True)


def collect(collection: Collection, ros_args: list[str], camera: str | None, max_views: int,
            timeout: float | None) -> np.ndarray | None:
    """Views from the topic until the coverage is full, max_views, timeout s or Ctrl-C; returns a grey view to draw
    over. ValueError when the camera cannot be switched or the images change size."""
    rclpy.init(args=['calibrate', *ros_args])
    node = Collector(collection, max_views)
    topic = node.resolve_topic_name('image')
    print(f'collecting views from {topic}: move the board around the image, tilted, '
          f'near and far; Ctrl-C to stop', flush=True)
    try:
        if camera:
            node.switch_camera(camera)
        start = node.get_clock().now()
        while rclpy.ok() and not node.done():
            rclpy.spin_once(node, timeout_sec=0.2)
            if timeout is not None and (node.get_clock().now() - start).nanoseconds * 1e-9 > timeout:
                print(f'{timeout:.0f} s passed: calibrating from the views taken', flush=True)
                break
    except KeyboardInterrupt:
        print('stopped: calibrating from the views taken', flush=True)
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.try_shutdown()
    if node.error:
        raise ValueError(node.error)
    if node.frames == 0:
        raise ValueError(f'no image came on {topic}')
    return node.background
