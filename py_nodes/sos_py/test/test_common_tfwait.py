import pytest

from sos_py.common.tfwait import tf_wait_s


def test_a_clock_behind_the_stamp_waits_until_past_it():
    # image at 5.8 s seen while the node's clock still reads 5.7 s
    assert tf_wait_s(5.8, 5.7, 0.1) == pytest.approx(0.2)


def test_a_clock_past_the_stamp_waits_the_plain_timeout():
    assert tf_wait_s(5.8, 5.85, 0.1) == 0.1
    assert tf_wait_s(5.8, 9.0, 0.1) == 0.1
