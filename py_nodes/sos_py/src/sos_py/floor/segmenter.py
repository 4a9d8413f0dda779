"""Floor segmentation from two frames of a moving camera (paper 002 III-A, paper 000 3.3).

Pipeline: superpixels of frame 2 -> KLT tracks frame 1 -> 2 -> floor homography (odometry and the
camera mount predict it, RANSAC on the tracks refines it or replaces it) -> frame 1 warped onto
frame 2 -> consolidated homography error per superpixel (dense normal flow and KLT residuals) ->
graph cut of the MRF (eq. 1-4) -> blobs -> objects located on the ground plane.
"""
from __future__ import annotations

import time
from dataclasses import dataclass, field

import cv2
import numpy as np

from sos_py.common.camera import DistortionError, PinholeCamera, rectifier

from . import motion, mrf, objects
from .appearance import FloorColour, band_novelty, chroma_features, superpixel_means
from .depth_objects import depth_objects
from .objects import FloorDetection
from .params import FloorParams
from .superpixels import adjacency, superpixels


@dataclass
class SegmentationResult:
    objects: list[FloorDetection]
    diagnostic: str = ""                      # empty when the frame pair was usable
    ms: float = 0.0
    timings: dict = field(default_factory=dict)
    labels: np.ndarray | None = None          # superpixel labels (processing resolution)
    sp_object: np.ndarray | None = None       # 0/1 per superpixel
    xi: np.ndarray | None = None              # consolidated error per superpixel (px)
    sigma: float = 0.0
    object_mask: np.ndarray | None = None     # full resolution bool
    H: np.ndarray | None = None               # floor homography at full resolution
    H_source: str = "none"
    n_tracks: int = 0
    scale: float = 1.0
    roi_top: int = 0                          # first processed row (full resolution)
    rejected: list = field(default_factory=list)   # blobs that failed a test (extra["rejected"])
    h_app: np.ndarray | None = None           # apparent height above the floor per superpixel (m)
    z_app: np.ndarray | None = None           # colour novelty against the floor (noise units)
    zeff: np.ndarray | None = None            # error in noise units, capped by the apparent height
    z_par: np.ndarray | None = None           # the homography error's part of zeff
    floor: object | None = None               # appearance.FloorColour of frame 2 (processing scale)
    floor_evidence: np.ndarray | None = None  # per superpixel: measured to be floor
    exposure_gain: float = 1.0                # frame 2's exposure over frame 1's, measured
    rgb2: np.ndarray | None = None            # frame 2 as segmented (rectified): the pixels of bbox/mask
    depth2: np.ndarray | None = None          # its depth, rectified alike (nearest)


def _grey(rgb: np.ndarray) -> np.ndarray:
    return cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)


def check_frames(rgb1, rgb2) -> str:
    """A diagnostic for frames that cannot be segmented, or '' when they can."""
    for name, im in (("frame 1", rgb1), ("frame 2", rgb2)):
        if im is None or not isinstance(im, np.ndarray) or im.size == 0:
            return f"{name} is empty or unreadable"
        if im.ndim != 3 or im.shape[2] != 3:
            return f"{name} is a grey image ({im.shape}): colour (3-channel) frames are needed"
        if im.dtype != np.uint8:
            return f"{name} has pixel type {im.dtype}: 8-bit colour is needed"
        if min(im.shape[:2]) < 32:
            return f"{name} is too small ({im.shape[1]}x{im.shape[0]})"
    if rgb1.shape != rgb2.shape:
        return (f"frames differ in size ({rgb1.shape[1]}x{rgb1.shape[0]} vs "
                f"{rgb2.shape[1]}x{rgb2.shape[0]})")
    return ""


def exposure_gain(a: np.ndarray, b: np.ndarray, valid: np.ndarray | None = None,
                  paired: bool = False, lo: float = 16.0, hi: float = 239.0) -> float:
    """The exposure change g with b ~ g a between two grey images of one scene, from the images.

    Auto exposure and white balance change between frames (a real camera's by 10-30 %); KLT and
    the photometric residual assume constant brightness.  ``a`` may be frame 1 warped onto
    frame 2 (``paired``): then the median of the pixel ratios, which objects moving against
    the floor do not shift; without a warp, the ratio of the mean grey levels.  Pixels
    near black or saturation carry no ratio."""
    a = np.asarray(a, np.float32)
    b = np.asarray(b, np.float32)
    ok = (a > lo) & (a < hi) & (b > lo) & (b < hi)
    if valid is not None:
        ok &= valid
    if ok.sum() < 100:
        return 1.0
    if paired:
        g = float(np.median(b[ok][::3] / a[ok][::3]))     # a third of the pixels: precise enough
    else:
        g = float(b[ok].mean() / max(a[ok].mean(), 1e-6))
    return float(np.clip(g, 0.25, 4.0)) if np.isfinite(g) else 1.0


def banded_sigma(xi: np.ndarray, row: np.ndarray, good: np.ndarray, floor: float, per_band: int
                 ) -> np.ndarray:
    """Noise level per superpixel from the median error of superpixels in the same image rows.

    The far floor is minified and resampled, so its residual noise is several times the near
    floor's; one global sigma would either miss near objects or flood the far floor with blobs.
    """
    out = np.full(len(xi), floor)
    idx = np.nonzero(good)[0]
    if len(idx) == 0:
        return out
    order = idx[np.argsort(row[idx])]
    nb = max(1, len(order) // max(per_band, 1))
    centres, sigmas = [], []
    for chunk in np.array_split(order, nb):
        centres.append(float(np.median(row[chunk])))
        sigmas.append(max(floor, 1.4826 * float(np.median(xi[chunk]))))
    return np.interp(row, centres, sigmas)


def _to_world(det: FloorDetection, T_world_base: np.ndarray | None) -> None:
    """The detection's ground position and covariance in the world (odom) frame, when known."""
    if T_world_base is not None and det.ground_xy is not None:
        R = T_world_base[:2, :2]
        det.world_xy = R @ det.ground_xy + T_world_base[:2, 3]
        det.world_cov = R @ det.ground_cov @ R.T


@dataclass
class _Work:
    """One pair at processing resolution, shared by the stages of ``FloorSegmenter.segment``."""
    s: float                      # processing scale
    cam: PinholeCamera            # full-resolution pinhole camera of the (rectified) images
    pcam: PinholeCamera           # the same at processing scale
    im2: np.ndarray               # frame 2 RGB at processing scale
    g1: np.ndarray                # grey frames (uint8); g1 scaled to frame 2's exposure
    g2: np.ndarray
    valid: np.ndarray | None      # rectified pixels with a source in the raw image (None: all)
    gain: float                   # exposure of frame 2 / frame 1
    roi_top: int = 0              # first processed row (processing scale)
    T_bo: np.ndarray | None = None


def _scale_camera(cam: PinholeCamera, w: int, h: int) -> PinholeCamera:
    if (w, h) == (cam.width, cam.height):
        return cam
    f = w / cam.width    # the intrinsics are for another resolution: scale them with the image
    return PinholeCamera(w, h, cam.fx * f, cam.fy * f, (cam.cx + .5) * f - .5, (cam.cy + .5) * f - .5)


class FloorSegmenter:
    """ROS-free core used by the node, ``./sos segment`` and the benchmark.

    ``distortion``: camera_info.D of the images (None or zeros: pinhole images), of
    ``distortion_model`` (camera_info's name; None: told by D's length), ``P`` camera_info.P (None:
    K). The frames are then rectified first (``common.camera.rectify``, as image_proc does: the
    rectified images are pinhole images of P's intrinsics), and every pixel coordinate
    of the result (bbox, mask, contour) is in the rectified image, which the result holds
    (``rgb2``, ``depth2``) for whoever crops from it. A D that cannot belong to the images is
    every result's diagnostic."""

    def __init__(self, params: FloorParams | None = None, camera: PinholeCamera | None = None,
                 distortion=None, distortion_model: str | None = None, P=None):
        self.p = params or FloorParams()
        self.camera = camera or PinholeCamera()
        self.distortion = distortion
        self.distortion_model = distortion_model or None
        self.P = None if P is None or not np.any(P) else np.asarray(P, float).reshape(3, -1)
        self._rectifiers: dict = {}     # camera -> Rectifier, or the DistortionError's message
        # per-call scratch for the blob tests (the floor colour model, frame 2, its scale)
        self._floor = None
        self._rgb2, self._scale = None, 1.0

    def segment(self, rgb1: np.ndarray, rgb2: np.ndarray, T_c2_c1: np.ndarray | None = None,
                T_base_optical: np.ndarray | None = None, depth2: np.ndarray | None = None,
                T_world_base2: np.ndarray | None = None) -> SegmentationResult:
        """Objects on the floor in frame 2.

        ``T_c2_c1``: camera motion (points of camera 1 into camera 2, e.g. from odometry), or None.
        ``T_base_optical``: the camera mount (height, tilt), or None when unknown (no ground
        positions, homography from the tracks alone).  ``depth2``: metres along the optical axis,
        registered to frame 2, NaN or 0 where there is no return.
        """
        t0 = time.thread_time()
        res = SegmentationResult([])

        def done(diagnostic=""):
            res.diagnostic = diagnostic
            res.ms = (time.thread_time() - t0) * 1e3
            return res

        diag = check_frames(rgb1, rgb2)
        if diag:
            return done(diag)
        cam = _scale_camera(self.camera, rgb2.shape[1], rgb2.shape[0])
        rect = self._rectifier(cam)
        if isinstance(rect, str):
            return done(f"camera_info D does not match the images: {rect}")
        if rect is not None and rect.identity:
            rect = None
        if rect is not None:
            cam = rect.rectified
            rgb1, rgb2 = rect.image(rgb1), rect.image(rgb2)
            if depth2 is not None and depth2.shape[:2] == rgb2.shape[:2]:
                depth2 = rect.depth(depth2)
        res.rgb2, res.depth2 = rgb2, depth2
        wk = self._prepare(rgb1, rgb2, cam, rect, T_base_optical, res)
        diag, fh, tr, T_c2_c1 = self._homography(wk, T_c2_c1, res)
        if diag:
            return done(diag)
        self._segment_floor(wk, fh.H, tr, T_c2_c1, res)
        diag = self._objects(wk, rgb2, depth2, T_world_base2, res)
        return done(diag)

    def _rectifier(self, cam: PinholeCamera):
        """The Rectifier for this camera, None without distortion, the reason when D is bad."""
        if self.distortion is None:
            return None
        if cam not in self._rectifiers:
            P = self.P
            if P is not None and (cam.width, cam.height) != (self.camera.width, self.camera.height):
                f = cam.width / self.camera.width       # P, like K, scales with the image
                P = np.array([[P[0, 0] * f, 0, (P[0, 2] + .5) * f - .5], [0, P[1, 1] * f, (P[1, 2] + .5) * f - .5],
                              [0, 0, 1.0]])
            try:
                self._rectifiers[cam] = rectifier(cam, self.distortion, P, model=self.distortion_model)
            except DistortionError as e:
                self._rectifiers[cam] = str(e)
        return self._rectifiers[cam]

    def _prepare(self, rgb1, rgb2, cam, rect, T_bo, res) -> _Work:
        """Frames at processing scale, grey, frame 1 brought to frame 2's exposure."""
        t = time.thread_time()
        p = self.p
        s = float(p.superpixels_scale)
        if s != 1.0:
            im1 = cv2.resize(rgb1, None, fx=s, fy=s, interpolation=cv2.INTER_AREA)
            im2 = cv2.resize(rgb2, None, fx=s, fy=s, interpolation=cv2.INTER_AREA)
        else:
            im1, im2 = rgb1, rgb2
        pcam = cam.scaled(s) if s != 1.0 else cam
        g1, g2 = _grey(im1), _grey(im2)
        valid = None
        if rect is not None:
            # the rectified image's corners have no source: keep them (and the blend at their
            # edge) out of the tracks, the residual and the colour model
            v = cv2.resize(rect.valid.astype(np.uint8), (g2.shape[1], g2.shape[0]),
                           interpolation=cv2.INTER_NEAREST)
            valid = cv2.erode(v, np.ones((5, 5), np.uint8)) > 0
        gain = exposure_gain(g1, g2, valid)
        if abs(gain - 1.0) > 0.01:
            g1 = cv2.convertScaleAbs(g1, alpha=gain)
        wk = _Work(s, cam, pcam, im2, g1, g2, valid, gain, T_bo=T_bo)
        hh = g2.shape[0]
        if T_bo is not None:
            hz = objects.horizon_row(pcam, T_bo)
            wk.roi_top = int(np.clip(np.floor(hz) - p.superpixels_horizon_margin_px * s, 0, hh - 8))
        res.scale, res.roi_top, res.exposure_gain = s, int(round(wk.roi_top / s)), gain
        res.timings["prepare_ms"] = (time.thread_time() - t) * 1e3
        return wk

    def _homography(self, wk: _Work, T_c2_c1, res):
        """KLT tracks and the floor homography: (diagnostic, FloorHomography, tracks, T_c2_c1)."""
        t = time.thread_time()
        p, s, T_bo = self.p, wk.s, wk.T_bo
        g1, g2 = wk.g1, wk.g2
        hh, ww = g2.shape
        fallback_top = int(hh * (1.0 - p.tracks_fallback_floor_fraction))

        def floor_candidates(pts):
            top = wk.roi_top + 2 if T_bo is not None else fallback_top
            return pts[:, 1] >= top

        H_pred = None
        baseline = None
        if T_c2_c1 is not None and T_bo is not None:
            n, d = motion.floor_plane_optical(T_bo)
            H_pred = motion.predicted_homography(wk.pcam.K, T_c2_c1, n, d)
            baseline = float(np.linalg.norm(T_c2_c1[:3, 3]))
        mask = np.zeros_like(g1)
        mask[wk.roi_top if T_bo is not None else fallback_top:] = 255
        if wk.valid is not None:
            mask[~wk.valid] = 0
        klt = dict(max_corners=p.tracks_max_corners, quality=p.tracks_quality,
                   min_distance=max(2, int(round(p.tracks_min_distance_px * s))),
                   win=p.tracks_window_px, levels=p.tracks_levels)
        if H_pred is not None:
            tr = motion.aligned_tracks(g1, g2, H_pred, mask, **klt)
        else:
            tr = motion.klt_tracks(g1, g2, mask, **klt)
        res.timings["tracks_ms"] = (time.thread_time() - t) * 1e3
        res.n_tracks = len(tr)
        diag = self._track_problem(tr, baseline, ww, hh, s)
        if diag:
            return diag, None, tr, T_c2_c1
        t = time.thread_time()
        planar = None
        if T_bo is not None:
            q0 = (motion.planar_motion_from_T(T_c2_c1, T_bo) if T_c2_c1 is not None else np.zeros(3))
            planar = (wk.pcam.K, T_bo, q0)
        est = dict(ransac_px=p.tracks_ransac_px * s, gate_px=p.tracks_gate_px * s,
                   min_tracks=p.tracks_min_tracks, pred_ok_px=p.tracks_prediction_ok_px * s)
        fh = motion.estimate_floor_homography(tr, floor_candidates, H_pred, planar=planar, **est)
        if H_pred is None and fh.H is not None:
            # second pass: re-track on frame 1 aligned by the first estimate (see aligned_tracks)
            tr2 = motion.aligned_tracks(g1, g2, fh.H, mask, **klt)
            if len(tr2) >= p.tracks_min_tracks:
                if fh.T_c2_c1 is not None:
                    planar = (wk.pcam.K, T_bo, motion.planar_motion_from_T(fh.T_c2_c1, T_bo))
                fh2 = motion.estimate_floor_homography(tr2, floor_candidates, None, planar=planar, **est)
                if fh2.H is not None:
                    fh, tr = fh2, tr2
                    res.n_tracks = len(tr)
        if fh.T_c2_c1 is not None:
            T_c2_c1 = fh.T_c2_c1
        res.timings["homography_ms"] = (time.thread_time() - t) * 1e3
        res.H_source = fh.source
        if fh.H is None:
            return f"no floor homography: {fh.inliers} tracks agree on a floor plane", fh, tr, T_c2_c1
        S, S_inv = np.diag([s, s, 1.0]), np.diag([1 / s, 1 / s, 1.0])
        res.H = S_inv @ fh.H @ S
        return "", fh, tr, T_c2_c1

    def _track_problem(self, tr, baseline, ww, hh, s) -> str:
        """Why these tracks cannot give a floor homography ('' when they can)."""
        p = self.p
        if len(tr) < p.tracks_min_tracks:
            return (f"too few tracks on the floor ({len(tr)} < {p.tracks_min_tracks}): "
                    "texture-less floor or blurred frames")
        # tracks bunched on a few objects do not pin down a floor plane
        cells = len({(int(u * 8 / ww), int(v * 6 / hh)) for u, v in tr.p1})
        if cells < p.tracks_min_cells:
            return (f"tracks cover only {cells} of 48 image cells (< {p.tracks_min_cells}): "
                    "texture-less floor")
        flow = np.linalg.norm(tr.p2 - tr.p1, axis=1)
        if baseline is not None:
            if baseline < p.tracks_min_baseline_m:
                return (f"no motion: camera moved {baseline * 100:.1f} cm "
                        f"(< {p.tracks_min_baseline_m * 100:.0f} cm), no parallax to measure")
        elif np.median(flow) < p.tracks_min_motion_px * s:
            return f"no motion: median track displacement {np.median(flow) / s:.2f} px"
        return ""

    def _superpixels(self, wk: _Work) -> np.ndarray:
        """Superpixel labels of frame 2's floor rows (smaller beyond superpixels/far_range_m)."""
        p, s, T_bo = self.p, wk.s, wk.T_bo
        hh = wk.g2.shape[0]
        sub = wk.im2[wk.roi_top:]
        rs_near = max(3, int(round(p.superpixels_region_size * s)))
        split = 0
        if T_bo is not None and p.superpixels_far_region_size > 0:
            # a 5 cm object 5 m away is ~5 px: smaller superpixels in the far band, where objects
            # are small, and larger ones near, where they are big (SLIC costs the same either way)
            pf = np.linalg.inv(T_bo) @ [p.superpixels_far_range_m + T_bo[0, 3], 0.0, 0.0, 1.0]
            if pf[2] > 0:
                split = int(np.clip(wk.pcam.cy + wk.pcam.fy * pf[1] / pf[2] - wk.roi_top, 0,
                                    hh - wk.roi_top))
        args = (p.superpixels_method, p.superpixels_iterations, p.superpixels_ruler)
        if 8 <= split < hh - wk.roi_top - 8:
            rs_far = max(3, int(round(p.superpixels_far_region_size * s)))
            lab_far = superpixels(sub[:split], args[0], rs_far, *args[1:])
            lab_near = superpixels(sub[split:], args[0], rs_near, *args[1:])
            return np.vstack([lab_far, lab_near + lab_far.max() + 1])
        return superpixels(sub, args[0], rs_near, *args[1:])

    def _segment_floor(self, wk: _Work, H, tr, T_c2_c1, res) -> None:
        """Superpixels, their homography error and colour novelty, and the MRF's graph cut."""
        t = time.thread_time()
        labels_roi = self._superpixels(wk)
        hh, ww = wk.g2.shape
        labels = np.full((hh, ww), -1, np.int32)
        labels[wk.roi_top:] = labels_roi
        nsp = int(labels_roi.max()) + 1
        res.timings["superpixels_ms"] = (time.thread_time() - t) * 1e3
        t = time.thread_time()
        xi, weight, inside, verified = self._homography_error(wk, H, tr, labels_roi, nsp)
        weight0 = weight
        # floor candidates for the colour model: texture to measure parallax on, or a KLT track
        # that verifies the floor homography
        measured = (weight >= self.p.appearance_floor_min_weight) | verified
        z_par, z_eff, z_app, floor, weight = self._unaries(wk, H, T_c2_c1, xi, weight, measured,
                                                           labels_roi, nsp, res)
        weight = np.where(inside, weight, 1.0)     # the rectified image's empty corners are floor
        z_eff = np.where(inside, z_eff, 0.0)
        res.timings["residual_ms"] = (time.thread_time() - t) * 1e3
        t = time.thread_time()
        pairs, boundary = adjacency(labels_roi)
        p = self.p
        x = mrf.graph_cut(z_eff, weight, pairs, boundary, 1.0, p.mrf_tau, p.mrf_lambda, p.mrf_contrast)
        res.timings["graphcut_ms"] = (time.thread_time() - t) * 1e3
        res.labels, res.sp_object, res.xi = labels, x, xi
        # what says floor: texture for a parallax measurement (half the unary weight) or a
        # verifying track, and neither parallax nor colour
        res.floor_evidence = (((weight0 >= 0.5) | verified) & (z_eff < 0.5 * p.mrf_tau) & (x == 0))
        res.z_par, res.floor = z_par, floor

    def _homography_error(self, wk: _Work, H, tr, labels_roi, nsp):
        """Consolidated homography error per superpixel (full-resolution px), its unary weight
        (texture), whether it lies inside the image (rectified corners) and whether a KLT track
        in it verifies the floor homography."""
        p, s, top = self.p, wk.s, wk.roi_top
        hh, ww = wk.g2.shape
        # warp with the ROI offset folded in so only the processed rows are computed
        Hroi = np.array([[1, 0, 0], [0, 1, -top], [0, 0, 1]], float) @ H
        g1f = wk.g1.astype(np.float32)
        size = (ww, hh - top)
        g1w = cv2.warpPerspective(g1f, Hroi, size, flags=cv2.INTER_LINEAR,
                                  borderMode=cv2.BORDER_CONSTANT, borderValue=-1.0)
        src_ok = np.ones_like(g1f) if wk.valid is None else wk.valid.astype(np.float32)
        valid = cv2.warpPerspective(src_ok, Hroi, size, flags=cv2.INTER_NEAREST,
                                    borderMode=cv2.BORDER_CONSTANT, borderValue=0) > 0.5
        if wk.valid is not None:
            valid &= wk.valid[top:]
        valid = cv2.erode(valid.astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
        g2f = wk.g2[top:].astype(np.float32)
        # the exposure, measured again where the frames now overlap pixel for pixel
        g = exposure_gain(g1w, g2f, valid, paired=True)
        if abs(g - 1.0) > 0.005:
            g1w = np.where(g1w >= 0, g1w * np.float32(g), g1w)
        xi_p, tex = mrf.dense_residual(g2f, g1w, valid, labels_roi, nsp, p.residual_blur_sigma_px,
                                       p.residual_grad_floor)
        if p.residual_mode == "grid":
            xi_d, n_grid = mrf.grid_residual(g2f, g1w, valid, labels_roi, nsp,
                                             max(2, int(round(p.residual_grid_step_px * s))),
                                             p.residual_grid_window_px, 2, p.residual_grid_min_eig,
                                             p.residual_quantile)
            tex = np.where(n_grid > 0, tex, 0.0)
        else:
            xi_d = xi_p
        r_tr = np.linalg.norm(motion.apply_h(H, tr.p1) - tr.p2, axis=1)
        p2_roi = tr.p2 - [0, top]
        inroi = p2_roi[:, 1] >= 0
        xi_t, n_t = mrf.track_residual(labels_roi, nsp, p2_roi[inroi], r_tr[inroi])
        # superpixels where a KLT track verifies the floor homography
        inl = inroi & (r_tr < p.tracks_ransac_px * s)
        q = np.round(p2_roi[inl]).astype(int)
        q[:, 0] = np.clip(q[:, 0], 0, ww - 1)
        q[:, 1] = np.clip(q[:, 1], 0, hh - top - 1)
        verified = np.bincount(labels_roi[q[:, 1], q[:, 0]], minlength=nsp) > 0
        # tracks are sparse but exact; blend them in proportion to their count
        wt = p.residual_track_weight * n_t
        xi = np.where(np.isfinite(xi_t), (np.nan_to_num(xi_d) + wt * np.nan_to_num(xi_t)) / (1 + wt), xi_d)
        xi = xi / s                               # in full-resolution pixels
        weight = np.clip(tex / max(p.residual_min_texture, 1e-9), 0.0, 1.0)
        weight[~np.isfinite(xi)] = 0.0
        if wk.valid is None:
            inside = np.ones(nsp, bool)
        else:
            cnt = np.maximum(np.bincount(labels_roi.ravel(), minlength=nsp), 1)
            inside = np.bincount(labels_roi.ravel(), weights=wk.valid[top:].ravel(), minlength=nsp) / cnt > 0.5
        return xi, weight, inside, verified

    def _unaries(self, wk: _Work, H, T_c2_c1, xi, weight, measured, labels_roi, nsp, res):
        """The homography error in noise units, capped by the apparent height it means, and the
        colour novelty: (z_par, z_eff, z_app, appearance.FloorColour or None, unary weight).
        ``measured``: superpixels whose parallax was measured (floor candidates for the colour
        model)."""
        p, s, top = self.p, wk.s, wk.roi_top
        hh, ww = wk.g2.shape
        good = np.isfinite(xi) & (weight > 0.5)
        # noise level from the superpixels themselves (most of them are floor)
        res.sigma = max(p.mrf_sigma_min_px, 1.4826 * float(np.median(xi[good])) if good.any() else 0.0)
        # apparent height: an object of height h shifts by about flow_t * h / (H - h) against the
        # floor, flow_t being the translational floor flow; near the image bottom the floor flow is
        # large, so a residual there that is many sigma but a few mm high is resampling noise
        cnt = np.maximum(np.bincount(labels_roi.ravel(), minlength=nsp), 1)
        vv, uu = np.mgrid[top:hh, 0:ww]
        cu = np.bincount(labels_roi.ravel(), weights=uu.ravel(), minlength=nsp) / cnt
        cv = np.bincount(labels_roi.ravel(), weights=vv.ravel(), minlength=nsp) / cnt
        cen = np.stack([cu, cv], 1)
        H_rot = motion.rotation_homography(wk.pcam.K, T_c2_c1) if T_c2_c1 is not None else np.eye(3)
        flow_t = np.linalg.norm(motion.apply_h(H, cen) - motion.apply_h(H_rot, cen), axis=1) / s
        cam_h = float(wk.T_bo[2, 3]) if wk.T_bo is not None else p.residual_nominal_height_m
        h_app = cam_h * xi / (flow_t + xi + 1e-9)
        sig_i = banded_sigma(xi, cv, good, p.mrf_sigma_min_px, p.mrf_band_superpixels)
        z = np.nan_to_num(xi / sig_i, nan=0.0)
        z_eff = np.nan_to_num(np.minimum(z, p.mrf_tau * h_app / max(p.residual_min_height_m, 1e-6)), nan=0.0)
        z_par = z_eff.copy()
        z_app = np.zeros(nsp)
        floor = None
        if p.appearance_weight > 0:
            mean_rgb = superpixel_means(wk.im2[top:], labels_roi, nsp, cnt)
            # the floor to compare with: superpixels whose measured parallax says floor (a white
            # bottle's body has no parallax to measure, and near the camera it would fill the
            # neighbourhood of its own superpixels)
            floorish = (z_eff < 0.5 * p.mrf_tau) & measured
            if p.appearance_broad_exclude > 0:
                # nor what is far from the floor's broad look (a big object fills its own
                # neighbourhood): the local model compares it with the floor around it
                floorish &= band_novelty(chroma_features(mean_rgb), cv, floorish, p.mrf_band_superpixels,
                                         p.appearance_min_spread) < p.appearance_broad_exclude
            floor = FloorColour.fit(mean_rgb, cu, cv, floorish, p.appearance_neighbours,
                                    p.appearance_row_weight, p.appearance_min_spread,
                                    p.appearance_anchor_px * s, p.appearance_brightness_weight)
        if floor is not None:
            z_app = floor.novelty(chroma_features(mean_rgb), cu, cv)
            z_col = p.appearance_weight * z_app * p.mrf_tau / p.appearance_tau
            # texture makes the homography error reliable, not the colour: a uniformly coloured
            # object is novel without texture (but a colour like the floor's says little where
            # there is no texture to measure parallax on: such a superpixel follows its neighbours)
            weight = np.where(z_col > z_eff, np.maximum(weight, np.clip(z_col / p.mrf_tau, 0, 1)), weight)
            z_eff = np.maximum(z_eff, z_col)
        res.h_app, res.z_app, res.zeff = h_app, z_app, z_eff
        return z_par, z_eff, z_app, floor, weight

    def _objects(self, wk: _Work, rgb2, depth2, T_world_base2, res) -> str:
        """Blobs of the cut at full resolution, tested and located; the diagnostic ('' if none)."""
        t = time.thread_time()
        p, s, cam, T_bo = self.p, wk.s, wk.cam, wk.T_bo
        h_full, w_full = rgb2.shape[:2]
        hh, ww = wk.g2.shape
        labels, x = res.labels, res.sp_object
        labels_roi = labels[wk.roi_top:]

        def finish(diag=""):
            res.timings["blobs_ms"] = (time.thread_time() - t) * 1e3
            return diag
        obj_small = np.zeros((hh, ww), np.uint8)
        obj_small[wk.roi_top:] = x[labels_roi]
        str_small = np.zeros((hh, ww), np.float32)
        str_small[wk.roi_top:] = np.nan_to_num(res.zeff, nan=0.0).astype(np.float32)[labels_roi]
        if s != 1.0:
            obj = cv2.resize(obj_small, (w_full, h_full), interpolation=cv2.INTER_NEAREST)
            strength = cv2.resize(str_small, (w_full, h_full), interpolation=cv2.INTER_NEAREST)
        else:
            obj, strength = obj_small, str_small
        res.object_mask = obj.astype(bool)
        frac = float(x[labels_roi].sum()) / max(1, (hh - wk.roi_top) * ww)
        if frac > p.blobs_max_nonfloor_fraction:
            return finish(f"{frac:.0%} of the floor region disagrees with the floor homography "
                          f"(> {p.blobs_max_nonfloor_fraction:.0%}): the floor is not a plane here or "
                          "the motion estimate is wrong")
        if p.blobs_close_px > 0:
            # a far object's top and bottom can fall in superpixels a row or two apart: one blob
            k = np.ones((2 * p.blobs_close_px + 1, 1), np.uint8)
            obj = cv2.morphologyEx(obj, cv2.MORPH_CLOSE, k)
            res.object_mask = obj.astype(bool)
        blobs = objects.extract_blobs(obj, strength, p.blobs_min_area_px)
        if p.blobs_merge_gap_px > 0 and T_bo is None:
            # hand-held: nothing metric tells an object's parts apart from two objects
            lab_f = labels if s == 1.0 else cv2.resize(labels, (w_full, h_full), interpolation=cv2.INTER_NEAREST)
            blobs = objects.merge_across_unmeasured(blobs, lab_f, res.floor_evidence,
                                                    p.blobs_merge_gap_px, strength)
        if T_bo is not None and p.blobs_split_tall:
            blobs, obj = _split_tall(blobs, obj, strength, objects.horizon_row(cam, T_bo), p.blobs_min_area_px)
            res.object_mask = obj.astype(bool)
        lab_full = labels if s == 1.0 else cv2.resize(labels, (w_full, h_full), interpolation=cv2.INTER_NEAREST)
        self._floor = res.floor if p.appearance_weight > 0 else None
        self._rgb2, self._scale = rgb2, s
        kept = []
        hz_full = objects.horizon_row(cam, T_bo) if T_bo is not None else None
        for b in blobs:
            why = self._reject(b, lab_full, res.z_app, res.z_par, hz_full, cam, T_bo)
            if not why and T_bo is not None:
                why = self._locate(b, cam, T_bo, depth2, T_world_base2)
            if why:
                b.extra["rejected"] = why
                res.rejected.append(b)
                continue
            kept.append(b)
        if len(kept) > p.blobs_max_count:
            return finish(f"{len(kept)} blobs (> {p.blobs_max_count}): the residual is noise, not objects")
        # after the count: too many parallax blobs says the homography is off, not the depth
        if (p.depth_objects_enabled and T_bo is not None and depth2 is not None
                and depth2.shape[:2] == (h_full, w_full)):
            kept += self._depth_objects(kept, depth2, cam, T_bo, T_world_base2)
        res.objects = kept
        return finish()

    def _locate(self, b, cam, T_bo, depth2, T_world_base2) -> str:
        """Ground position of a kept blob (depth where there is some); 'flat in depth' when its
        returns all lie on the floor."""
        p = self.p
        if depth2 is not None and depth2.shape[:2] == (cam.height, cam.width):
            objects.localize_depth(b, cam, T_bo, depth2, p.localization_depth_max_m,
                                   p.localization_depth_min_points, p.localization_depth_check_sigma)
            if p.blobs_structure_radius_m > 0 and objects.tall_structure_above(
                    b, cam, T_bo, depth2, p.blobs_structure_height_m, p.blobs_structure_radius_m,
                    p.depth_objects_min_points, p.localization_depth_max_m):
                return "tall structure"    # a furniture leg's foot, a plinth, a baseboard
            # only near: farther, the Kinect's noise (k z^2) exceeds a 2 cm object's height
            if (p.blobs_reject_flat_in_depth and b.distance_m is not None
                    and b.distance_m <= p.blobs_flat_check_range_m
                    and b.n_depth_points >= 4 * p.localization_depth_min_points
                    and b.extra.get("depth_above_floor", 0) < p.localization_depth_min_points):
                return "flat in depth"     # floor texture, shadow or stain
        _to_world(b, T_world_base2)
        return ""

    def _depth_objects(self, kept, depth2, cam, T_base_optical, T_world_base2):
        """Small objects standing in the depth image that the parallax test did not find."""
        p = self.p
        have = [b.ground_xy for b in kept if b.ground_xy is not None]
        out = []
        for d in depth_objects(depth2, cam, T_base_optical, p.depth_objects_range_m,
                               min_points=p.depth_objects_min_points,
                               max_extent_m=p.depth_objects_max_extent_m,
                               max_height_m=p.depth_objects_max_height_m):
            if any(np.hypot(*(d.ground_xy - g)) < p.depth_objects_same_m for g in have):
                continue
            _to_world(d, T_world_base2)
            out.append(d)
        return out

    def _reject(self, b: FloorDetection, lab_full, z_app, z_par, hz_full, cam, T_base_optical) -> str:
        """Why a blob is not a small object on the floor ('' when it is one); localises it."""
        p = self.p
        if b.peak_sigma < p.blobs_min_peak_sigma:
            return "weak"
        x0, y0, x1, y1 = b.bbox
        sp = np.unique(lab_full[y0:y1, x0:x1][b.mask])
        sp = sp[sp >= 0]
        b.extra["z_app"] = float(z_app[sp].max()) if len(sp) else 0.0
        b.extra["z_par"] = float(z_par[sp].max()) if len(sp) else 0.0
        if hz_full is not None and y0 <= hz_full:
            return "above horizon"      # wall or furniture: an object lower than the camera stays below
        if T_base_optical is None:
            return ""
        if self._floor is not None and p.blobs_refine_novelty > 0:
            objects.refine_by_colour(b, self._rgb2, self._floor, self._scale, p.blobs_refine_novelty)
        objects.localize_pinhole(b, cam, T_base_optical, p.localization_pixel_sigma_px,
                                 p.localization_tilt_sigma_deg)
        if b.distance_m is None or b.distance_m > p.blobs_max_range_m:
            return "out of range"       # no floor contact in range: a wall bottom or beyond the room
        if b.size_m is not None and b.size_m[0] > p.blobs_max_width_m:
            return "too wide"
        if b.size_m is not None and b.size_m[2] > p.blobs_max_height_m:
            return "too tall"           # furniture legs, door frames
        if p.blobs_min_floor_behind > 0 and p.appearance_weight > 0:
            fb = objects.floor_behind_fraction(b, lab_full, z_app, p.blobs_floor_behind_novelty)
            b.extra["floor_behind"] = fb
            if fb < p.blobs_min_floor_behind:
                return "no floor behind"    # wall baseboard, cabinet plinth
        # walls and furniture stand at the far end of the view; nearer, plank seams and tile
        # edges also change the floor's colour from front to back
        if (self._floor is not None and p.blobs_max_behind_change > 0
                and b.distance_m >= p.blobs_behind_check_range_m):
            ch = objects.behind_vs_front_change(b, self._rgb2, self._floor, self._scale)
            b.extra["behind_change"] = ch
            if ch > p.blobs_max_behind_change:
                return "wall behind"        # the floor does not continue behind the blob
        # far away the floor's parallax noise matches a small object's parallax: there a blob
        # needs colour evidence too; near, strong parallax alone is enough
        if b.extra["z_app"] < p.blobs_min_appearance and not (
                b.extra["z_par"] >= p.blobs_parallax_only_sigma
                and b.distance_m <= p.blobs_parallax_only_range_m):
            return "parallax only, far"
        # near, parallax is reliable: a blob that colour alone found but that does not rise off
        # the floor is a marking (grout line, plank seam, stain, shadow)
        if (b.distance_m <= p.blobs_flat_parallax_range_m and b.extra["z_par"] < p.blobs_min_near_parallax
                and b.extra["z_app"] >= p.blobs_min_appearance):
            return "flat in parallax"
        return ""


def _split_tall(blobs, obj, strength, hz, min_area):
    """Furniture legs and walls reach above the horizon and, through shadows, touch the objects
    next to them: cut away the image columns they occupy above the horizon and look for objects
    in what is left. Returns (blobs, object mask)."""
    h_full, w_full = obj.shape
    tall = [b for b in blobs if b.bbox[1] <= hz]
    if not tall:
        return blobs, obj
    obj2 = obj.copy()
    for b in tall:
        x0, y0, x1, y1 = b.bbox
        m = np.zeros((h_full, w_full), bool)
        m[y0:y1, x0:x1] = b.mask
        above = m[: int(max(hz, 0)) + 1].any(axis=0)
        cols = cv2.dilate(above.astype(np.uint8)[None, :], np.ones((1, 5), np.uint8))[0] > 0
        obj2[:, cols] &= ~m[:, cols]
        obj2[m & (np.arange(h_full)[:, None] <= hz)] = 0
    keep = [b for b in blobs if b.bbox[1] > hz]
    rest = np.zeros_like(obj2)
    for b in tall:
        x0, y0, x1, y1 = b.bbox
        rest[y0:y1, x0:x1] |= obj2[y0:y1, x0:x1] & b.mask
    return keep + objects.extract_blobs(rest, strength, min_area), obj2
