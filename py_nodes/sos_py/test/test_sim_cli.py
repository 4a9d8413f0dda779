"""./sos sim and ./sos bench sim on small inputs; the committed URDF agrees with robot.yaml."""
import json
import os
from pathlib import Path

import cv2
import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
os.environ.setdefault("SOS_ROOT", str(ROOT))

from sos_py.sim import bench, cli  # noqa: E402
from sos_py.sim.kinematics import BaseModel  # noqa: E402
from sos_py.sim.urdf import link_transform  # noqa: E402
from sos_py.common.camera import optical_from_base  # noqa: E402

URDF = ROOT / "src" / "sos_bringup" / "urdf" / "turtlebot2_kinect.urdf"


def test_sim_command_writes_pictures(tmp_path, capsys):
    rc = cli.main(["--seed", "2", "--n-objects", "9", "--out", str(tmp_path), "--distance", "3"])
    assert rc == 0
    for name in ("arena.json", "camera.png", "depth.png", "segmentation.png", "topview.png"):
        assert (tmp_path / name).stat().st_size > 1000, name
    cam = cv2.imread(str(tmp_path / "camera.png"))
    assert cam.shape == (480, 640, 3) and cam.std() > 10
    top = cv2.imread(str(tmp_path / "topview.png"))
    assert top.shape[1] > top.shape[0] > 500  # 12 x 7 m at 1 cm/px
    out = capsys.readouterr().out
    assert "3.0 m from" in out and "shampoo_bottle" in out
    # the world file it wrote loads back
    rc = cli.main(["--world", str(tmp_path / "arena.json"), "--target", "cookie_pack",
                   "--distance", "1.5", "--out", str(tmp_path / "again")])
    assert rc == 0


def test_sim_command_bad_input(tmp_path, capsys):
    assert cli.main(["--queries", "warp_drive", "--out", str(tmp_path)]) == 2
    assert "unknown object class 'warp_drive'" in capsys.readouterr().err
    assert cli.main(["--distance", "nan", "--out", str(tmp_path)]) == 2
    assert cli.main(["--seed", "1", "--target", "unicorn", "--out", str(tmp_path)]) == 2
    assert "no object 'unicorn'" in capsys.readouterr().err
    bad = tmp_path / "bad.json"
    bad.write_text("[1, 2]")
    assert cli.main(["--world", str(bad), "--out", str(tmp_path)]) == 2


def test_bench_writes_json(tmp_path):
    out = tmp_path / "b.json"
    assert bench.main(["--frames", "5", "--n-objects", "9", "--json", str(out)]) == 0
    res = json.loads(out.read_text())
    assert res["frames"] == 5 and res["resolution"] == [640, 480]
    assert res["fps_lockstep"] > 0.5 and res["peak_rss_mb"] > 50
    assert np.isfinite(res["cpu_ms_per_frame"])


def test_urdf_camera_matches_robot_yaml():
    base = BaseModel.from_yaml()
    T = link_transform(URDF.read_text(), "base_footprint", "camera_rgb_optical_frame")
    expected = optical_from_base(base.mast_height, base.tilt_deg, base.camera_x)
    # to the last digits: the floor segmenter takes the mount from tf, the lockstep ports from
    # robot.yaml, and a mount 3e-7 rad off (rpy 1.570796) parted their detections in 14 s
    np.testing.assert_allclose(T, expected, atol=1e-12)
    with pytest.raises(ValueError, match="not below"):
        link_transform(URDF.read_text(), "camera_link", "base_link")
