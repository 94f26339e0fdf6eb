"""Labelling frames across a camera switch: no frame of the old camera gets the new label, and the stream resumes as
soon as it can."""
from ardrone_driver.camera_switch import CameraSwitch


def _switching_to_bottom(acknowledged_at: float | None = None) -> CameraSwitch:
    """A front stream (stream_id 0) from t = 0 asked to switch to the bottom camera, acknowledged at that time."""
    switch = CameraSwitch('front', settle=0.25)
    switch.label(0, 0.0)
    switch.request('bottom')
    if acknowledged_at is not None:
        switch.acknowledged(acknowledged_at)
    return switch


def test_without_a_switch_every_frame_is_the_current_camera():
    switch = CameraSwitch('front')
    assert [switch.label(0, t) for t in (0.0, 0.1)] == ['front', 'front']
    assert switch.request('front') is False and switch.pending is None


def test_frames_are_dropped_until_the_acknowledgement_has_settled():
    switch = CameraSwitch('front', settle=0.25)
    switch.label(0, 0.0)
    assert switch.request('bottom') and switch.pending == 'bottom'
    assert switch.label(0, 0.05) is None  # not acknowledged yet: it may be either camera
    switch.acknowledged(0.1)
    switch.acknowledged(0.3)  # only the first acknowledgement counts
    assert switch.label(0, 0.2) is None  # the front camera's frames still in flight
    assert switch.label(0, 0.36) == 'bottom' and switch.camera == 'bottom' and switch.pending is None
    assert switch.dropped == 2


def test_a_new_stream_id_ends_the_wait_at_once():
    switch = _switching_to_bottom()
    assert switch.label(0, 0.05) is None
    assert switch.label(1, 0.06) == 'bottom'  # the emulated drone's bottom stream, before the acknowledgement
    assert switch.label(1, 0.1) == 'bottom'


def test_asking_again_for_the_camera_being_switched_to_does_not_restart_the_wait():
    switch = _switching_to_bottom(acknowledged_at=0.1)
    assert switch.request('bottom') is False
    assert switch.label(0, 0.4) == 'bottom'


def test_switching_back_before_the_first_switch_completed_waits_again():
    switch = _switching_to_bottom(acknowledged_at=0.1)
    assert switch.request('front') and switch.pending == 'front'
    assert switch.label(0, 0.4) is None  # the bottom camera's frames may be in flight: the new switch is unacknowledged
    switch.acknowledged(0.5)
    assert switch.label(0, 0.8) == 'front'
