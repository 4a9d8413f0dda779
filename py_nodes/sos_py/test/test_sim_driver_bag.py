"""The driver bag: a 2-frame drive under the TurtleBot 2 + Kinect drivers' names and types, read
back (encodings, the lens' D, the cloud of the rectified images, robot_state_publisher's tf)."""
import math
import os
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("SOS_ROOT", str(Path(__file__).resolve().parents[3]))
pytest.importorskip("pybullet")
pytest.importorskip("rosbag")
try:
    import sos_msgs.msg  # noqa: F401
except ImportError:
    pytest.skip("sos_msgs is not built (source devel/setup.bash)", allow_module_level=True)

from sos_py.common.camera import PinholeCamera, rectify  # noqa: E402
from sos_py.common.images import depth_m, rgb8  # noqa: E402
from sos_py.sim.arena import generate_arena  # noqa: E402
from sos_py.sim.camera_model import KinectRealism  # noqa: E402
from sos_py.sim.driver_bag import TOPICS, main, record_driver  # noqa: E402

TYPES = {
    "/camera/rgb/image_raw": "sensor_msgs/Image",
    "/camera/rgb/camera_info": "sensor_msgs/CameraInfo",
    "/camera/depth_registered/image_raw": "sensor_msgs/Image",
    "/camera/depth_registered/camera_info": "sensor_msgs/CameraInfo",
    "/camera/depth_registered/points": "sensor_msgs/PointCloud2",
    "/odom": "nav_msgs/Odometry",
    "/mobile_base/sensors/imu_data": "sensor_msgs/Imu",
    "/joint_states": "sensor_msgs/JointState",
    "/tf": "tf2_msgs/TFMessage",
    "/tf_static": "tf2_msgs/TFMessage",
    "/sim_ground_truth/objects": "sos_msgs/GroundTruthObjectArray",
    "/sim_ground_truth/odom": "nav_msgs/Odometry",
}


@pytest.fixture(scope="module")
def bag(tmp_path_factory):
    import rosbag
    path = tmp_path_factory.mktemp("driver") / "two.bag"
    arena = generate_arena(2, n_objects=4, queries=("cup",), furniture=False)
    rec = record_driver(path, frames=2, frame_dt=0.3, rate=10.0, speed=0.3, camera="realistic", arena=arena)
    msgs, headers = {}, {}
    with rosbag.Bag(str(path)) as b:
        types = {t: i.msg_type for t, i in b.get_type_and_topic_info().topics.items()}
        for topic, m, _t, h in b.read_messages(return_connection_header=True):
            msgs.setdefault(topic, []).append(m)
            headers[topic] = h
    return rec, types, msgs, headers


def test_the_drivers_topics_and_types_without_a_clock(bag):
    rec, types, msgs, _ = bag
    assert types == TYPES                           # no /clock: rosbag play --clock makes it
    assert rec.counts == {k: len(msgs.get(TOPICS[k], [])) for k in TOPICS}
    assert len(msgs[TOPICS["rgb"]]) == len(msgs[TOPICS["points"]]) == 2
    assert len(msgs[TOPICS["odom"]]) == len(msgs[TOPICS["imu"]]) == len(msgs[TOPICS["joints"]]) == 4


def test_openni_encodings_and_the_lens_distortion_in_camera_info(bag):
    _, _, msgs, _ = bag
    img, dep = msgs[TOPICS["rgb"]][0], msgs[TOPICS["depth"]][0]
    assert (img.encoding, img.step) == ("bayer_grbg8", 640)
    assert (dep.encoding, dep.step) == ("16UC1", 1280)
    info = msgs[TOPICS["rgb_info"]][0]
    assert info.distortion_model == "plumb_bob"
    assert list(info.D) == pytest.approx(KinectRealism.from_yaml(True).D)
    assert any(abs(v) > 0.1 for v in info.D)
    assert msgs[TOPICS["depth_info"]][0].D == info.D     # registered: the RGB camera's model
    cam = PinholeCamera(info.width, info.height, info.K[0], info.K[4], info.K[2], info.K[5])
    rgb = rgb8(img, cam)
    assert rgb.shape == (480, 640, 3) and rgb.std() > 10
    z = depth_m(dep, cam)                                # mm -> m, 0 -> NaN
    assert 0.3 < np.isfinite(z).mean() < 1.0 and np.nanmin(z) >= 0.5 and np.nanmax(z) <= 4.6


def test_the_cloud_is_depth_image_proc_s_of_the_rectified_images(bag):
    _, _, msgs, _ = bag
    pc, info, dep = msgs[TOPICS["points"]][1], msgs[TOPICS["rgb_info"]][1], msgs[TOPICS["depth"]][1]
    assert (pc.height, pc.width, pc.point_step) == (480, 640, 32)
    assert [(f.name, f.offset) for f in pc.fields] == [("x", 0), ("y", 4), ("z", 8), ("rgb", 16)]
    assert pc.header.frame_id == "camera_rgb_optical_frame" and not pc.is_dense
    a = np.frombuffer(pc.data, np.float32).reshape(480, 640, 8)
    cam = PinholeCamera(640, 480, info.K[0], info.K[4], info.K[2], info.K[5])
    raw = np.nan_to_num(depth_m(dep, cam), nan=0.0)
    want = rectify(raw, cam, info.D, "depth", P=info.P)
    z = np.nan_to_num(a[..., 2], nan=0.0)
    assert np.abs(z - want).max() < 1e-3                 # the rectified depth, not the raw one
    assert np.abs(z - raw).max() > 0.1
    v, u = np.nonzero(z > 0)
    k = slice(None, None, 997)
    assert a[v[k], u[k], 0] / z[v[k], u[k]] * cam.fx + cam.cx == pytest.approx(u[k], abs=1e-2)


def test_robot_state_publisher_tf(bag):
    _, _, msgs, headers = bag
    static = msgs["/tf_static"][0].transforms
    assert headers["/tf_static"]["latching"] == b"1"     # rosbag play latches it, as rsp does
    pairs = {(t.header.frame_id, t.child_frame_id) for t in static}
    assert ("camera_link", "camera_rgb_optical_frame") in pairs and ("base_link", "plate_top_link") in pairs
    last = {t.child_frame_id: t for t in msgs["/tf"][-1].transforms}
    assert set(last) == {"base_footprint", "wheel_left_link", "wheel_right_link"}
    js = msgs["/joint_states"][-1]
    # 0.3 m/s for 0.4 s on 0.035 m wheels; the wheel's tf turns about its axis by that angle
    assert js.position[0] == pytest.approx(0.12 / 0.035, rel=0.05)
    q = last["wheel_left_link"].transform.rotation
    assert abs(q.w) != pytest.approx(1.0, abs=1e-3)
    imu = msgs[TOPICS["imu"]][-1]
    assert imu.header.frame_id == "gyro_link" and math.isfinite(imu.orientation.w)


def test_bad_arguments(tmp_path, capsys):
    with pytest.raises(ValueError, match="frames"):
        record_driver(tmp_path / "x.bag", frames=0)
    with pytest.raises(ValueError, match="multiple"):
        record_driver(tmp_path / "x.bag", frames=2, frame_dt=0.25)
    assert main([str(tmp_path / "x.bag"), "--frames", "0"]) == 2
    assert "frames must be" in capsys.readouterr().err
