"""The realistic Kinect (sim/camera_model.py, depth_model.py, kinect_camera.py): each effect
against the model it claims, on synthetic inputs; a few through World."""
from dataclasses import replace

import cv2
import numpy as np
import pytest

from sos_py.common.camera import PinholeCamera, kinect
from sos_py.common.config import ConfigError, load_yaml
from sos_py.sim import camera_model as cm
from sos_py.sim import depth_model as dm
from sos_py.sim.kinect_camera import KinectCamera

CAM = kinect()
REAL = cm.KinectRealism.from_yaml(True)


def quiet(r: cm.KinectRealism = REAL, **rgb) -> cm.KinectRealism:
    """The model with the effects a test does not look at switched off."""
    d = replace(r.depth, disparity_noise_px=0.0, fixed_pattern_px=0.0, edge_drop=0.0,
                return_none=0.0, return_full=1e-9, border_px=(0, 0, 0, 0))
    return replace(r, depth=d, rgb=replace(r.rgb, **rgb))


def grey_scene(level=120, H=480, W=640):
    rgb = np.full((H, W, 3), level, np.uint8)
    z = np.full((H, W), 2.0, np.float32)
    return rgb, z, np.full((H, W), -2, np.int32)


# ---- configuration ---------------------------------------------------------------------------
def test_yaml_loads_with_every_parameter_and_the_switch():
    k = load_yaml("kinect.yaml")["kinect"]
    r = cm.KinectRealism.from_yaml()
    assert r.enabled == bool(k["realism"])
    assert cm.KinectRealism.from_yaml(True).enabled and not cm.KinectRealism.from_yaml(False).enabled
    np.testing.assert_allclose(cm.KinectRealism.from_yaml(False).D, 0.0)
    np.testing.assert_allclose(cm.KinectRealism.from_yaml(True).D, k["distortion"])


@pytest.mark.parametrize("section,key,value,words", [
    ("rgb", "noise_typo", 1.0, "unknown parameter(s) noise_typo"),
    ("rgb", "vignetting", 1.5, "rgb/vignetting must be in"),
    ("rgb", "bayer", "XYZW", "rgb/bayer must be one of"),
    ("depth", "subpixel", 0, "depth/subpixel must be in"),
    ("depth", "return_none", 0.5, "return_none"),
])
def test_bad_parameters_are_named(section, key, value, words):
    k = load_yaml("kinect.yaml")["kinect"]
    k[section] = {**k[section], key: value}
    with pytest.raises(ConfigError, match=None) as e:
        cm.KinectRealism.from_dict(k)
    assert words in str(e.value)


def test_missing_parameter_is_named():
    k = load_yaml("kinect.yaml")["kinect"]
    k["depth"] = {n: v for n, v in k["depth"].items() if n != "baseline_m"}
    with pytest.raises(ConfigError, match="missing baseline_m"):
        cm.KinectRealism.from_dict(k)


def test_camera_switch_values():
    assert cm.camera_choice(None) is None and cm.camera_choice("") is None
    assert cm.camera_choice("realistic") is True and cm.camera_choice("ideal") is False
    with pytest.raises(ValueError, match="ideal"):
        cm.camera_choice("fancy")
    import argparse
    ap = argparse.ArgumentParser()
    cm.add_camera_argument(ap)
    assert ap.parse_args(["--ideal-camera"]).camera == "ideal"
    assert ap.parse_args(["--camera", "realistic"]).camera == "realistic"
    assert ap.parse_args([]).camera is None


# ---- RGB -----------------------------------------------------------------------------------
def test_bayer_layout_and_demosaicing_round_trip():
    """A flat colour survives mosaic + demosaic for every layout (the OpenCV code is right)."""
    img = np.zeros((8, 8, 3), np.uint8)
    img[...] = (200, 100, 50)
    for pattern in cm.BAYER:
        out = cm.demosaic(cm.bayer_mosaic(img, pattern), pattern)
        np.testing.assert_allclose(out[2:6, 2:6].reshape(-1, 3), np.tile([200, 100, 50], (16, 1)), atol=1)
    m = cm.bayer_mosaic(img, "GRBG")
    assert m[0, 0] == 100 and m[0, 1] == 200 and m[1, 0] == 50 and m[1, 1] == 100   # G R / B G


@pytest.mark.parametrize("level,gain", [(40.0, 1.0), (150.0, 1.0), (150.0, 3.0)])
def test_sensor_noise_sigma_follows_shot_and_read_noise(level, gain):
    p = REAL.rgb
    raw = np.full((480, 640), level, np.float32)
    cv2.setRNGSeed(7)
    noisy = cm.sensor_noise(raw.copy(), p, gain)
    want = np.sqrt(p.shot_noise_dn2 * gain * level + (p.read_noise_dn * gain) ** 2)
    assert noisy.std() == pytest.approx(want, rel=0.03)
    assert noisy.mean() == pytest.approx(level, abs=0.05)


def test_white_balance_lifts_blue_noise_with_blue():
    """Noise is added before white balance: per channel of the output it scales with the gain."""
    p = REAL.rgb
    img = np.full((480, 640, 3), 60, np.uint8)
    sens = cm.site_map(p.sensitivity, (480, 640), p.bayer)
    wb = np.array([1.0, 1.0, 1.0 / p.sensitivity[2]])
    cv2.setRNGSeed(3)
    out, raw_means, _ = cm.expose(img, sens, cm.site_map(wb, (480, 640), p.bayer), p, 1.0)
    raw = cm.bayer_mosaic(out, p.bayer).astype(float)
    sd = {c: raw[i::2, j::2].std() for c, (i, j) in (("G", (0, 0)), ("R", (0, 1)), ("B", (1, 0)))}
    sig = lambda s: np.sqrt(p.shot_noise_dn2 * s + p.read_noise_dn ** 2)   # noqa: E731
    assert sd["R"] == pytest.approx(sig(60), rel=0.1)
    assert sd["B"] == pytest.approx(wb[2] * sig(60 * p.sensitivity[2]), rel=0.1)
    assert sd["B"] > 2 * sd["G"]
    np.testing.assert_allclose(out.reshape(-1, 3).mean(0), 60, atol=1.5)   # balanced
    np.testing.assert_allclose(raw_means, 60 * np.array(p.sensitivity), rtol=0.03)


def test_vignetting_darkens_the_corners_as_configured():
    xn = np.array([0.0, 320 / 525]), np.array([0.0, 240 / 525])
    v = cm.vignette(*xn, 0.5)
    assert v[0] == pytest.approx(1.0)
    assert v[1] == pytest.approx(1 - 0.5 * (1 - 1 / (1 + xn[0][1] ** 2 + xn[1][1] ** 2) ** 2), rel=1e-5)
    assert 0.6 < v[1] < 0.8


def test_auto_exposure_drifts_between_frames_but_stays_bounded():
    p = REAL.rgb
    ae = cm.AutoExposure(p, world_seed=3)
    means = np.array([80.0, 100.0, 60.0])       # raw channel means at unit gain
    states = [ae.at(means, k / 30.0, np.random.default_rng(k)) for k in range(200)]
    g, wb = np.array([s.gain for s in states]), np.array([s.wb for s in states])
    settled = p.ae_target_dn / float((means * wb.mean(0)) @ [0.25, 0.5, 0.25])
    assert np.abs(np.diff(g)).mean() > 0.005 * settled          # it changes from frame to frame
    assert np.abs(g / settled - 1).max() < 0.25                 # but stays near the settled gain
    assert wb[:, 1].tolist() == [1.0] * len(wb)
    assert wb[:, 2].std() > 0 and np.abs(wb[:, 2] / wb[:, 2].mean() - 1).max() < 0.15


def test_auto_exposure_settles_on_the_frames_own_scene_and_drifts_slowly():
    p = replace(REAL.rgb, ae_jitter=0.02, awb_jitter=0.0)
    ae = cm.AutoExposure(p, world_seed=1)
    quiet = cm.AutoExposure(replace(p, ae_jitter=0.0), world_seed=1)
    means = np.array([100.0, 100.0, 100.0])
    bright, dark = (quiet.at(m, 1.0, np.random.default_rng(0)).gain for m in (means, means / 2))
    assert dark / bright == pytest.approx(2.0, rel=1e-6)          # a darker scene: twice the gain
    d = np.array([ae.drift(t)[0] for t in np.arange(0, 20, 1 / 30)])
    assert 0.02 < d.std() < 0.1 and np.abs(np.diff(d)).max() < 0.03   # slow: a few % over seconds


def test_a_frame_does_not_depend_on_the_frames_rendered_before_it():
    # the lockstep ports render on demand, the simulator node every tick: the same frame
    ae = cm.AutoExposure(REAL.rgb, world_seed=5)
    means = np.array([90.0, 100.0, 70.0])
    later = ae.at(means, 2.0, np.random.default_rng(cm.frame_seed(5, cm.frame_key(2.0))))
    for k in range(10):
        ae.at(means * (1 + k), k / 10.0, np.random.default_rng(k))
    again = ae.at(means, 2.0, np.random.default_rng(cm.frame_seed(5, cm.frame_key(2.0))))
    assert again.gain == later.gain and np.array_equal(again.wb, later.wb)


# ---- geometry ------------------------------------------------------------------------------
def test_motion_field_matches_finite_differences():
    rng = np.random.default_rng(1)
    P = rng.uniform([-1, -0.8, 1.0], [1, 0.8, 4.0], (50, 3))
    mo = cm.CameraMotion((0.1, -0.05, 0.3), (0.2, -0.4, 0.6))
    x, y = P[:, 0] / P[:, 2], P[:, 1] / P[:, 2]
    du, dv = cm.motion_field(x.astype(np.float32), y.astype(np.float32), P[:, 2].astype(np.float32), CAM, mo)
    dt = 1e-5   # the camera moves by (t, w) dt: a static point moves by -(t + w x P) dt in it
    P2 = P - (np.array(mo.linear) + np.cross(np.array(mo.angular), P)) * dt
    num_u = CAM.fx * (P2[:, 0] / P2[:, 2] - x) / dt
    num_v = CAM.fy * (P2[:, 1] / P2[:, 2] - y) / dt
    np.testing.assert_allclose(du, num_u, rtol=1e-3, atol=1e-2)
    np.testing.assert_allclose(dv, num_v, rtol=1e-3, atol=1e-2)


def test_base_turning_left_moves_the_image_right():
    from sos_py.common.camera import optical_from_base
    mo = cm.CameraMotion.of_base(0.0, 1.0, optical_from_base(0.45, 10.0, 0.0))   # on the axis
    du, _ = cm.motion_field(np.zeros(1, np.float32), np.zeros(1, np.float32), np.ones(1, np.float32), CAM, mo)
    assert du[0] == pytest.approx(CAM.fx * np.cos(np.radians(10.0)), rel=0.02)


def test_distortion_round_trip_with_cv2_undistort():
    """Distort the pinhole image as the lens does, undistort it as image_proc does: the dots
    come back where they were, within a pixel."""
    img = np.zeros((480, 640), np.uint8)
    pts = [(u, v) for u in range(60, 600, 90) for v in range(50, 450, 80)]
    for u, v in pts:
        cv2.circle(img, (u, v), 4, 255, -1)
    D = REAL.D
    mx, my = cm.distortion_source_map(CAM, D)
    distorted = cv2.remap(img, mx, my, cv2.INTER_LINEAR)
    back = cv2.undistort(distorted, CAM.K, D)
    moved = 0.0
    yy, xx = np.mgrid[-8:9, -8:9]
    for u, v in pts:
        w = back[v - 8:v + 9, u - 8:u + 9].astype(float)
        assert np.hypot((w * xx).sum() / w.sum(), (w * yy).sum() / w.sum()) < 1.0
        d = cm.distort_points([(u, v)], CAM, D)[0] - (u, v)
        moved = max(moved, float(np.hypot(*d)))
    assert moved > 5.0    # and the lens did move them (corners: ~10 px)


def test_distorted_image_shows_points_where_project_points_puts_them():
    img = np.zeros((480, 640), np.uint8)
    cv2.circle(img, (560, 420), 3, 255, -1)
    mx, my = cm.distortion_source_map(CAM, REAL.D)
    out = cv2.remap(img, mx, my, cv2.INTER_LINEAR).astype(float)
    vs, us = np.nonzero(out > 60)
    want = cm.distort_points([(560, 420)], CAM, REAL.D)[0]
    assert np.hypot(us.mean() - want[0], vs.mean() - want[1]) < 0.5


def test_rolling_shutter_slants_vertical_edges_under_rotation():
    r = quiet(lens_blur_px=0.0, exposure_max_s=0.0, vignetting=0.0)
    r = replace(r, distortion=(0.0,) * 5)
    rgb, z, seg = grey_scene(40)
    rgb[:, 320:] = 200
    kc = KinectCamera(CAM, r, 0.5, 4.5)
    w = 2.0   # rad/s about the optical y axis: the image moves along u
    f = kc.process(rgb, z, seg, 0.0, cm.CameraMotion((0, 0, 0), (0, w, 0)))
    g = f.rgb[..., 1].astype(float)
    mid = (g.min() + g.max()) / 2                   # the edge: where a row crosses half level
    edge = [int(np.argmax(g[v] > mid)) for v in (20, 460)]
    want = CAM.fx * w * r.rgb.row_time_s * 440      # px between rows 20 and 460
    assert abs(edge[0] - edge[1]) == pytest.approx(want, abs=2.0)
    assert edge[0] > edge[1]   # turning the camera right (+y) moves content left, later rows more


def test_motion_blur_grows_with_speed():
    r = replace(quiet(vignetting=0.0, exposure_max_s=0.03, row_time_s=0.0), distortion=(0.0,) * 5)
    rgb, z, seg = grey_scene(40)
    rgb[:, 320:] = 200
    widths = []
    for w in (0.0, 0.3, 0.6, 1.2):
        kc = KinectCamera(CAM, r, 0.5, 4.5)
        kc.state = cm.ExposureState(1.0 / r.rgb.room_exposure, np.array([1.0, 1.0, 1.0 / 0.32]), -1.0)
        f = kc.process(rgb, z, seg, 0.0, cm.CameraMotion((0, 0, 0), (0, w, 0)))
        row = cv2.GaussianBlur(f.rgb[240:260, :, 1].astype(np.float32), (0, 0), 1.0).mean(0)
        lo, hi = np.percentile(row, 5), np.percentile(row, 95)
        widths.append(int(((row > lo + 0.1 * (hi - lo)) & (row < lo + 0.9 * (hi - lo))).sum()))
    assert widths[0] < widths[1] < widths[2] < widths[3]
    assert widths[3] == pytest.approx(0.8 * CAM.fx * 1.2 * 0.03 + widths[0], rel=0.35)


# ---- depth ---------------------------------------------------------------------------------
@pytest.mark.parametrize("z0", [1.0, 2.0, 3.0, 4.0])
def test_depth_steps_follow_the_disparity_model(z0):
    p = quiet().depth
    z = np.linspace(z0 - 0.1, z0 + 0.1, 4000, dtype=np.float32)[None, :]
    vals = np.unique(dm.disparity_depth(dm.inverse_depth(z), p, None))
    step = float(np.median(np.diff(vals)))
    want = z0 ** 2 / (p.disparity_focal_px * p.baseline_m * p.subpixel)
    assert step == pytest.approx(want, rel=0.08)


def test_depth_noise_grows_with_z_squared():
    p = replace(REAL.depth, fixed_pattern_px=0.0)
    sig = {}
    for z0 in (1.0, 2.0, 3.0):
        cv2.setRNGSeed(11)
        z = np.full((480, 640), z0, np.float32)
        d = dm.disparity_depth(dm.inverse_depth(z), p, None)
        sig[z0] = float(np.nanstd(d))
    fb = p.disparity_focal_px * p.baseline_m
    for z0, s in sig.items():
        q = z0 ** 2 / (fb * p.subpixel) / np.sqrt(12)     # the quantisation adds its own part
        assert s == pytest.approx(np.hypot(z0 ** 2 / fb * p.disparity_noise_px, q), rel=0.15)


def test_range_limits():
    r = quiet()
    z = np.tile(np.linspace(0.3, 6.0, 640, dtype=np.float32), (480, 1))
    rgb, _, seg = grey_scene()
    out = dm.kinect_depth(z, rgb, seg, {}, CAM, r.depth, 0.5, 4.5, None)
    fin = np.isfinite(out)
    assert np.isnan(out[z < 0.48]).all() and np.isnan(out[z > 4.6]).all()
    assert fin[(z > 0.55) & (z < 4.4)].all()
    assert out[fin].min() >= 0.5 and out[fin].max() <= 4.5


def box_on_wall(z_box=1.0, z_wall=2.0, cols=(300, 340), rows=(200, 280)):
    z = np.full((480, 640), z_wall, np.float32)
    z[rows[0]:rows[1], cols[0]:cols[1]] = z_box
    return z


def test_projector_shadow_left_of_a_near_box_and_ir_occlusion_right_of_it():
    p = quiet().depth
    z = box_on_wall()
    inv = dm.inverse_depth(z)
    shadow = dm.unseen_from(inv, CAM.fx, p.projector_x_m)
    hidden = dm.unseen_from(inv, CAM.fx, p.ir_camera_x_m)
    w_shadow = CAM.fx * p.projector_x_m * (1 / 1.0 - 1 / 2.0)
    w_hidden = CAM.fx * -p.ir_camera_x_m * (1 / 1.0 - 1 / 2.0)
    row = 240
    left = np.nonzero(shadow[row])[0]
    right = np.nonzero(hidden[row])[0]
    assert left.max() < 300 and 300 - left.min() == pytest.approx(w_shadow, abs=1.0)
    assert right.min() >= 340 and right.max() - 339 == pytest.approx(w_hidden, abs=1.0)
    assert not shadow[100].any() and not hidden[100].any()          # rows without the box
    assert not shadow[row, 300:340].any() and not hidden[row, 300:340].any()   # the box is seen


def test_no_shadow_on_a_plain_slanted_floor():
    p = quiet().depth
    v = np.arange(480, dtype=np.float32)[:, None]
    ray_down = (v - CAM.cy) / CAM.fy + 0.2            # a floor under a camera pitched down
    z = np.where(ray_down > 0.01, 0.45 / np.maximum(ray_down, 1e-3), np.inf).astype(np.float32)
    z = np.repeat(z, 640, axis=1)
    inv = dm.inverse_depth(z)
    assert not dm.unseen_from(inv, CAM.fx, p.projector_x_m).any()
    assert not dm.unseen_from(inv, CAM.fx, p.ir_camera_x_m).any()


def test_holes_at_occlusion_edges_and_in_the_shadow():
    r = quiet()
    d = replace(r.depth, edge_drop=0.5)
    z = box_on_wall()
    rgb, _, seg = grey_scene()
    cv2.setRNGSeed(5)
    out = dm.kinect_depth(z, rgb, seg, {}, CAM, d, 0.5, 4.5, None)
    holes = np.isnan(out)
    band = dm.occlusion_edges(dm.inverse_depth(z), d.edge_jump, d.edge_band_px)
    far_from_edges = ~cv2.dilate(band.astype(np.uint8), np.ones((25, 25), np.uint8)).astype(bool)
    assert holes[230:250, 292:298].all()                       # the shadow, left of the box
    assert 0.2 < holes[band].mean() < 0.95                     # edges lose about edge_drop, in blobs
    assert holes[far_from_edges].mean() < 0.001                # nothing elsewhere


def test_dark_far_grazing_and_metal_surfaces_lose_depth():
    d = replace(quiet().depth, return_none=REAL.depth.return_none, return_full=REAL.depth.return_full)
    rgb, z, seg = grey_scene(200)
    z[:] = 1.5
    seg[:, 320:] = 7                                            # a metal object on the right half
    cv2.setRNGSeed(2)
    out = dm.kinect_depth(z, rgb, seg, {7: d.material("metal")}, CAM, d, 0.5, 4.5, None)
    assert np.isnan(out[:, 340:]).mean() > 0.9 and np.isnan(out[:, :300]).mean() < 0.01
    # a floor seen from 0.45 m: far and grazing it loses returns, black floor more than white
    v = np.arange(480, dtype=np.float32)[:, None]
    ray_down = (v - CAM.cy) / CAM.fy + 0.2
    z = np.repeat(np.where(ray_down > 0.01, 0.45 / np.maximum(ray_down, 1e-3), np.inf), 640, axis=1)
    z = z.astype(np.float32)
    far = (z > 3.8) & (z < 4.4)
    lost = {}
    for grey in (230, 10):
        rgb[:] = grey
        out = dm.kinect_depth(z, rgb, np.full(z.shape, -1, np.int32), {}, CAM, d, 0.5, 4.5, None)
        lost[grey] = float(np.isnan(out[far]).mean())
        assert np.isfinite(out[(z > 0.6) & (z < 2.5)]).all()    # near floor: all there
    assert lost[10] > lost[230] + 0.2


def test_incidence_cos_of_planes():
    z = np.full((240, 320), 2.0, np.float32)
    c = dm.incidence_cos(dm.inverse_depth(z), CAM.scaled(0.5))
    xn = (np.arange(320) - CAM.scaled(0.5).cx) / CAM.scaled(0.5).fx
    np.testing.assert_allclose(c[120, 1:-1], (1 / np.sqrt(1 + xn ** 2))[1:-1], rtol=1e-3)


# ---- the whole camera ------------------------------------------------------------------------
def test_kinect_camera_is_deterministic_per_seed_and_frame():
    rgb, z, seg = grey_scene()
    rgb[100:300, 200:400] = (180, 60, 40)
    z[100:300, 200:400] = 1.2
    runs = []
    for seed in (4, 4, 5):
        kc = KinectCamera(CAM, REAL, 0.5, 4.5, world_seed=seed)
        runs.append([kc.process(rgb, z, seg, 0.1 * k) for k in range(3)])
    for a, b in zip(runs[0], runs[1]):
        np.testing.assert_array_equal(a.rgb, b.rgb)
        np.testing.assert_array_equal(a.depth, b.depth)
    assert not np.array_equal(runs[0][0].rgb, runs[2][0].rgb)
    assert not np.array_equal(runs[0][0].rgb, runs[0][1].rgb)       # new noise every frame
    assert runs[0][0].exposure.gain != runs[0][1].exposure.gain       # and a new exposure


@pytest.mark.parametrize("level", [40, 120, 200])
def test_kinect_camera_exposes_a_grey_scene_grey_at_the_ae_target(level):
    # AE and AWB see the channels' sensitivities: a grey room comes out grey at the target level
    # (they once saw the G sites' response only: white came out dark and yellow)
    r = quiet(vignetting=0.0, ae_jitter=0.0, awb_jitter=0.0)
    rgb, z, seg = grey_scene(level)
    f = KinectCamera(CAM, r, 0.5, 4.5).process(rgb, z, seg, 1.0)
    mean = f.rgb[40:-40, 40:-40].reshape(-1, 3).mean(axis=0)
    assert mean[1] == pytest.approx(r.rgb.ae_target_dn, rel=0.1)
    assert np.ptp(mean) < 0.05 * mean.mean(), f"grey came out {mean}"


def test_kinect_camera_registers_truth_and_borders():
    rgb, z, seg = grey_scene()
    seg[200:280, 300:340] = 3
    kc = KinectCamera(CAM, REAL, 0.5, 4.5)
    f = kc.process(rgb, z, seg, 0.0)
    left, top, right, bottom = REAL.depth.border_px
    assert np.isnan(f.depth[:, :left]).all() and np.isnan(f.depth[:top]).all()
    assert np.isnan(f.depth[:, 640 - right:]).all() and np.isnan(f.depth[480 - bottom:]).all()
    # the object's label moved with the lens, like its pixels
    vs, us = np.nonzero(f.seg == 3)
    want = cm.distort_points([(319.5, 239.5)], CAM, REAL.D)[0]
    assert abs(us.mean() - want[0]) < 1.0 and abs(vs.mean() - want[1]) < 1.0
    with pytest.raises(ValueError, match="640x480"):
        kc.process(rgb[:240, :320], z[:240, :320], seg[:240, :320], 0.0)


def test_world_renders_both_cameras_and_publishes_d():
    from sos_py.sim.arena import Furniture, empty_arena
    from sos_py.sim.world import SEG_FURNITURE, World
    a = empty_arena(room=(4.0, 4.0), origin=(-1.0, -2.0), floor_type="tiles")
    a.furniture = [Furniture("cabinet", 1.3, 0.0, 0.0, (0.4, 0.4, 0.9))]
    w_real = World(a, seed=3, sensor=cm.KinectRealism.from_yaml(True))
    w_ideal = World(a, seed=3, sensor=cm.KinectRealism.from_yaml(False))
    fr, fi = w_real.render(), w_ideal.render()
    assert fr.distortion == tuple(REAL.D) and fi.distortion == (0.0,) * 5
    assert fr.rgb.shape == fi.rgb.shape == (480, 640, 3) and fr.seg.dtype == fi.seg.dtype
    assert np.isnan(fr.depth).mean() > np.isnan(fi.depth).mean()
    # the cabinet's projector shadow on the wall behind: holes on its left in the realistic
    # depth only, as wide as the projector's offset makes them (13 px at 1.05 m before 2.9 m)
    for f, holes in ((fr, True), (fi, False)):
        left = np.array([f.depth[v, c - 11:c - 2] for v in range(150, 200)
                         for c in [int(np.argmax(f.seg[v] == SEG_FURNITURE))]])
        assert (np.isnan(left).mean() > 0.8) if holes else np.isfinite(left).all()
    assert w_real.sensor_ms > 0 and w_ideal.sensor_ms == 0
    w_real.close()
    w_ideal.close()


def test_camera_info_publishes_the_models_d():
    try:
        import genpy
        from sos_py.sim import ros_convert
    except ImportError as e:
        pytest.skip(f"no ROS message modules: {e}")
    info = ros_convert.camera_info(CAM, "camera_rgb_optical_frame", genpy.Time(1), REAL.D)
    assert info.distortion_model == "plumb_bob"
    np.testing.assert_allclose(info.D, REAL.distortion)
    assert list(info.K) == [CAM.fx, 0.0, CAM.cx, 0.0, CAM.fy, CAM.cy, 0.0, 0.0, 1.0]
    assert list(ros_convert.camera_info(CAM, "f", genpy.Time(1)).D) == [0.0] * 5
    with pytest.raises(ValueError, match="5 distortion"):
        ros_convert.camera_info(CAM, "f", genpy.Time(1), [0.1, 0.2])


# ---- a second exposure of an existing image ----------------------------------------------------
def test_reexpose_changes_exposure_adds_noise_and_blurs():
    rng = np.random.default_rng(0)
    img = cv2.GaussianBlur((rng.random((240, 320, 3)) * 200 + 20).astype(np.uint8), (0, 0), 3)
    p = REAL.rgb
    same, info = cm.reexpose(img, p, seed=1, gain=1.0, wb=(1, 1, 1))
    assert same.shape == img.shape and same.dtype == np.uint8
    diff = same.astype(float) - img
    assert abs(diff.mean()) < 1.0 and 0.5 < diff[20:-20, 20:-20].std() < 6.0   # new noise
    bright, info = cm.reexpose(img, p, seed=1, gain=1.3, wb=(1, 1, 1))
    assert bright.mean() / img.mean() == pytest.approx(1.3, rel=0.03) and info["gain"] == 1.3
    drawn = [cm.reexpose(img, p, seed=s)[1]["gain"] for s in range(20)]
    assert len(set(drawn)) == 20 and max(abs(np.log(drawn))) < 6 * 3 * p.ae_jitter
    stripes = np.zeros((240, 320, 3), np.uint8)
    stripes[:, (np.arange(320) // 8) % 2 == 1] = 160
    contrast = lambda a: a[40:200, 40:280, 1].astype(float).mean(0).std()   # noqa: E731
    along, _ = cm.reexpose(stripes, p, seed=1, gain=1.0, wb=(1, 1, 1), blur_px=(16.0, 0.0))
    across, _ = cm.reexpose(stripes, p, seed=1, gain=1.0, wb=(1, 1, 1), blur_px=(0.0, 16.0))
    assert contrast(along) < 0.2 * contrast(stripes) and contrast(across) > 0.8 * contrast(stripes)
    np.testing.assert_array_equal(cm.reexpose(img, p, seed=9)[0], cm.reexpose(img, p, seed=9)[0])
    with pytest.raises(ValueError, match="HxWx3 uint8"):
        cm.reexpose(img[..., 0], p, seed=1)


def test_frame_seeds_differ():
    seeds = {cm.frame_seed(s, k) for s in range(20) for k in range(50)}
    assert len(seeds) == 1000 and all(0 <= s < 2 ** 31 for s in seeds)


def test_other_resolutions_scale_the_border():
    cam = PinholeCamera(320, 240, 262.5, 262.5, 159.5, 119.5)
    rgb, z, seg = grey_scene(H=240, W=320)
    f = KinectCamera(cam, REAL, 0.5, 4.5).process(rgb, z, seg, 0.0)
    left = REAL.depth.border_px[0]
    assert np.isnan(f.depth[:, :left // 2]).all() and np.isfinite(f.depth[120, left:160]).mean() > 0.9
