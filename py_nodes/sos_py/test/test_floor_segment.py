"""Floor segmentation end to end on frames of our own ray-cast renderer (no simulator needed).

Two views of a textured floor with small boxes, the robot driving 0.3 m forward between them:
the boxes must be found and located, the bare floor must stay free of blobs, and bad input
(sizes, grey, texture-less floor, no motion) must give a diagnostic and no blobs.
"""
import json

import cv2
import numpy as np
import pytest

from sos_py.common.camera import PinholeCamera, optical_from_base
from sos_py.floor import cli
from sos_py.floor.baseline import depth_clusters
from sos_py.floor.evaluate import score_frame
from sos_py.floor.overlay import draw_overlay
from sos_py.floor.params import FloorParams
from sos_py.floor.segmenter import FloorSegmenter
from sos_py.floor.synthetic import Box, Scene, camera_pose, render

CAM = PinholeCamera()
T_BO = optical_from_base(0.45, 10.0)
BOXES = [Box(1.6, 0.35, 0.07, 0.06, (200, 40, 40)), Box(2.2, -0.45, 0.08, 0.08, (40, 70, 200)),
         Box(2.8, 0.6, 0.05, 0.04, (40, 160, 60)), Box(3.3, -0.2, 0.08, 0.07, (230, 200, 40)),
         Box(4.2, 0.5, 0.08, 0.08, (180, 60, 180))]


def _pair(scene, baseline=0.3, supersample=2):
    T1 = camera_pose(-baseline, 0.0, 0.0, 0.45, 10.0)
    T2 = camera_pose(0.0, 0.0, 0.0, 0.45, 10.0)
    a, _, _ = render(scene, CAM, T1, supersample)
    b, depth, ids = render(scene, CAM, T2, supersample)
    return a, b, depth, ids, np.linalg.inv(T2) @ T1


@pytest.fixture(scope="module")
def boxes_pair():
    return _pair(Scene(boxes=BOXES, wall_x=7.5, texture_seed=4))


@pytest.fixture(scope="module")
def seg():
    return FloorSegmenter(FloorParams.load(), CAM)


def _score(res, ids):
    truth = {k: np.array([b.x, b.y]) for k, b in enumerate(BOXES, start=1)}
    return score_frame([(o.bbox, o.mask) for o in res.objects], [o.ground_xy for o in res.objects],
                       ids, truth)


def test_boxes_are_found_and_located_with_odometry(boxes_pair, seg):
    a, b, depth, ids, T21 = boxes_pair
    res = seg.segment(a, b, T21, T_BO)
    assert res.diagnostic == ""
    sc = _score(res, ids)
    found = [s for s in sc.objects if s.detected]
    assert len(found) >= 4, [(s.obj_id, s.detected) for s in sc.objects]
    assert sc.false_positives <= 1
    for s in found:
        dist = np.hypot(BOXES[s.obj_id - 1].x, BOXES[s.obj_id - 1].y)
        assert s.loc_error_m is not None and s.loc_error_m <= 0.05 * dist + 0.03, (s, dist)
    # the overlay draws without error and has the image's shape
    assert draw_overlay(b, res).shape == b.shape


def test_tracks_alone_with_known_mount_find_the_near_boxes(boxes_pair, seg):
    a, b, depth, ids, _ = boxes_pair
    res = seg.segment(a, b, None, T_BO)
    assert res.diagnostic == "" and res.H_source == "tracks+mount"
    sc = _score(res, ids)
    assert sum(s.detected for s in sc.objects[:3]) >= 2
    assert sc.false_positives <= 1


def test_depth_refines_position_where_valid(boxes_pair, seg):
    a, b, depth, ids, T21 = boxes_pair
    res = seg.segment(a, b, T21, T_BO, depth)
    near = [o for o in res.objects if o.distance_m is not None and o.distance_m < 3.5]
    assert near and all(o.from_depth and o.n_depth_points > 5 for o in near)
    assert all(o.depth_agrees is not False for o in near)


def test_depth_baseline_finds_boxes_within_depth_range(boxes_pair):
    _, _, depth, ids, _ = boxes_pair
    d = depth.copy()
    d[d > 4.5] = np.nan                          # the Kinect's range
    cl = depth_clusters(d, CAM, T_BO)
    truth = {k: np.array([bx.x, bx.y]) for k, bx in enumerate(BOXES, start=1)}
    sc = score_frame([(c.bbox, c.mask) for c in cl], [c.ground_xy for c in cl], ids, truth)
    assert all(s.detected for s in sc.objects if BOXES[s.obj_id - 1].x < 3.5)
    assert sc.false_positives == 0


def test_bare_floor_and_a_wall_give_no_wall_of_blobs(seg):
    a, b, _, _, T21 = _pair(Scene(boxes=[], wall_x=5.0, texture_seed=9))
    res = seg.segment(a, b, T21, T_BO)
    assert len(res.objects) <= 1


@pytest.mark.parametrize("case", ["sizes", "grey", "textureless", "textureless_handheld",
                                  "no_motion", "no_motion_mount", "no_motion_noisy",
                                  "subpixel_motion", "empty"])
def test_bad_input_gives_a_diagnostic_and_no_blobs(boxes_pair, seg, case):
    a, b, _, _, T21 = boxes_pair
    if case == "sizes":
        args = (a, cv2.resize(b, (320, 240)), T21, T_BO)
    elif case == "grey":
        args = (cv2.cvtColor(a, cv2.COLOR_RGB2GRAY), cv2.cvtColor(b, cv2.COLOR_RGB2GRAY), T21, T_BO)
    elif case == "textureless":
        flat = Scene(boxes=BOXES[:2], texture_contrast=0.0)
        fa, fb, _, _, T = _pair(flat, supersample=1)
        args = (fa, fb, T, T_BO)
    elif case == "textureless_handheld":
        fa, fb, _, _, _ = _pair(Scene(boxes=BOXES[:2], texture_contrast=0.0), supersample=1)
        args = (fa, fb, None, None)
    elif case == "no_motion":
        args = (b, b.copy(), None, None)
    elif case == "no_motion_mount":
        args = (b, b.copy(), None, T_BO)
    elif case == "no_motion_noisy":       # a still camera: two exposures differ by sensor noise
        rng = np.random.default_rng(3)
        noisy = np.clip(b + rng.normal(0.0, 3.0, b.shape), 0, 255).astype(np.uint8)
        args = (b, noisy, None, T_BO)
    elif case == "subpixel_motion":       # 0.2 px: below what the homography can resolve
        M = np.float32([[1, 0, 0.2], [0, 1, 0.2]])
        args = (cv2.warpAffine(b, M, (b.shape[1], b.shape[0]), borderMode=cv2.BORDER_REFLECT),
                b, None, None)
    else:
        args = (np.zeros((0, 0, 3), np.uint8), b, None, None)
    res = seg.segment(*args)
    assert res.objects == []
    assert res.diagnostic, case


TUM_D = (0.2312, -0.7849, -0.0033, -0.0001, 0.9172)   # kinect.yaml's lens


def _distorted(boxes_pair, D=TUM_D):
    """The pair as a lens with distortion D shows it (raw images, as camera_info.D describes)."""
    from sos_py.sim.camera_model import distortion_source_map
    a, b, depth, ids, T21 = boxes_pair
    mx, my = distortion_source_map(CAM, D)
    da, db = (cv2.remap(x, mx, my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE) for x in (a, b))
    near = cv2.INTER_NEAREST
    return da, db, cv2.remap(depth, mx, my, near), cv2.remap(ids.astype(np.int32), mx, my, near), T21


def test_raw_frames_with_their_distortion_are_rectified_and_segmented(boxes_pair):
    from sos_py.common.camera import rectify
    da, db, dd, dids, T21 = _distorted(boxes_pair)
    res = FloorSegmenter(FloorParams.load(), CAM, distortion=TUM_D).segment(da, db, T21, T_BO, dd)
    assert res.diagnostic == ""
    assert res.rgb2.shape == db.shape and not np.array_equal(res.rgb2, db)   # the rectified frame
    sc = _score(res, rectify(dids, CAM, TUM_D, "labels"))   # boxes in the rectified image
    assert sum(s.detected for s in sc.objects) >= 4 and sc.false_positives <= 1
    located = [s for s in sc.objects if s.loc_error_m is not None]
    assert located and max(s.loc_error_m for s in located) < 0.25


def test_an_exposure_change_between_the_frames_is_measured_and_undone(boxes_pair, seg):
    a, b, depth, ids, T21 = boxes_pair
    res = seg.segment(cv2.convertScaleAbs(a, alpha=0.75), b, T21, T_BO, depth)
    assert res.exposure_gain == pytest.approx(1 / 0.75, rel=0.05)
    sc = _score(res, ids)
    assert sum(s.detected for s in sc.objects) >= 4 and sc.false_positives <= 1


@pytest.mark.parametrize("D, why", [((0.1, 0.2, 0.0), "3 values"), ((0.1,) * 6, "6 values"),
                                    ((float("inf"), 0, 0, 0, 0), "not finite"),
                                    ((-2.0, 0, 0, 0, 0), "folds"), ((5.0, 0, 0, 0, 0), "leaves")])
def test_a_camera_info_d_that_does_not_fit_the_images_is_a_diagnostic(boxes_pair, D, why):
    a, b, depth, _, T21 = _distorted(boxes_pair)[:2] + boxes_pair[2:]
    seg = FloorSegmenter(FloorParams.load(), CAM, distortion=D)
    for _ in range(2):       # every pair, not only the first
        res = seg.segment(a, b, T21, T_BO, depth)
        assert res.objects == [] and "camera_info D does not match" in res.diagnostic and why in res.diagnostic


@pytest.mark.parametrize("D", [TUM_D, (-0.25, 0.1, 0.0, 0.0, 0.0)])
def test_a_plausible_but_wrong_d_gives_no_wall_of_blobs(boxes_pair, D):
    """D on frames that are pinhole already (rectified twice), or the opposite lens."""
    a, b, depth, _, T21 = boxes_pair
    res = FloorSegmenter(FloorParams.load(), CAM, distortion=D).segment(a, b, T21, T_BO, depth)
    assert len(res.objects) <= 8


def test_odometry_without_motion_is_reported(boxes_pair, seg):
    _, b, _, _, _ = boxes_pair
    res = seg.segment(b, b.copy(), np.eye(4), T_BO)
    assert res.objects == [] and "no motion" in res.diagnostic


def test_cli_writes_exactly_the_issue_json(boxes_pair, tmp_path, capsys):
    a, b, _, _, _ = boxes_pair
    f1, f2 = tmp_path / "f1.png", tmp_path / "f2.png"
    cv2.imwrite(str(f1), a[:, :, ::-1])
    cv2.imwrite(str(f2), b[:, :, ::-1])
    out, ov = tmp_path / "o.json", tmp_path / "o.png"
    rc = cli.main([str(f1), str(f2), "--height", "0.45", "--tilt", "10", "--json", str(out),
                   "--overlay", str(ov)])
    assert rc == 0
    data = json.loads(out.read_text())
    assert set(data) == {"objects", "ms"} and data["objects"]
    for o in data["objects"]:
        assert set(o) == {"bbox", "area_px", "ground_xy"}
        assert len(o["bbox"]) == 4 and o["area_px"] > 0 and len(o["ground_xy"]) == 2
    assert cv2.imread(str(ov)).shape == (480, 640, 3)
    # without a height: tracks only, no ground positions
    rc = cli.main([str(f1), str(f2), "--json", str(out)])
    assert rc == 0
    assert all(o["ground_xy"] is None for o in json.loads(out.read_text())["objects"])


@pytest.mark.parametrize("case, rc", [("sizes", 2), ("no_motion", 0)])
def test_cli_bad_frame_pairs_give_a_diagnostic_and_no_objects(boxes_pair, tmp_path, capsys, case, rc):
    # frames of different sizes cannot be a pair: an error (it exited 0 with "no objects");
    # a pair without motion is a valid pair with nothing found
    _, b, _, _, _ = boxes_pair
    f1, f2, out = tmp_path / "f1.png", tmp_path / "f2.png", tmp_path / "o.json"
    cv2.imwrite(str(f1), (cv2.resize(b, (320, 240)) if case == "sizes" else b)[:, :, ::-1])
    cv2.imwrite(str(f2), b[:, :, ::-1])
    assert cli.main([str(f1), str(f2), "--json", str(out)]) == rc
    assert (json.loads(out.read_text())["objects"] == []) if rc == 0 else not out.exists()
    err = capsys.readouterr().err
    assert ("differ in size" if case == "sizes" else "no motion") in err and "Traceback" not in err
    if rc:
        assert str(f1) in err and str(f2) in err


CAMERA_INFO_CALIBRATION = """image_width: 640
image_height: 480
camera_name: rgb_kinect
camera_matrix: {rows: 3, cols: 3, data: [525.0, 0.0, 319.5, 0.0, 525.0, 239.5, 0.0, 0.0, 1.0]}
distortion_model: plumb_bob
distortion_coefficients: {rows: 1, cols: 5, data: [0.2312, -0.7849, -0.0033, -0.0001, 0.9172]}
rectification_matrix: {rows: 3, cols: 3, data: [1, 0, 0, 0, 1, 0, 0, 0, 1]}
projection_matrix: {rows: 3, cols: 4, data: [525.0, 0.0, 319.5, 0.0, 0.0, 525.0, 239.5, 0.0, 0.0, 0.0, 1.0, 0.0]}
"""
CAMERA_INFO_ECHO = """height: 480
width: 640
distortion_model: "plumb_bob"
D: [0.2312, -0.7849, -0.0033, -0.0001, 0.9172]
K: [525.0, 0.0, 319.5, 0.0, 525.0, 239.5, 0.0, 0.0, 1.0]
R: [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0]
P: [525.0, 0.0, 319.5, 0.0, 0.0, 525.0, 239.5, 0.0, 0.0, 0.0, 1.0, 0.0]
"""


@pytest.mark.parametrize("form", ["calibration", "echo", "D"])
def test_cli_rectifies_with_the_camera_info_or_d(boxes_pair, tmp_path, capsys, form):
    da, db, _, _, _ = _distorted(boxes_pair)
    f1, f2, out, ov = tmp_path / "f1.png", tmp_path / "f2.png", tmp_path / "o.json", tmp_path / "o.png"
    cv2.imwrite(str(f1), da[:, :, ::-1])
    cv2.imwrite(str(f2), db[:, :, ::-1])
    if form == "D":
        extra = ["--D", ",".join(str(v) for v in TUM_D)]
    else:
        info = tmp_path / "info.yaml"
        info.write_text(CAMERA_INFO_CALIBRATION if form == "calibration" else CAMERA_INFO_ECHO)
        extra = ["--camera-info", str(info)]
    assert cli.main([str(f1), str(f2), "--height", "0.45", "--tilt", "10", "--json", str(out),
                     "--overlay", str(ov)] + extra) == 0
    assert len(json.loads(out.read_text())["objects"]) >= 4
    assert "objects in" in capsys.readouterr().out


@pytest.mark.parametrize("extra, why", [(["--D", "0.1,0.2,0.3"], "camera_info D does not match"),
                                        (["--D", "a,b"], "--D wants"),
                                        (["--camera-info", "MISSING"], "cannot read camera_info"),
                                        (["--camera-info", "BADK"], "K has 4 values")])
def test_cli_bad_distortion_is_a_message_not_a_traceback(boxes_pair, tmp_path, capsys, extra, why):
    a, b, _, _, _ = boxes_pair
    f1, f2, out = tmp_path / "f1.png", tmp_path / "f2.png", tmp_path / "o.json"
    cv2.imwrite(str(f1), a[:, :, ::-1])
    cv2.imwrite(str(f2), b[:, :, ::-1])
    if extra[-1] == "BADK":
        bad = tmp_path / "bad.yaml"
        bad.write_text("width: 640\nheight: 480\nK: [1, 2, 3, 4]\nD: []\n")
        extra = ["--camera-info", str(bad)]
    elif extra[-1] == "MISSING":
        extra = ["--camera-info", str(tmp_path / "none.yaml")]
    try:
        rc = cli.main([str(f1), str(f2), "--json", str(out)] + extra)
    except SystemExit as e:          # argparse's own errors exit 2
        rc = e.code
    err = capsys.readouterr().err
    assert why in err and "Traceback" not in err
    if rc == 0:
        assert json.loads(out.read_text())["objects"] == []
    else:
        assert rc == 2


def test_cli_rejects_bad_arguments_without_traceback(tmp_path, capsys):
    out = tmp_path / "o.json"
    assert cli.main(["/nonexistent1.png", "/nonexistent2.png", "--json", str(out)]) == 2
    assert "cannot read" in capsys.readouterr().err
    assert cli.main(["a.png", "b.png", "--height", "0.4", "--json", str(out)]) == 2
    grey = tmp_path / "g.png"
    cv2.imwrite(str(grey), np.full((480, 640), 128, np.uint8))
    assert cli.main([str(grey), str(grey), "--json", str(out)]) == 2
    assert not out.exists()
    assert "grey" in capsys.readouterr().err
