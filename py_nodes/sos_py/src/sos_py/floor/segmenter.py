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

from sos_py.common.camera import PinholeCamera

from . import motion, mrf, objects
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


def appearance_novelty(mean_lab: np.ndarray, row: np.ndarray, floorish: np.ndarray, per_band: int,
                       min_spread: float, model_rows: np.ndarray | None = None):
    """How far each superpixel's mean colour is from the floor's in the same image rows (noise units).

    A 5 cm object at 5 m moves less than half a pixel against the floor between frames, below the
    tracking noise there, but it usually differs in colour from the floor around it: the floor
    colour is modelled per band of rows (its look changes with distance) by the median and MAD of
    the superpixels the homography error calls floor.
    """
    n = len(mean_lab)
    out = np.zeros(n)
    idx = np.nonzero(floorish)[0]
    if len(idx) < 8:
        return (out, None) if model_rows is not None else out
    order = idx[np.argsort(row[idx])]
    nb = max(1, len(order) // max(per_band, 1))
    centres, meds, spreads = [], [], []
    chunks = np.array_split(order, nb)
    for k, chunk in enumerate(chunks):
        c = mean_lab[chunk]
        # the floor's mean colour hardly changes with distance, but the bands near the horizon
        # also hold wall bottoms: take the colour from this band and all nearer (lower) ones,
        # and the spread from a low quantile of this band's deviations (robust to the wall)
        near = np.concatenate(chunks[k:])
        med = np.median(mean_lab[near], axis=0)
        centres.append(float(np.median(row[chunk])))
        meds.append(med)
        spreads.append(np.maximum(2.2 * np.quantile(np.abs(c - med), 0.35, axis=0), min_spread))
    centres = np.array(centres)
    meds, spreads = np.array(meds), np.array(spreads)
    m = np.stack([np.interp(row, centres, meds[:, k]) for k in range(3)], 1)
    sp = np.stack([np.interp(row, centres, spreads[:, k]) for k in range(3)], 1)
    z = np.sqrt(np.sum(((mean_lab - m) / sp) ** 2, axis=1) / 3.0)
    if model_rows is None:
        return z
    # the floor colour model per image row (for pixel-level use): (rows x 3 median, rows x 3 spread)
    mr = np.stack([np.interp(model_rows, centres, meds[:, k]) for k in range(3)], 1)
    sr = np.stack([np.interp(model_rows, centres, spreads[:, k]) for k in range(3)], 1)
    return z, (mr, sr)


def _to_world(det: FloorDetection, T_world_base: np.ndarray | None) -> None:
    """The detection's ground position and covariance in the world (odom) frame, when known."""
    if T_world_base is not None and det.ground_xy is not None:
        R = T_world_base[:2, :2]
        det.world_xy = R @ det.ground_xy + T_world_base[:2, 3]
        det.world_cov = R @ det.ground_cov @ R.T


class FloorSegmenter:
    """ROS-free core used by the node, ``./sos segment`` and the benchmark."""

    def __init__(self, params: FloorParams | None = None, camera: PinholeCamera | None = None):
        self.p = params or FloorParams()
        self.camera = camera or PinholeCamera()
        # per-call scratch for the blob tests (floor colour per row, Lab of frame 2)
        self._floor_model = None
        self._lab_full = None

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
        p, cam = self.p, self.camera
        diag = check_frames(rgb1, rgb2)
        if diag:
            return SegmentationResult([], diag, (time.thread_time() - t0) * 1e3)
        h_full, w_full = rgb2.shape[:2]
        if (w_full, h_full) != (cam.width, cam.height):
            # the intrinsics are for another resolution: scale them with the image
            f = w_full / cam.width
            cam = PinholeCamera(w_full, h_full, cam.fx * f, cam.fy * f, (cam.cx + .5) * f - .5,
                                (cam.cy + .5) * f - .5)
        s = float(p.superpixels_scale)
        if s != 1.0:
            im1 = cv2.resize(rgb1, None, fx=s, fy=s, interpolation=cv2.INTER_AREA)
            im2 = cv2.resize(rgb2, None, fx=s, fy=s, interpolation=cv2.INTER_AREA)
        else:
            im1, im2 = rgb1, rgb2
        pcam = cam.scaled(s) if s != 1.0 else cam
        S = np.diag([s, s, 1.0])
        S_inv = np.diag([1 / s, 1 / s, 1.0])
        g1, g2 = _grey(im1), _grey(im2)
        hh, ww = g2.shape
        timings = {}

        # which rows can hold floor
        roi_top = 0
        if T_base_optical is not None:
            hz = objects.horizon_row(pcam, T_base_optical)
            roi_top = int(np.clip(np.floor(hz) - p.superpixels_horizon_margin_px * s, 0, hh - 8))
        fallback_top = int(hh * (1.0 - p.tracks_fallback_floor_fraction))

        def floor_candidates(pts):
            top = roi_top + 2 if T_base_optical is not None else fallback_top
            return pts[:, 1] >= top

        # floor homography
        t = time.thread_time()
        H_pred = None
        baseline = None
        if T_c2_c1 is not None and T_base_optical is not None:
            n, d = motion.floor_plane_optical(T_base_optical)
            H_pred = motion.predicted_homography(pcam.K, T_c2_c1, n, d)
            baseline = float(np.linalg.norm(T_c2_c1[:3, 3]))
        mask = np.zeros_like(g1)
        mask[roi_top if T_base_optical is not None else fallback_top:] = 255
        klt = dict(max_corners=p.tracks_max_corners, quality=p.tracks_quality,
                   min_distance=max(2, int(round(p.tracks_min_distance_px * s))),
                   win=p.tracks_window_px, levels=p.tracks_levels)
        if H_pred is not None:
            tr = motion.aligned_tracks(g1, g2, H_pred, mask, **klt)
        else:
            tr = motion.klt_tracks(g1, g2, mask, **klt)
        timings["tracks_ms"] = (time.thread_time() - t) * 1e3
        res = SegmentationResult([], "", 0.0, timings, n_tracks=len(tr), scale=s,
                                 roi_top=int(round(roi_top / s)))

        def done(diagnostic=""):
            res.diagnostic = diagnostic
            res.ms = (time.thread_time() - t0) * 1e3
            return res

        if len(tr) < p.tracks_min_tracks:
            return done(f"too few tracks on the floor ({len(tr)} < {p.tracks_min_tracks}): "
                        "texture-less floor or blurred frames")
        # tracks bunched on a few objects do not pin down a floor plane
        cells = len({(int(u * 8 / ww), int(v * 6 / hh)) for u, v in tr.p1})
        if cells < p.tracks_min_cells:
            return done(f"tracks cover only {cells} of 48 image cells (< {p.tracks_min_cells}): "
                        "texture-less floor")
        flow = np.linalg.norm(tr.p2 - tr.p1, axis=1)
        if baseline is not None:
            if baseline < p.tracks_min_baseline_m:
                return done(f"no motion: camera moved {baseline * 100:.1f} cm "
                            f"(< {p.tracks_min_baseline_m * 100:.0f} cm), no parallax to measure")
        elif np.median(flow) < p.tracks_min_motion_px * s:
            return done(f"no motion: median track displacement {np.median(flow) / s:.2f} px")
        t = time.thread_time()
        planar = None
        if T_base_optical is not None:
            q0 = (motion.planar_motion_from_T(T_c2_c1, T_base_optical) if T_c2_c1 is not None
                  else np.zeros(3))
            planar = (pcam.K, T_base_optical, q0)
        fh = motion.estimate_floor_homography(tr, floor_candidates, H_pred, p.tracks_ransac_px * s,
                                              p.tracks_gate_px * s, p.tracks_min_tracks, planar,
                                              p.tracks_prediction_ok_px * s)
        if H_pred is None and fh.H is not None:
            # second pass: re-track on frame 1 aligned by the first estimate (see aligned_tracks)
            tr2 = motion.aligned_tracks(g1, g2, fh.H, mask, **klt)
            if len(tr2) >= p.tracks_min_tracks:
                if fh.T_c2_c1 is not None:
                    planar = (pcam.K, T_base_optical,
                              motion.planar_motion_from_T(fh.T_c2_c1, T_base_optical))
                fh2 = motion.estimate_floor_homography(tr2, floor_candidates, None,
                                                       p.tracks_ransac_px * s, p.tracks_gate_px * s,
                                                       p.tracks_min_tracks, planar,
                                                       p.tracks_prediction_ok_px * s)
                if fh2.H is not None:
                    fh, tr = fh2, tr2
                    res.n_tracks = len(tr)
        if fh.T_c2_c1 is not None:
            T_c2_c1 = fh.T_c2_c1
        timings["homography_ms"] = (time.thread_time() - t) * 1e3
        res.H_source = fh.source
        if fh.H is None:
            return done(f"no floor homography: {fh.inliers} tracks agree on a floor plane")
        H = fh.H
        res.H = S_inv @ H @ S

        # consolidated error per superpixel
        t = time.thread_time()
        sub = im2[roi_top:]
        rs_near = max(3, int(round(p.superpixels_region_size * s)))
        split = 0
        if T_base_optical is not None and p.superpixels_far_region_size > 0:
            # a 5 cm object 5 m away is ~5 px: smaller superpixels in the far band, where objects
            # are small, and larger ones near, where they are big (SLIC costs the same either way)
            n_, d_ = motion.floor_plane_optical(T_base_optical)
            pf = np.linalg.inv(T_base_optical) @ [p.superpixels_far_range_m + T_base_optical[0, 3],
                                                 0.0, 0.0, 1.0]
            if pf[2] > 0:
                split = int(np.clip(pcam.cy + pcam.fy * pf[1] / pf[2] - roi_top, 0, hh - roi_top))
        if 8 <= split < hh - roi_top - 8:
            rs_far = max(3, int(round(p.superpixels_far_region_size * s)))
            lab_far = superpixels(sub[:split], p.superpixels_method, rs_far, p.superpixels_iterations,
                                  p.superpixels_ruler)
            lab_near = superpixels(sub[split:], p.superpixels_method, rs_near, p.superpixels_iterations,
                                   p.superpixels_ruler)
            labels_roi = np.vstack([lab_far, lab_near + lab_far.max() + 1])
        else:
            labels_roi = superpixels(sub, p.superpixels_method, rs_near, p.superpixels_iterations,
                                     p.superpixels_ruler)
        labels = np.full((hh, ww), -1, np.int32)
        labels[roi_top:] = labels_roi
        nsp = int(labels_roi.max()) + 1
        timings["superpixels_ms"] = (time.thread_time() - t) * 1e3
        t = time.thread_time()
        # warp with the ROI offset folded in so only the processed rows are computed
        Tr = np.array([[1, 0, 0], [0, 1, -roi_top], [0, 0, 1]], float)
        Hroi = Tr @ H
        g1f = g1.astype(np.float32)
        g1w = cv2.warpPerspective(g1f, Hroi, (ww, hh - roi_top), flags=cv2.INTER_LINEAR,
                                  borderMode=cv2.BORDER_CONSTANT, borderValue=-1.0)
        ones = np.ones_like(g1f)
        valid = cv2.warpPerspective(ones, Hroi, (ww, hh - roi_top), flags=cv2.INTER_NEAREST,
                                    borderMode=cv2.BORDER_CONSTANT, borderValue=0) > 0.5
        valid = cv2.erode(valid.astype(np.uint8), np.ones((5, 5), np.uint8)) > 0
        xi_p, tex = mrf.dense_residual(g2[roi_top:].astype(np.float32), g1w, valid, labels_roi, nsp,
                                       p.residual_blur_sigma_px, p.residual_grad_floor)
        if p.residual_mode == "grid":
            xi_d, n_grid = mrf.grid_residual(g2[roi_top:].astype(np.float32), g1w, valid, labels_roi, nsp,
                                             max(2, int(round(p.residual_grid_step_px * s))),
                                             p.residual_grid_window_px, 2, p.residual_grid_min_eig,
                                             p.residual_quantile)
            tex = np.where(n_grid > 0, tex, 0.0)
        else:
            xi_d = xi_p
        r_tr = np.linalg.norm(motion.apply_h(H, tr.p1) - tr.p2, axis=1)
        p2_roi = tr.p2 - [0, roi_top]
        inroi = p2_roi[:, 1] >= 0
        xi_t, n_t = mrf.track_residual(labels_roi, nsp, p2_roi[inroi], r_tr[inroi])
        # tracks are sparse but exact; blend them in proportion to their count
        wt = p.residual_track_weight * n_t
        xi = np.where(np.isfinite(xi_t), (np.nan_to_num(xi_d) + wt * np.nan_to_num(xi_t)) / (1 + wt), xi_d)
        xi = xi / s                               # in full-resolution pixels
        weight = np.clip(tex / max(p.residual_min_texture, 1e-9), 0.0, 1.0)
        weight[~np.isfinite(xi)] = 0.0
        good = np.isfinite(xi) & (weight > 0.5)
        # noise level from the superpixels themselves (most of them are floor)
        sigma = max(p.mrf_sigma_min_px, 1.4826 * float(np.median(xi[good])) if good.any() else 0.0)
        # apparent height: an object of height h shifts by about flow_t * h / (H - h) against the
        # floor, flow_t being the translational floor flow; near the image bottom the floor flow is
        # large, so a residual there that is many sigma but a few mm high is resampling noise
        cnt = np.maximum(np.bincount(labels_roi.ravel(), minlength=nsp), 1)
        vv, uu = np.mgrid[roi_top:hh, 0:ww]
        cu = np.bincount(labels_roi.ravel(), weights=uu.ravel(), minlength=nsp) / cnt
        cv = np.bincount(labels_roi.ravel(), weights=vv.ravel(), minlength=nsp) / cnt
        cen = np.stack([cu, cv], 1)
        H_rot = motion.rotation_homography(pcam.K, T_c2_c1) if T_c2_c1 is not None else np.eye(3)
        flow_t = np.linalg.norm(motion.apply_h(H, cen) - motion.apply_h(H_rot, cen), axis=1) / s
        cam_h = float(T_base_optical[2, 3]) if T_base_optical is not None else p.residual_nominal_height_m
        h_app = cam_h * xi / (flow_t + xi + 1e-9)
        sig_i = banded_sigma(xi, cv, good, p.mrf_sigma_min_px, p.mrf_band_superpixels)
        z = np.nan_to_num(xi / sig_i, nan=0.0)
        z_eff = np.minimum(z, p.mrf_tau * h_app / max(p.residual_min_height_m, 1e-6))
        z_eff = np.nan_to_num(z_eff, nan=0.0)
        z_par = z_eff.copy()
        z_app = np.zeros(nsp)
        floor_model = None
        if p.appearance_weight > 0:
            lab_img = cv2.cvtColor(sub, cv2.COLOR_RGB2Lab).reshape(-1, 3).astype(np.float64)
            mean_lab = np.stack([np.bincount(labels_roi.ravel(), weights=lab_img[:, c], minlength=nsp)
                                 for c in range(3)], 1) / cnt[:, None]
            floorish = z_eff < 0.5 * p.mrf_tau
            z_app, floor_model = appearance_novelty(mean_lab, cv, floorish, p.mrf_band_superpixels,
                                                    p.appearance_min_spread, np.arange(hh))
            res.z_app = z_app
            z_eff = np.maximum(z_eff, p.appearance_weight * z_app * p.mrf_tau / p.appearance_tau)
        res.h_app = h_app
        res.zeff = z_eff
        timings["residual_ms"] = (time.thread_time() - t) * 1e3
        t = time.thread_time()
        pairs, boundary = adjacency(labels_roi)
        x = mrf.graph_cut(z_eff, weight, pairs, boundary, 1.0, p.mrf_tau, p.mrf_lambda, p.mrf_contrast)
        timings["graphcut_ms"] = (time.thread_time() - t) * 1e3
        res.labels, res.sp_object, res.xi, res.sigma = labels, x, xi, sigma

        # blobs at full resolution
        t = time.thread_time()
        obj_small = np.zeros((hh, ww), np.uint8)
        obj_small[roi_top:] = x[labels_roi]
        z = np.nan_to_num(z_eff, nan=0.0).astype(np.float32)
        str_small = np.zeros((hh, ww), np.float32)
        str_small[roi_top:] = z[labels_roi]
        if s != 1.0:
            obj = cv2.resize(obj_small, (w_full, h_full), interpolation=cv2.INTER_NEAREST)
            strength = cv2.resize(str_small, (w_full, h_full), interpolation=cv2.INTER_NEAREST)
        else:
            obj, strength = obj_small, str_small
        res.object_mask = obj.astype(bool)
        floor_px = max(1, (hh - roi_top) * ww)
        frac = float(x[labels_roi].sum()) / floor_px
        if frac > p.blobs_max_nonfloor_fraction:
            res.timings["blobs_ms"] = (time.thread_time() - t) * 1e3
            return done(f"{frac:.0%} of the floor region disagrees with the floor homography "
                        f"(> {p.blobs_max_nonfloor_fraction:.0%}): the floor is not a plane here or "
                        "the motion estimate is wrong")
        if p.blobs_close_px > 0:
            # a far object's top and bottom can fall in superpixels a row or two apart: one blob
            k = np.ones((2 * p.blobs_close_px + 1, 1), np.uint8)
            obj = cv2.morphologyEx(obj, cv2.MORPH_CLOSE, k)
            res.object_mask = obj.astype(bool)
        blobs = objects.extract_blobs(obj, strength, p.blobs_min_area_px)
        if T_base_optical is not None:
            # furniture legs and walls reach above the horizon and, through shadows, touch the
            # objects next to them: cut away the image columns they occupy above the horizon and
            # look for objects in what is left
            hz = objects.horizon_row(cam, T_base_optical)
            tall = [b for b in blobs if b.bbox[1] <= hz]
            if tall and p.blobs_split_tall:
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
                blobs = keep + [b for b in objects.extract_blobs(rest, strength, p.blobs_min_area_px)]
                obj = obj2
                res.object_mask = obj.astype(bool)
        lab_full = labels if s == 1.0 else cv2.resize(labels, (w_full, h_full),
                                                      interpolation=cv2.INTER_NEAREST)
        self._floor_model = None
        if floor_model is not None and p.blobs_refine_novelty > 0:
            mr, sr = floor_model
            if s != 1.0:        # model rows are at processing resolution
                rows = np.clip(((np.arange(h_full) + 0.5) * s - 0.5).round().astype(int), 0, hh - 1)
                mr, sr = mr[rows], sr[rows]
            self._floor_model = (mr, sr)
            self._lab_full = cv2.cvtColor(rgb2, cv2.COLOR_RGB2Lab)
        kept = []
        hz_full = objects.horizon_row(cam, T_base_optical) if T_base_optical is not None else None
        for b in blobs:
            why = self._reject(b, lab_full, z_app, z_par, hz_full, cam, T_base_optical)
            if why:
                b.extra["rejected"] = why
                res.rejected.append(b)
                continue
            if T_base_optical is not None:
                if depth2 is not None and depth2.shape[:2] == (h_full, w_full):
                    objects.localize_depth(b, cam, T_base_optical, depth2, p.localization_depth_max_m,
                                           p.localization_depth_min_points,
                                           p.localization_depth_check_sigma)
                    # only near: farther, the Kinect's noise (k z^2) exceeds a 2 cm object's height
                    if (p.blobs_reject_flat_in_depth and b.distance_m is not None
                            and b.distance_m <= p.blobs_flat_check_range_m
                            and b.n_depth_points >= 4 * p.localization_depth_min_points
                            and b.extra.get("depth_above_floor", 0) < p.localization_depth_min_points):
                        b.extra["rejected"] = "flat in depth"     # floor texture, shadow or stain
                        res.rejected.append(b)
                        continue
                _to_world(b, T_world_base2)
            kept.append(b)
        if len(kept) > p.blobs_max_count:
            res.timings["blobs_ms"] = (time.thread_time() - t) * 1e3
            return done(f"{len(kept)} blobs (> {p.blobs_max_count}): the residual is noise, not objects")
        # after the count: too many parallax blobs says the homography is off, not the depth
        if (p.depth_objects_enabled and T_base_optical is not None and depth2 is not None
                and depth2.shape[:2] == (h_full, w_full)):
            kept += self._depth_objects(kept, depth2, cam, T_base_optical, T_world_base2)
        res.objects = kept
        res.timings["blobs_ms"] = (time.thread_time() - t) * 1e3
        return done("")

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
        if self._floor_model is not None:
            objects.refine_by_colour(b, self._lab_full, self._floor_model, p.blobs_refine_novelty)
        objects.localize_pinhole(b, cam, T_base_optical, p.localization_pixel_sigma_px,
                                 p.localization_tilt_sigma_deg)
        if b.distance_m is None or b.distance_m > p.blobs_max_range_m:
            return "out of range"       # no floor contact in range: a wall bottom or beyond the room
        if b.size_m is not None and b.size_m[0] > p.blobs_max_width_m:
            return "too wide"
        if b.size_m is not None and b.size_m[2] > p.blobs_max_height_m:
            return "too tall"           # furniture legs, door frames
        if p.blobs_min_floor_behind > 0 and p.appearance_weight > 0:
            fb = objects.floor_behind_fraction(b, lab_full, z_app, p.blobs_min_appearance)
            b.extra["floor_behind"] = fb
            if fb < p.blobs_min_floor_behind:
                return "no floor behind"    # wall baseboard, cabinet plinth
        # walls and furniture stand at the far end of the view; nearer, plank seams and tile
        # edges also change the floor's colour from front to back
        if (self._floor_model is not None and p.blobs_max_behind_change > 0
                and b.distance_m >= p.blobs_behind_check_range_m):
            ch = objects.behind_vs_front_change(b, self._lab_full, self._floor_model)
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
