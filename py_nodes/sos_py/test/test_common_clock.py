import pytest

from sos_py.common.clock import ns_of_s, seconds_of_ns, stamp_parts


def test_a_world_clock_reads_what_ros_nodes_read_from_its_stamps():
    genpy = pytest.importorskip("genpy")
    ns = 0
    for _ in range(5000):                       # 500 s of 10 Hz ticks
        ns += ns_of_s(0.1)
        assert seconds_of_ns(ns) == genpy.Time(*stamp_parts(ns)).to_sec()
    assert ns == 500 * 10**9


def test_float_seconds_summed_part_from_the_stamps():
    # why the clock is kept in nanoseconds: summed floats fall off the grid genpy truncates to
    genpy = pytest.importorskip("genpy")
    t, off = 0.0, 0
    for _ in range(100):
        t += 0.1
        off += genpy.Time.from_sec(t).to_sec() != t
    assert off > 0
