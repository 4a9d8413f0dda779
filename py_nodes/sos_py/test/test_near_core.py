"""Tests of sos_py.near that need neither ROS nor the simulator (the C++ tools when built)."""
from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import pytest

from sos_py.near import cli, pcd, tools


def _rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1.0]])


def test_quaternion_round_trip():
    for a in (0.0, 0.3, 2.0, math.pi, -1.0):
        R = _rot_z(a) @ np.array([[1, 0, 0], [0, 0, -1], [0, 1, 0.0]])
        w, x, y, z = pcd.rotation_to_quaternion(R)
        assert abs(w * w + x * x + y * y + z * z - 1) < 1e-9
        # back to a matrix
        Rq = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                       [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                       [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
        np.testing.assert_allclose(Rq, R, atol=1e-9)


def test_write_pcd_header_and_points(tmp_path):
    xyz = np.array([[0, 0, 1], [np.nan, 0, 1], [0.1, 0.2, 1.5]], np.float32)
    rgb = np.array([[255, 0, 0], [0, 0, 0], [0, 128, 255]], np.uint8)
    T = np.eye(4)
    T[:3, 3] = (1, 2, 0.5)
    p = tmp_path / "a" / "b.pcd"
    pcd.write_pcd(p, xyz, rgb, T)
    h = pcd.read_pcd_header(p)
    assert h["FIELDS"] == "x y z rgb"
    assert h["POINTS"] == "2"  # the NaN row is dropped
    assert [float(v) for v in h["VIEWPOINT"].split()][:4] == [1.0, 2.0, 0.5, 1.0]
    raw = p.read_bytes()
    data = np.frombuffer(raw[raw.index(b"DATA binary\n") + 12:], "<f4").reshape(-1, 4)
    np.testing.assert_allclose(data[1, :3], [0.1, 0.2, 1.5], atol=1e-6)
    packed = data[:, 3].view(np.uint32)
    assert packed[0] == 0xFF0000 and packed[1] == 0x0080FF
    with pytest.raises(ValueError):
        pcd.write_pcd(p, xyz, rgb[:2])


def test_missing_tool_is_one_sentence(monkeypatch, tmp_path):
    monkeypatch.setenv("SOS_CPP_BIN", str(tmp_path))
    monkeypatch.setenv("SOS_ROOT", str(tmp_path))
    monkeypatch.setenv("CMAKE_PREFIX_PATH", str(tmp_path))
    with pytest.raises(tools.ToolError, match="not built"):
        tools.tool_path("sos_clusters")


def test_tool_found_in_a_sourced_install_space(monkeypatch, tmp_path):
    exe = tmp_path / "install" / "lib" / "sos_cpp" / "sos_clusters"
    exe.parent.mkdir(parents=True)
    exe.write_text("#!/bin/sh\n")
    exe.chmod(0o755)
    monkeypatch.delenv("SOS_CPP_BIN", raising=False)
    monkeypatch.setenv("SOS_ROOT", str(tmp_path / "no_source_tree"))
    monkeypatch.setenv("CMAKE_PREFIX_PATH", f"{tmp_path / 'other'}:{tmp_path / 'install'}")
    assert tools.tool_path("sos_clusters") == exe


def test_clusters_cli_rejects_a_missing_file(capsys):
    assert cli.main(["/nonexistent/file.pcd"]) == 1
    assert "no such file" in capsys.readouterr().err


def _built_tool() -> Path | None:
    try:
        return tools.tool_path("sos_clusters")
    except tools.ToolError:
        return None


@pytest.mark.skipif(_built_tool() is None, reason="sos_cpp tools not built")
@pytest.mark.parametrize("text", ["", "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                                  "COUNT 1 1 1\nWIDTH 0\nHEIGHT 1\nPOINTS 0\nDATA ascii\n"])
def test_clusters_cli_names_an_empty_pcd(tmp_path, capsys, text):
    # PCL's "[pcl::PCDReader::readHeader] No points to read" came first and was all it said
    p = tmp_path / "empty.pcd"
    p.write_text(text)
    assert cli.main([str(p)]) == 1
    err = capsys.readouterr().err
    assert str(p) in err and "[pcl::" not in err


@pytest.mark.skipif(_built_tool() is None, reason="sos_cpp tools not built")
def test_clusters_cli_on_a_synthetic_scene(tmp_path):
    # a floor 0.5 m below an upright optical camera (y down) and a 10 cm cube on it, 1 m ahead
    g = np.arange(-0.4, 0.4, 0.005)
    fx, fz = np.meshgrid(g, g + 1.0)
    floor = np.c_[fx.ravel(), np.full(fx.size, 0.5), fz.ravel()]
    floor = floor[~((np.abs(floor[:, 0]) < 0.06) & (np.abs(floor[:, 2] - 1.0) < 0.06))]
    s = np.arange(-0.05, 0.05, 0.004)
    a, b = np.meshgrid(s, s)
    front = np.c_[a.ravel(), 0.45 + b.ravel(), np.full(a.size, 0.95)]
    top = np.c_[a.ravel(), np.full(a.size, 0.4), 1.0 + b.ravel()]
    xyz = np.vstack([floor, front, top]).astype(np.float32)
    rgb = np.full((len(xyz), 3), 120, np.uint8)
    p = tmp_path / "scene.pcd"
    pcd.write_pcd(p, xyz, rgb)
    out = tmp_path / "c.json"
    assert cli.main([str(p), "--json", str(out)]) == 0
    r = json.loads(out.read_text())
    assert r["plane_inliers"] > 5000
    assert len(r["clusters"]) == 1
    c = r["clusters"][0]
    np.testing.assert_allclose(c["centroid"], [0.0, 0.43, 0.98], atol=0.03)
    assert 0.08 < max(c["size"]) < 0.13
    assert r["ms"] >= 0
    # no colour: a clear error, not a traceback
    xyz_only = tmp_path / "xyz.pcd"
    xyz_only.write_text("# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\n"
                        "COUNT 1 1 1\nWIDTH 1\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS 1\n"
                        "DATA ascii\n0 0 1\n")
    assert cli.main([str(xyz_only)]) == 1


def test_slim_classes_and_poor_azimuth():
    from sos_py.near.bench import poor_azimuth, slim_classes

    class C:
        def __init__(self, size):
            self.size = size
    lib = {"pen": C((0.02, 0.12, 0.02)), "cube": C((0.05, 0.05, 0.05)),
           "bar": C((0.12, 0.03, 0.03))}
    assert slim_classes(lib) == ["bar", "pen"]
    assert poor_azimuth(lib, "pen") == 90.0
    assert poor_azimuth(lib, "bar") == 0.0
