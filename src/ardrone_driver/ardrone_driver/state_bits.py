"""The navdata state word's 32 bits (the SDK's ARDRONE_*_MASK, navdata_common.h), as one IntFlag: the driver's
decoder, its controller and AT sessions, and the simulated drone all name a bit by it."""
from __future__ import annotations

from enum import IntFlag


class StateBit(IntFlag):
    """A bit of the drone's state word (navdata header, bytes 4-7)."""

    FLY = 1 << 0                        # flying (set from take-off until landed)
    VIDEO = 1 << 1                      # video enabled
    VISION = 1 << 2                     # vision (tag detection) enabled
    CONTROL_ALGO = 1 << 3               # 0: Euler angle control, 1: angular speed control
    ALTITUDE_CONTROL = 1 << 4           # altitude control active
    USER_FEEDBACK_START = 1 << 5        # the start button is pressed
    COMMAND_ACK = 1 << 6                # a config command was received (cleared by AT*CTRL=5)
    CAMERA = 1 << 7                     # camera ready
    TRAVELLING = 1 << 8                 # travelling mask
    USB = 1 << 9                        # USB key ready
    NAVDATA_DEMO = 1 << 10              # navdata in demo mode (only the demo option)
    NAVDATA_BOOTSTRAP = 1 << 11         # navdata options not configured yet: header and checksum only
    MOTORS_PROBLEM = 1 << 12
    COM_LOST = 1 << 13
    SOFTWARE_FAULT = 1 << 14
    VBAT_LOW = 1 << 15
    USER_EMERGENCY_LANDING = 1 << 16
    TIMER_ELAPSED = 1 << 17
    MAGNETO_NEEDS_CALIBRATION = 1 << 18
    ANGLES_OUT_OF_RANGE = 1 << 19
    WIND = 1 << 20                      # too much wind
    ULTRASOUND_DEAF = 1 << 21
    CUTOUT = 1 << 22                    # a motor cut out
    PIC_VERSION = 1 << 23
    ATCODEC_THREAD_ON = 1 << 24
    NAVDATA_THREAD_ON = 1 << 25
    VIDEO_THREAD_ON = 1 << 26
    ACQ_THREAD_ON = 1 << 27
    CTRL_WATCHDOG = 1 << 28             # the control loop ran late
    ADC_WATCHDOG = 1 << 29
    COM_WATCHDOG = 1 << 30              # no AT command for 2 s: the drone hovers (AT*COMWDG clears it)
    EMERGENCY = 1 << 31


def bit_names() -> dict[int, str]:
    """Bit number -> lower-case name, for a packet's flags."""
    return {flag.value.bit_length() - 1: flag.name.lower() for flag in StateBit}
