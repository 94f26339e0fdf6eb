"""land's entry point: Ctrl-C and SIGTERM are taken from its first line, before the imports (rclpy, OpenCV, the
cores: a second or more), so that an early one ends it quietly with 130 too."""
from landing_common.signals import stop_on_signals


def land() -> int:
    """The land executable: stop signals taken on the first line, then the orchestrator."""
    stop = stop_on_signals()
    from .land import main
    return main(stop=stop)


def preflight() -> int:
    """The preflight executable: land --preflight-only (the driver, and the simulated drone without --drone-ip)."""
    import sys
    stop = stop_on_signals()
    from .land import main
    return main(['--preflight-only', *sys.argv[1:]], stop=stop)
