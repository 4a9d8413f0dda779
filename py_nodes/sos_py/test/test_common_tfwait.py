import pytest

from sos_py.common.tfwait import tf_wait_s


def test_a_clock_behind_the_stamp_waits_until_past_it():
    # image at 5.8 s seen while the node's clock still reads 5.7 s
    assert tf_wait_s(5.8, 5.7, 0.1) == pytest.approx(0.2)


def test_a_clock_past_the_stamp_waits_the_plain_timeout():
    assert tf_wait_s(5.8, 5.85, 0.1) == 0.1
    assert tf_wait_s(5.8, 9.0, 0.1) == 0.1


def test_a_stopped_clock_gives_up_after_the_wall_cap():
    # strict lockstep: the simulated clock stands still while the node waits
    import time

    from sos_py.common.tfwait import wait_until
    t0 = time.monotonic()
    assert not wait_until(lambda: False, lambda: 12.3, 12.3, 0.1, wall_cap_s=0.2)
    assert 0.25 < time.monotonic() - t0 < 1.0


def test_a_transform_that_arrives_is_taken_at_once():
    from sos_py.common.tfwait import wait_until
    polls = iter([False, False, True])
    assert wait_until(lambda: next(polls), lambda: 5.0, 5.0, 0.1, wall_cap_s=5.0)


def test_a_running_clock_ends_the_wait_at_the_stamp_plus_timeout():
    import time

    from sos_py.common.tfwait import wait_until
    t0 = time.monotonic()
    assert not wait_until(lambda: False, lambda: 5.0 + 10 * (time.monotonic() - t0), 5.0, 0.5, wall_cap_s=5.0)
    assert time.monotonic() - t0 < 0.5                  # 0.5 s of a clock running 10x
