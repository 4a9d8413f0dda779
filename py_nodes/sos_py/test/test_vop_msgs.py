"""sos_msgs/Viewpoint carries eq. 7 per served blob (success_per_blob), parallel to object_ids."""
import io
import math

import pytest

pytest.importorskip("rospy")
try:
    from sos_msgs.msg import Viewpoint as ViewpointMsg, ViewpointArray
except ImportError:
    pytest.skip("sos_msgs is not built (source devel/setup.bash)", allow_module_level=True)

from sos_py.mission.record import build_msgs
from sos_py.vop.viewpoints import Viewpoint

if "success_per_blob" not in ViewpointMsg.__slots__:
    pytest.fail("sos_msgs was built before Viewpoint.success_per_blob: rebuild it (./sos setup)",
                pytrace=False)


def _joint() -> Viewpoint:
    # a viewpoint serving blobs 4 and 9: eq. 7 per blob, their product for the pair
    return Viewpoint(id=3, pose=(1.0, 2.0, 0.5), object_ids=[9, 4], potential=0.7,
                     success_probability=0.8 * 0.6, success_by_object={4: 0.6, 9: 0.8},
                     rb_by_object={4: {"mug": 0.6}, 9: {"cup": 0.8}}, p_found_by_object={4: 0.5, 9: 0.7},
                     approach=[(1.0, 2.0, 0.5), (1.1, 2.1, 0.5)], path_length_m=math.inf)


def test_record_fills_success_per_blob_in_object_order_and_round_trips():
    (topic, arr), _ = build_msgs("viewpoints", [_joint()], 1.0)
    assert topic == "/viewpoints"
    m = arr.viewpoints[0]
    assert list(m.object_ids) == [9, 4]
    assert list(m.success_per_blob) == [0.8, 0.6]
    assert m.path_length_m == -1.0
    buf = io.BytesIO()
    arr.serialize(buf)
    back = ViewpointArray().deserialize(buf.getvalue())
    assert list(back.viewpoints[0].success_per_blob) == [0.8, 0.6]
    assert back.viewpoints[0].success_probability == pytest.approx(0.48, abs=1e-6)
