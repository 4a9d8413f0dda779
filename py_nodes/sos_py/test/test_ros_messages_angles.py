"""Angles in messages are radians (REP-103), the VOP core's are degrees: ``ros/messages.py`` is the
one place that converts. A degree value where a message wants radians fails these round trips,
and a bag recorded with sos_msgs 0.1.0 (``yaw_deg``, ``yaw_bins_deg``) still reads."""
import io
import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rospy")
try:
    from sos_msgs.msg import ExistenceBeliefArray, VopGrid
except ImportError:
    pytest.skip("sos_msgs is not built (source devel/setup.bash)", allow_module_level=True)
if "angle_bin" not in VopGrid.__slots__:
    pytest.fail("sos_msgs was built before VopGrid.angle_bin (rad): rebuild it (./sos setup)", pytrace=False)

from geometry_msgs.msg import PoseWithCovariance  # noqa: E402
from std_msgs.msg import Header  # noqa: E402

from sos_py.far.guess import FarSummary  # noqa: E402
from sos_py.ros import messages  # noqa: E402
from sos_py.vop.vop import Vop, VopError  # noqa: E402

OLD_MSGS = Path(__file__).parent / "data" / "sos_msgs_0.1.0"
YAW_DEG = 100.0                            # the object's map-frame yaw: 1.745 rad


def _summary() -> FarSummary:
    s = FarSummary(3, eps={"cup": 0.8, "mug": 0.3})
    s.yaw["cup"] = math.radians(YAW_DEG)
    s.yaw_bins["cup"] = np.radians([0.0, 90.0, 180.0, 270.0])
    s.yaw_belief["cup"] = np.array([0.1, 0.6, 0.2, 0.1])
    return s


def _wire(msg):
    buf = io.BytesIO()
    msg.serialize(buf)
    return type(msg)().deserialize(buf.getvalue())


def test_belief_yaw_travels_in_radians_and_reaches_the_vop_core_in_degrees():
    m = messages.existence_belief(7, PoseWithCovariance(), _summary(), ["cup", "mug"], True, Header())
    back = _wire(ExistenceBeliefArray(beliefs=[m])).beliefs[0]
    cup, mug = back.beliefs
    assert cup.has_yaw and not mug.has_yaw
    assert cup.yaw == pytest.approx(math.radians(YAW_DEG), abs=1e-12)
    assert list(cup.yaw_bins) == pytest.approx([0.0, math.pi / 2, math.pi, 1.5 * math.pi], abs=1e-12)
    again = messages.far_summary_of(back)
    assert again.yaw["cup"] == pytest.approx(math.radians(YAW_DEG), abs=1e-12)
    vq = {q.query: q for q in messages.vop_query_beliefs(back, {"cup", "mug"})}
    assert vq["cup"].yaw_deg == pytest.approx(YAW_DEG, abs=1e-9)
    assert list(vq["cup"].yaw_bins_deg) == pytest.approx([0.0, 90.0, 180.0, 270.0], abs=1e-9)
    assert vq["mug"].yaw_deg == 0.0 and len(vq["mug"].yaw_bins_deg) == 0
    assert [q.query for q in messages.vop_query_beliefs(back, {"mug"})] == ["mug"]


@pytest.mark.parametrize("bin_deg", [10.0, 30.0, 90.0])
def test_vop_grid_angle_bin_is_radians_and_round_trips(bin_deg):
    n = int(360 / bin_deg)
    p = np.linspace(0.0, 1.0, n * 3).reshape(n, 3)
    v = Vop("cup", bin_deg, [0.4, 0.8, 1.2, 1.6], p)
    m = _wire(messages.vop_grid(v))
    assert m.angle_bin == pytest.approx(math.radians(bin_deg), rel=1e-6)
    assert (m.n_angle, m.n_dist) == (n, 3)
    back = messages.vop_of(m)
    assert back.angle_bin_deg == bin_deg                    # exact: float32 on the wire, n bins to the circle
    np.testing.assert_allclose(back.p, p, atol=1e-6)
    np.testing.assert_allclose(back.value([bin_deg / 2], [0.5]), v.value([bin_deg / 2], [0.5]), atol=1e-6)


def test_vop_grid_with_the_bin_width_in_degrees_is_refused_naming_the_unit():
    m = messages.vop_grid(Vop("cup", 30.0, [0.4, 0.8], np.full((12, 1), 0.5)))
    m.angle_bin = 30.0
    with pytest.raises(VopError, match="angle_bin 30 rad.*radians"):
        messages.vop_of(m)
    m.angle_bin, m.p = math.radians(30.0), m.p[:-1]
    with pytest.raises(VopError, match="11 values in p for 12 x 1"):
        messages.vop_of(m)


def _old_classes(new_cls, name: str) -> dict:
    """``new_cls`` and the types it holds, with ``name`` as sos_msgs 0.1.0 defined it (what an old
    bag's connection header records)."""
    import genpy.dynamic
    old = (OLD_MSGS / f"{name}.msg").read_text()
    sep = "=" * 80 + "\n"
    parts = new_cls._full_text.split(sep)
    head = f"MSG: sos_msgs/{name}\n"
    hits = [i for i, p in enumerate(parts) if p.startswith(head)]
    if new_cls._type == f"sos_msgs/{name}":
        parts[0] = old
    else:
        assert len(hits) == 1, f"{name} is not in {new_cls._type}'s definition"
        parts[hits[0]] = head + old
    return genpy.dynamic.generate_dynamic(new_cls._type, sep.join(parts))


def test_inspect_reads_a_bag_recorded_with_the_degree_messages(tmp_path):
    import rosbag
    import rospy
    from nav_msgs.msg import Odometry

    from sos_msgs.msg import MissionStatus
    from sos_py.report.inspect import read_bag, rebuild
    old = _old_classes(ExistenceBeliefArray, "QueryBelief")
    OldArray, OldBelief, OldQuery = (old[f"sos_msgs/{t}"] for t in ("ExistenceBeliefArray", "ExistenceBelief",
                                                                     "QueryBelief"))
    OldGrid = _old_classes(VopGrid, "VopGrid")["sos_msgs/VopGrid"]
    assert OldArray._md5sum != ExistenceBeliefArray._md5sum and OldGrid._md5sum != VopGrid._md5sum
    bag = tmp_path / "old.bag"
    with rosbag.Bag(str(bag), "w") as b:
        for k in range(5):
            t = rospy.Time.from_sec(1.0 + k)
            o = Odometry()
            o.header.stamp, o.pose.pose.position.x, o.pose.pose.orientation.w = t, 0.5 * k, 1.0
            b.write("/odom", o, t)
            s = MissionStatus(phase="detect" if k < 4 else "done", message="budget: used" if k == 4 else "",
                              strategy="full", queries=["cup"], elapsed_s=float(k), distance_m=0.5 * k)
            s.header.stamp = t
            b.write("/mission/status", s, t)
            arr = OldArray(beliefs=[OldBelief(object_id=3, n_views=k, beliefs=[
                OldQuery(query="cup", ep=0.7, yaw_bins_deg=[0.0, 90.0, 180.0, 270.0],
                         yaw_belief=[0.1, 0.6, 0.2, 0.1], yaw_deg=YAW_DEG)])])
            arr.header.stamp = t
            b.write("/beliefs", arr, t)
        b.write("/vop", OldGrid(object_class="cup", angle_bin_deg=30.0, n_angle=12, n_dist=1, p=[0.5] * 12),
                rospy.Time.from_sec(5.0))
    d = read_bag(bag)
    assert d["topics"]["/beliefs"] == 5 and d["topics"]["/vop"] == 1
    rep = rebuild(d)
    assert rep["status"] == "budget" and rep["path_length_m"] == pytest.approx(2.0)
    with rosbag.Bag(str(bag)) as b:                       # rosbag hands the recorded definitions back
        _, grid, _ = next(b.read_messages(topics=["/vop"]))
        _, beliefs, _ = next(b.read_messages(topics=["/beliefs"]))
    assert grid.angle_bin_deg == 30.0 and not hasattr(grid, "angle_bin")
    assert beliefs.beliefs[0].beliefs[0].yaw_deg == YAW_DEG
