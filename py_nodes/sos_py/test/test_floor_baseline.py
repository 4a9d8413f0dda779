"""The bench's depth-only baseline runs the near library's plane + clusters (C++ sos_clusters).

On a simulated frame it must find the boxes within the Kinect's range, and on the real Kinect
frame milk_cartoon_all_small_clorox.pcd the objects standing on the carpet (hand-drawn boxes,
not derived from any algorithm).  Skipped where the tool is not built (or predates --indices)
or ../shared/data is absent; the Python fallback is tested where the tool is missing.
"""
from pathlib import Path

import numpy as np
import pytest

from sos_py.floor import baseline
from sos_py.floor.baseline import (CPP_METHOD, PY_METHOD, cpp_status, organised_clusters,
                                   run_depth_baseline)
from sos_py.floor.evaluate import score_frame
from sos_py.floor.realdata import HAND_BOXES
from sos_py.floor.synthetic import Scene
from sos_py.near.tools import ToolError

from test_floor_segment import BOXES, CAM, T_BO, _pair

MILK = Path(__file__).resolve().parents[4] / "shared" / "data" / "pcl" / \
    "milk_cartoon_all_small_clorox.pcd"
needs_tool = pytest.mark.skipif(cpp_status() is not None, reason=f"{cpp_status()}")


@pytest.fixture(scope="module")
def sim_frame():
    _, b, depth, ids, _ = _pair(Scene(boxes=BOXES, wall_x=7.5, texture_seed=4))
    d = depth.copy()
    d[d > 4.5] = np.nan                          # the Kinect's range
    return b, d, ids


def _score(cl, ids):
    truth = {k: np.array([bx.x, bx.y]) for k, bx in enumerate(BOXES, start=1)}
    return score_frame([(c.bbox, c.mask) for c in cl], [c.ground_xy for c in cl], ids, truth)


@needs_tool
def test_cpp_baseline_finds_the_boxes_in_depth_range_on_a_simulated_frame(sim_frame):
    rgb, depth, ids = sim_frame
    cl, method, ms = run_depth_baseline(depth, rgb, CAM, T_BO, "cpp")
    assert method == CPP_METHOD and ms > 0
    sc = _score(cl, ids)
    # all five boxes are within the 4.5 m depth range (the farthest at 4.2 m)
    for s in sc.objects:
        assert s.detected and s.iou > 0.2, s
        # the cluster centroid, mapped into the base frame, is on the box
        assert s.loc_error_m < 0.06, s
    assert sc.false_positives == 0
    # the library's near-range defaults (no FAR_ARGS) lose the boxes past ~3.3 m
    near = baseline.cpp_depth_clusters(rgb=rgb, depth=depth, cam=CAM, T_base_optical=T_BO,
                                       extra_args=())
    far_found = [s.detected for s in _score(near, ids).objects if BOXES[s.obj_id - 1].x > 3.3]
    assert far_found and not any(far_found)


@needs_tool
def test_cpp_baseline_sees_nothing_past_the_depth_range(sim_frame):
    rgb, depth, ids = sim_frame
    d = depth.copy()
    d[d > 3.0] = np.nan                          # a shorter range: the far boxes vanish
    sc = _score(run_depth_baseline(d, rgb, CAM, T_BO, "cpp")[0], ids)
    assert not any(s.detected for s in sc.objects if BOXES[s.obj_id - 1].x > 3.2)


@needs_tool
def test_cpp_masks_are_the_pixels_of_the_cluster_points(sim_frame):
    rgb, depth, ids = sim_frame
    cl = baseline.cpp_depth_clusters(depth, rgb, CAM, T_BO)
    assert cl
    for c in cl:
        x0, y0, x1, y1 = c.bbox
        assert c.mask.shape == (y1 - y0, x1 - x0) and c.mask.sum() == c.n_points
        # nearly all mask pixels are on one object of the id image (edges may spill a pixel)
        lab = ids[y0:y1, x0:x1][c.mask]
        top = np.bincount(lab).argmax()
        assert top > 0 and (lab == top).mean() > 0.9


@needs_tool
@pytest.mark.skipif(not MILK.is_file(), reason=f"{MILK} is absent")
def test_cpp_baseline_finds_the_objects_standing_on_the_carpet_of_the_kinect_frame():
    from sos_py.near.pcd import read_pcd

    xyz, rgb = read_pcd(MILK)
    assert xyz.shape == (480, 640, 3)
    cl, res = organised_clusters(xyz, rgb)
    # the carpet, about 0.47 m below the camera, is the plane
    assert res["plane_inliers"] > 30000 and abs(res["plane"][3] - 0.47) < 0.1
    for name in ("detergent", "milk_carton", "bleach_bottle"):
        x0, y0, x1, y1 = HAND_BOXES["milk_cartoon_all_small_clorox"][name]
        hand = np.zeros((480, 640), bool)
        hand[y0:y1, x0:x1] = True
        best = 0.0
        for c in cl:
            m = np.zeros((480, 640), bool)
            cx0, cy0, cx1, cy1 = c.bbox
            m[cy0:cy1, cx0:cx1] = c.mask
            best = max(best, (m & hand).sum() / hand.sum())
            if (m & hand).sum() > 0.5 * m.sum():
                assert 0.18 < c.height_m < 0.32 and c.centroid[2] < 1.0, (name, c.bbox)
        # one cluster's pixels fill the object's box (the Kinect misses its edges)
        assert best > 0.5, (name, best)


def test_python_fallback_when_the_tool_is_not_built(sim_frame, monkeypatch):
    rgb, depth, ids = sim_frame
    monkeypatch.setattr(baseline, "cpp_status", lambda: "the C++ tool sos_clusters is not built")
    cl, method, _ = run_depth_baseline(depth, rgb, CAM, T_BO, "auto")
    assert method == PY_METHOD
    sc = _score(cl, ids)
    assert all(s.detected for s in sc.objects if BOXES[s.obj_id - 1].x < 3.5)


def test_a_missing_tool_is_a_one_line_error(sim_frame, monkeypatch, tmp_path):
    rgb, depth, _ = sim_frame
    import sos_py.near.tools as tools

    monkeypatch.setenv("SOS_CPP_BIN", str(tmp_path))   # an empty directory

    def missing(name):
        raise ToolError(f"the C++ tool {name} is not built")
    monkeypatch.setattr(tools, "tool_path", missing)
    monkeypatch.setattr(baseline, "tool_path", missing)
    assert "not built" in cpp_status()
    with pytest.raises(ToolError, match="not built"):
        run_depth_baseline(depth, rgb, CAM, T_BO, "cpp")
