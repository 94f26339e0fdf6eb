"""landing_controller_node's entry point: Ctrl-C and SIGTERM are taken from its first line, before the node's imports
(rclpy and the rest: a second or more on a busy machine), and end it quietly with exit 0 at any moment."""
from landing_common.signals import stop_on_signals


def main() -> int:
    """The landing_controller_node executable: stop signals taken on the first line, then the node."""
    stop = stop_on_signals()
    from .node import main as run
    return run(stop=stop)
