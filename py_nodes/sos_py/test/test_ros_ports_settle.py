"""RosPorts.settle (real time): a decision at a reached goal waits for perception of a frame
taken there, bounded in wall time."""
import threading
import time

import pytest

rospy = pytest.importorskip("rospy")
from sos_py.ros import ports as ports_mod          # noqa: E402
from sos_py.ros.lockstep import Inputs             # noqa: E402


def bare_ports(monkeypatch, now, timeout_s=0.6):
    p = ports_mod.RosPorts.__new__(ports_mod.RosPorts)
    p.inputs, p.settle_s, p.settle_timeout = Inputs(ports_mod.INPUTS), 0.3, timeout_s
    monkeypatch.setattr(ports_mod.rospy, "get_time", lambda: now)
    monkeypatch.setattr(ports_mod.rospy, "is_shutdown", lambda: False)
    monkeypatch.setattr(ports_mod.rospy, "logwarn", lambda *a: None)
    return p


def feed(p, events):
    """(delay s, input, stamp) in order, from another thread (the subscribers')."""
    def run():
        for delay, name, stamp in events:
            time.sleep(delay)
            p.inputs.saw(name, stamp)
    th = threading.Thread(target=run, daemon=True)
    th.start()
    return th


@pytest.mark.parametrize("events, settled", [
    # frames answered past a pair's gap after arrival (10.0 s): settled
    ([(0.05, "detections", 10.1), (0.05, "beliefs", 10.1), (0.05, "detections", 10.3),
      (0.05, "beliefs", 10.3)], True),
    # a frame after arrival but within the pair's gap: its second frame not yet answered
    ([(0.05, "detections", 10.1), (0.05, "beliefs", 10.1)], False),
    # detections and beliefs of frames taken on the way only
    ([(0.05, "detections", 9.9), (0.05, "beliefs", 9.9)], False),
    # the far guess never answered the frames after arrival
    ([(0.05, "detections", 10.4), (0.05, "beliefs", 9.9)], False),
])
def test_settle_waits_for_frames_taken_at_the_goal(monkeypatch, events, settled):
    p = bare_ports(monkeypatch, now=10.0)
    th = feed(p, events)
    t0 = time.monotonic()
    assert p.settle() is settled
    th.join()
    if not settled:                 # gave up at the timeout, not before
        assert time.monotonic() - t0 >= 0.6
