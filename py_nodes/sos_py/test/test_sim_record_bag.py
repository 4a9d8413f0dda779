"""The bag recorder: a 2-frame drive written offline and read back (topics, types, counts, content)."""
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

from sos_py.sim.arena import generate_arena  # noqa: E402
from sos_py.sim.record_bag import TOPICS, main, record  # noqa: E402

TYPES = {
    "/clock": "rosgraph_msgs/Clock",
    "/camera/rgb/image_raw": "sensor_msgs/Image",
    "/camera/rgb/camera_info": "sensor_msgs/CameraInfo",
    "/camera/depth_registered/image_raw": "sensor_msgs/Image",
    "/camera/depth_registered/camera_info": "sensor_msgs/CameraInfo",
    "/odom": "nav_msgs/Odometry",
    "/tf": "tf2_msgs/TFMessage",
    "/tf_static": "tf2_msgs/TFMessage",
    "/sim_ground_truth/objects": "sos_msgs/GroundTruthObjectArray",
    "/sim_ground_truth/odom": "nav_msgs/Odometry",
}


def _quat_matrix(q):
    x, y, z, w = q.x, q.y, q.z, q.w
    return np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                     [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                     [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])


@pytest.fixture(scope="module")
def small_bag(tmp_path_factory):
    path = tmp_path_factory.mktemp("bag") / "two.bag"
    arena = generate_arena(2, n_objects=4, queries=("cup",), furniture=False)
    rec = record(path, frames=2, frame_dt=0.3, rate=10.0, speed=0.3, arena=arena)
    return path, rec, arena


def test_two_frame_bag_reads_back_with_the_simulator_topics_and_types(small_bag):
    import rosbag
    path, rec, arena = small_bag
    assert rec.images == 2 and rec.steps == 4
    assert rec.size_mb < 6
    with rosbag.Bag(str(path)) as bag:
        info = bag.get_type_and_topic_info().topics
        assert {t: i.msg_type for t, i in info.items()} == TYPES
        counts = {t: i.message_count for t, i in info.items()}
        msgs = {}
        for topic, m, t in bag.read_messages():
            msgs.setdefault(topic, []).append((t, m))
    assert counts["/camera/rgb/image_raw"] == counts["/camera/depth_registered/image_raw"] == 2
    assert counts["/clock"] == counts["/odom"] == counts["/tf"] == counts["/sim_ground_truth/odom"] == 4
    assert counts["/tf_static"] == 1
    assert counts["/sim_ground_truth/objects"] == 2        # at the start and at the end
    assert rec.counts == {k: counts[TOPICS[k]] for k in TOPICS}

    rgb = [m for _, m in msgs["/camera/rgb/image_raw"]]
    depth = [m for _, m in msgs["/camera/depth_registered/image_raw"]]
    assert [m.encoding for m in rgb] == ["rgb8", "rgb8"] and depth[0].encoding == "32FC1"
    assert (rgb[0].width, rgb[0].height, rgb[0].step) == (640, 480, 1920)
    assert depth[0].step == 2560 and len(depth[0].data) == 480 * 2560
    img = np.frombuffer(rgb[1].data, np.uint8).reshape(480, 640, 3)
    assert img.std() > 10                                   # a rendered room, not a blank
    z = np.frombuffer(depth[0].data, np.float32)
    assert np.isfinite(z).mean() > 0.3 and np.nanmax(z) <= 4.6
    # images 0.3 s apart, each with its camera_info and the tf at the same stamp
    assert (rgb[1].header.stamp - rgb[0].header.stamp).to_sec() == pytest.approx(0.3, abs=1e-6)
    info_stamps = {m.header.stamp for _, m in msgs["/camera/rgb/camera_info"]}
    tf_stamps = {m.transforms[0].header.stamp for _, m in msgs["/tf"]}
    assert {m.header.stamp for m in rgb} <= info_stamps & tf_stamps
    ci = msgs["/camera/rgb/camera_info"][0][1]
    assert ci.K[0] == pytest.approx(525.0) and ci.header.frame_id == rgb[0].header.frame_id
    # bag times are the header stamps, increasing: a player can go by either
    clock = [m.clock.to_sec() for _, m in msgs["/clock"]]
    assert clock == pytest.approx([0.1, 0.2, 0.3, 0.4]) and clock == sorted(clock)
    # odometry drives forward about 0.3 m/s * 0.4 s; the truth pose too
    odom = msgs["/odom"][-1][1]
    assert odom.header.frame_id == "odom" and odom.child_frame_id == "base_footprint"
    assert odom.pose.pose.position.x == pytest.approx(0.12, abs=0.01)
    assert rec.distance_m == pytest.approx(0.12, abs=1e-6)
    # the static chain composes to the camera mount the images were rendered from
    T = np.eye(4)
    chain = msgs["/tf_static"][0][1].transforms
    assert chain[0].header.frame_id == "base_footprint"
    assert chain[-1].child_frame_id == "camera_rgb_optical_frame"
    for a, b in zip(chain, chain[1:]):
        assert a.child_frame_id == b.header.frame_id
    for tr in chain:
        A = np.eye(4)
        A[:3, :3] = _quat_matrix(tr.transform.rotation)
        A[:3, 3] = [tr.transform.translation.x, tr.transform.translation.y, tr.transform.translation.z]
        T = T @ A
    assert T[2, 3] == pytest.approx(0.45, abs=1e-3)
    assert math.degrees(math.asin(T[2, 2] * -1)) == pytest.approx(10.0, abs=0.1)  # optical z pitched down
    # ground truth: every arena object once, in the world frame
    gt = msgs["/sim_ground_truth/objects"][0][1]
    assert gt.header.frame_id == "world"
    assert sorted((o.class_name, round(o.pose.position.x, 4)) for o in gt.objects) == \
        sorted((o.class_name, round(o.x, 4)) for o in arena.objects)


def test_bad_arguments_give_a_message_not_a_traceback(tmp_path, capsys):
    with pytest.raises(ValueError, match="frames"):
        record(tmp_path / "x.bag", frames=0)
    with pytest.raises(ValueError, match="multiple"):
        record(tmp_path / "x.bag", frames=2, frame_dt=0.25)
    with pytest.raises(ValueError, match="compression"):
        record(tmp_path / "x.bag", compression="zip")
    with pytest.raises(SystemExit) as e:              # argparse: usage and exit code 2
        main([str(tmp_path / "x.bag"), "--start", "1,2"])
    assert e.value.code == 2 and "--start wants x,y,yaw_deg" in capsys.readouterr().err
    assert main([str(tmp_path / "x.bag"), "--speed", "5"]) == 2
    assert "speed must be in" in capsys.readouterr().err
    assert not (tmp_path / "x.bag").exists()
