"""``./sos segment`` on a pair made from the real Kinect frame milk_cartoon_all_small_clorox.pcd.

Frame 2 is the real RGB image, frame 1 its forward warp (own depth, floor plane where the
Kinect has no return) for a camera 5 cm ahead and 2 cm aside; no height, no odometry.  The
blobs must fall on the objects standing on the carpet (hand-drawn boxes).  Skipped without
../shared/data.  A warp is not a second exposure: see floor/README.md.
"""
import json
from pathlib import Path

import numpy as np
import pytest

from sos_py.floor import realdata
from sos_py.near.pcd import read_pcd

MILK = Path(__file__).resolve().parents[4] / "shared" / "data" / "pcl" / \
    "milk_cartoon_all_small_clorox.pcd"
pytestmark = pytest.mark.skipif(not MILK.is_file(), reason=f"{MILK} is absent")
ON_FLOOR = ("detergent", "milk_carton", "bleach_bottle", "near_bottle_no_depth")


def test_the_kinect_frame_reads_as_an_organised_cloud_with_kinect_intrinsics():
    xyz, rgb = read_pcd(MILK)
    assert xyz.shape == (480, 640, 3) and rgb.dtype == np.uint8
    assert 0.7 < np.isfinite(xyz[..., 2]).mean() < 0.9
    fx, fy, cx, cy = realdata.intrinsics_of(xyz)
    assert abs(fx - 525) < 1 and abs(fy - 525) < 1 and abs(cx - 319.5) < 1 and abs(cy - 239.5) < 1


def test_a_warp_without_motion_is_the_frame_itself():
    xyz, rgb = read_pcd(MILK)
    K = realdata.intrinsics_of(xyz)
    img, holes = realdata.warp_view(xyz, rgb, K, np.zeros(3), splat=1)
    ok = np.isfinite(xyz).all(-1)
    assert np.array_equal(holes, ~ok)
    assert np.array_equal(img[ok], rgb[ok])
    # a forward move magnifies: with 2x2 splats and the floor under the missing depth, no holes
    filled, on_plane = realdata.fill_with_plane(xyz, K)
    assert on_plane.sum() > 0.5 * (~ok).sum()
    _, holes = realdata.warp_view(filled, rgb, K, np.array([0.02, 0.0, 0.05]), splat=2)
    assert holes.mean() < 0.02


def test_segment_on_the_warped_real_pair_puts_the_blobs_on_the_objects(tmp_path, capsys):
    rc = realdata.main([str(MILK), "--out", str(tmp_path)])
    assert rc == 0
    rep = json.loads((tmp_path / "milk_cartoon_all_small_clorox_floor_report.json").read_text())
    seg = rep["segment"]
    assert seg["objects"] and all(o["ground_xy"] is None for o in seg["objects"])  # no height
    hand = rep["scores"]["hand_boxes"]
    found = [n for n in ON_FLOOR if hand["found"][n]]
    assert len(found) >= 3, hand["cover"]
    assert len(hand["false_positives"]) <= 1, hand["false_positives"]
    assert hand["blob_px_on_objects"] > 0.8
    assert (tmp_path / "milk_cartoon_all_small_clorox_floor_segment.png").is_file()


def test_a_bad_pcd_is_a_one_line_error(tmp_path, capsys):
    bad = tmp_path / "bad.pcd"
    bad.write_text("not a pcd\n")
    assert realdata.main([str(bad), "--out", str(tmp_path)]) == 2
    err = capsys.readouterr().err
    assert "cannot read" in err and "Traceback" not in err
    assert realdata.main([str(MILK), "--shift", "1,2", "--out", str(tmp_path)]) == 2


def test_the_real_frame_against_a_noisy_copy_of_itself_is_no_motion():
    from sos_py.floor.params import FloorParams
    from sos_py.floor.segmenter import FloorSegmenter

    _, rgb = read_pcd(MILK)
    rng = np.random.default_rng(0)
    noisy = np.clip(rgb + rng.normal(0.0, 3.0, rgb.shape), 0, 255).astype(np.uint8)
    res = FloorSegmenter(FloorParams.load()).segment(rgb, noisy)
    assert res.objects == [] and "no motion" in res.diagnostic


def test_handheld_real_like_pairs_cover_the_objects_standing_in_the_frame():
    """./sos segment's hand-held case (no mount, no odometry) on real-like pairs: the real frame
    seen from four hand-held steps (moved 4-6 cm, turned 1-3 deg), the earlier exposure made
    again by the realistic Kinect (blur, exposure and white-balance change, new sensor noise).
    The milk carton, bleach bottle and detergent (12-15 cm across, 20-25 cm tall, 0.7-0.8 m
    away, boxes from the frame's own depth) must each be covered by one blob (IoU >= 0.3) in
    most pairs, and the blobs must lie on objects (chair wheels at the top included), never
    a wall of blobs on the carpet."""
    from sos_py.floor.params import FloorParams

    xyz, rgb = read_pcd(MILK)
    rep = realdata.handheld_check(xyz, rgb, FloorParams.load(), seeds=(0,),
                                  boxes=realdata.HAND_BOXES["milk_cartoon_all_small_clorox"])
    assert len(rep["objects"]) == 3
    assert all(0.6 <= o["distance_m"] <= 0.9 and o["height_m"] > 0.18 for o in rep["objects"])
    assert min(rep["covered_fraction"]) >= 0.75, rep["pairs"]
    assert sum(rep["covered_fraction"]) >= 2.5, rep["pairs"]     # 10 of the 12 objects in pairs
    assert rep["stray_blobs_per_pair"] <= 1.5, rep["pairs"]
    assert all(p["blobs"] <= 13 and not p["diagnostic"] for p in rep["pairs"]), rep["pairs"]


def test_the_objects_standing_in_the_real_frame_from_its_depth():
    xyz, _ = read_pcd(MILK)
    objs = realdata.standing_objects(xyz)
    hand = realdata.HAND_BOXES["milk_cartoon_all_small_clorox"]
    for name in ("detergent", "milk_carton", "bleach_bottle"):
        assert max(realdata.box_iou(o["bbox"], hand[name]) for o in objs) > 0.7, name
