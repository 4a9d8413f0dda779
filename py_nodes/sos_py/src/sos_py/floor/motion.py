"""KLT tracks and the floor homography: predicted from the camera mount and odometry, refined by RANSAC."""
from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from scipy.optimize import least_squares


def floor_plane_optical(T_base_optical: np.ndarray) -> tuple[np.ndarray, float]:
    """Floor z_base = 0 as n . X = d in the optical frame (n unit, d = camera height > 0)."""
    r3 = T_base_optical[2, :3]
    return -r3, float(T_base_optical[2, 3])


def predicted_homography(K: np.ndarray, T_c2_c1: np.ndarray, n: np.ndarray, d: float) -> np.ndarray:
    """Pixel homography frame 1 -> frame 2 of the plane n . X1 = d (X1 in camera 1)."""
    R, t = T_c2_c1[:3, :3], T_c2_c1[:3, 3]
    H = K @ (R + np.outer(t, n) / d) @ np.linalg.inv(K)
    return H / H[2, 2]


def rotation_homography(K: np.ndarray, T_c2_c1: np.ndarray) -> np.ndarray:
    """The part of the image motion that a pure rotation explains (no parallax)."""
    H = K @ T_c2_c1[:3, :3] @ np.linalg.inv(K)
    return H / H[2, 2]


def apply_h(H: np.ndarray, pts: np.ndarray) -> np.ndarray:
    pts = np.asarray(pts, np.float64).reshape(-1, 2)
    q = np.c_[pts, np.ones(len(pts))] @ H.T
    with np.errstate(divide="ignore", invalid="ignore"):
        return q[:, :2] / q[:, 2:3]


@dataclass
class Tracks:
    p1: np.ndarray    # N x 2 in frame 1
    p2: np.ndarray    # N x 2 in frame 2

    def __len__(self) -> int:
        return len(self.p1)


def klt_tracks(g1: np.ndarray, g2: np.ndarray, mask: np.ndarray | None = None, max_corners: int = 600,
               quality: float = 0.005, min_distance: int = 7, win: int = 15, levels: int = 3,
               H_init: np.ndarray | None = None, fb_max: float = 0.5) -> Tracks:
    """goodFeaturesToTrack in frame 1, pyramidal LK into frame 2, forward-backward checked.

    ``H_init`` (e.g. the odometry-predicted floor homography) seeds LK so large motions converge.
    """
    pts = cv2.goodFeaturesToTrack(g1, max_corners, quality, min_distance, mask=mask, blockSize=5)
    if pts is None or len(pts) == 0:
        return Tracks(np.zeros((0, 2)), np.zeros((0, 2)))
    p1 = pts.reshape(-1, 1, 2).astype(np.float32)
    crit = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 20, 0.01)
    flags = 0
    p2 = None
    if H_init is not None:
        p2 = apply_h(H_init, p1.reshape(-1, 2)).reshape(-1, 1, 2).astype(np.float32)
        if np.isfinite(p2).all():
            flags = cv2.OPTFLOW_USE_INITIAL_FLOW
        else:
            p2 = None
    p2, st, _ = cv2.calcOpticalFlowPyrLK(g1, g2, p1, p2, winSize=(win, win), maxLevel=levels,
                                         criteria=crit, flags=flags)
    pb, stb, _ = cv2.calcOpticalFlowPyrLK(g2, g1, p2, p1.copy(), winSize=(win, win), maxLevel=levels,
                                          criteria=crit, flags=cv2.OPTFLOW_USE_INITIAL_FLOW)
    fb = np.linalg.norm((pb - p1).reshape(-1, 2), axis=1)
    h, w = g1.shape[:2]
    q = p2.reshape(-1, 2)
    ok = (st.ravel() == 1) & (stb.ravel() == 1) & (fb < fb_max) \
        & (q[:, 0] >= 0) & (q[:, 1] >= 0) & (q[:, 0] <= w - 1) & (q[:, 1] <= h - 1)
    return Tracks(p1.reshape(-1, 2)[ok].astype(np.float64), q[ok].astype(np.float64))


def aligned_tracks(g1: np.ndarray, g2: np.ndarray, H0: np.ndarray, mask: np.ndarray | None = None,
                   **kw) -> Tracks:
    """KLT from frame 1 warped by ``H0`` to frame 2, mapped back to frame 1 coordinates.

    LK assumes a translating window; forward motion magnifies the near floor by 20-40 % between
    frames and biases raw tracks by a pixel or more.  After the warp the floor is aligned, so the
    tracks measure only what ``H0`` gets wrong.
    """
    h, w = g2.shape[:2]
    g1w = cv2.warpPerspective(g1, H0, (w, h), flags=cv2.INTER_LINEAR)
    if mask is not None:
        valid = cv2.warpPerspective(np.full_like(g1, 255), H0, (w, h), flags=cv2.INTER_NEAREST)
        mask = cv2.erode(cv2.bitwise_and(mask, valid), np.ones((9, 9), np.uint8))
    tr = klt_tracks(g1w, g2, mask, **kw)
    if len(tr) == 0:
        return tr
    return Tracks(apply_h(np.linalg.inv(H0), tr.p1), tr.p2)


@dataclass
class FloorHomography:
    H: np.ndarray | None
    source: str             # "odometry", "odometry+ransac", "ransac" or "none"
    inliers: int
    median_residual_px: float
    T_c2_c1: np.ndarray | None = None   # camera motion behind H when it was fitted as a planar motion


def estimate_floor_homography(tracks: Tracks, floor_mask_fn, H_pred: np.ndarray | None,
                              ransac_px: float = 1.5, gate_px: float = 4.0, min_tracks: int = 12,
                              planar: tuple | None = None, pred_ok_px: float = 0.3
                              ) -> FloorHomography:
    """Pick the floor homography that the tracks support best.

    ``planar = (K, T_base_optical, (dx, dy, dyaw) initial guess)`` when the camera mount is known:
    the homography is then fitted as a 3-DOF planar robot motion (odometry as the start).  With a
    prediction but no mount, a free RANSAC homography replaces the prediction only when the
    prediction misses the tracks by more than ``pred_ok_px``.  With neither, RANSAC runs on the
    tracks in the likely-floor part of the image (``floor_mask_fn(p1)``).
    """
    n = len(tracks)
    if n == 0:
        return FloorHomography(H_pred, "odometry" if H_pred is not None else "none", 0, float("nan"))
    cand = floor_mask_fn(tracks.p1)

    def med_res(H, sel):
        r = np.linalg.norm(apply_h(H, tracks.p1[sel]) - tracks.p2[sel], axis=1)
        return float(np.median(r)) if len(r) else float("inf"), r

    if H_pred is not None:
        _, r = med_res(H_pred, np.ones(n, bool))
        sel = cand & (r < gate_px)
        m_pred, _ = med_res(H_pred, sel)
        best = FloorHomography(H_pred, "odometry", int(sel.sum()), m_pred)
        if planar is not None and cand.sum() >= min_tracks:
            # odometry drifts and slips: refit the three planar DOF, starting from it
            K, T_bo, q0 = planar
            q, _ = fit_planar_motion(tracks, cand, K, T_bo, q0)
            nrm, dd = floor_plane_optical(T_bo)
            H = predicted_homography(K, planar_motion_T(q[0], q[1], q[2], T_bo), nrm, dd)
            _, r2 = med_res(H, np.ones(n, bool))
            sel2 = cand & (r2 < gate_px)
            m_fit, _ = med_res(H, sel2)
            if sel2.sum() >= min_tracks and (sel2.sum() > sel.sum() or m_fit < m_pred):
                best = FloorHomography(H, "odometry+fit", int(sel2.sum()), m_fit,
                                       planar_motion_T(q[0], q[1], q[2], T_bo))
        elif sel.sum() >= min_tracks and m_pred > pred_ok_px:
            H, inl = cv2.findHomography(tracks.p1[sel], tracks.p2[sel], cv2.RANSAC, ransac_px)
            if H is not None:
                m_fit, _ = med_res(H, sel)
                if m_fit < 0.7 * m_pred:
                    best = FloorHomography(H / H[2, 2], "odometry+ransac", int(inl.sum()), m_fit)
        return best
    if planar is not None:
        K, T_bo, q0 = planar
        if cand.sum() < min_tracks:
            return FloorHomography(None, "none", int(cand.sum()), float("nan"))
        q, _ = fit_planar_motion(tracks, cand, K, T_bo, q0)
        nrm, dd = floor_plane_optical(T_bo)
        H = predicted_homography(K, planar_motion_T(q[0], q[1], q[2], T_bo), nrm, dd)
        _, r2 = med_res(H, np.ones(n, bool))
        sel2 = cand & (r2 < ransac_px)
        if sel2.sum() < min_tracks:
            return FloorHomography(None, "none", int(sel2.sum()), float("nan"))
        return FloorHomography(H, "tracks+mount", int(sel2.sum()), med_res(H, sel2)[0],
                               planar_motion_T(q[0], q[1], q[2], T_bo))
    sel = cand
    if sel.sum() < min_tracks:
        return FloorHomography(None, "none", int(sel.sum()), float("nan"))
    H, inl = cv2.findHomography(tracks.p1[sel], tracks.p2[sel], cv2.RANSAC, ransac_px, maxIters=2000)
    if H is None or inl.sum() < min_tracks:
        return FloorHomography(None, "none", 0 if inl is None else int(inl.sum()), float("nan"))
    # refit on all inliers in the whole image: extends the fit towards the far floor
    _, r = med_res(H, np.ones(n, bool))
    allin = r < ransac_px
    if allin.sum() >= min_tracks:
        H2, _ = cv2.findHomography(tracks.p1[allin], tracks.p2[allin], 0)
        if H2 is not None:
            H = H2
    m, _ = med_res(H, allin)
    return FloorHomography(H / H[2, 2], "ransac", int(allin.sum()), m)


def planar_motion_T(dx: float, dy: float, dyaw: float, T_base_optical: np.ndarray) -> np.ndarray:
    """T_c2_c1 for a base that moved (dx, dy) and turned dyaw in its own frame 1, camera rigidly mounted."""
    c, s_ = np.cos(dyaw), np.sin(dyaw)
    T_b1_b2 = np.eye(4)
    T_b1_b2[:2, :2] = [[c, -s_], [s_, c]]
    T_b1_b2[:2, 3] = [dx, dy]
    return np.linalg.inv(T_base_optical) @ np.linalg.inv(T_b1_b2) @ T_base_optical


def planar_motion_from_T(T_c2_c1: np.ndarray, T_base_optical: np.ndarray) -> np.ndarray:
    """(dx, dy, dyaw) of the base for a camera motion (inverse of planar_motion_T, ignoring roll/pitch)."""
    T_b1_b2 = np.linalg.inv(T_base_optical @ T_c2_c1 @ np.linalg.inv(T_base_optical))
    return np.array([T_b1_b2[0, 3], T_b1_b2[1, 3], np.arctan2(T_b1_b2[1, 0], T_b1_b2[0, 0])])


def fit_planar_motion(tracks: Tracks, sel: np.ndarray, K: np.ndarray, T_base_optical: np.ndarray,
                      init: np.ndarray, scale_px: float = 0.5) -> tuple[np.ndarray, np.ndarray]:
    """Robust 3-DOF fit (dx, dy, dyaw) of the floor homography to the floor tracks.

    A robot on a flat floor has three degrees of freedom between frames, so with the camera mount
    known the floor homography has three parameters, not eight: far fewer ways to bend the far
    floor to fit a few bad tracks than a free RANSAC homography.  Returns (params, residuals).
    """
    n, d = floor_plane_optical(T_base_optical)
    p1, p2 = tracks.p1[sel], tracks.p2[sel]

    def f(q):
        H = predicted_homography(K, planar_motion_T(q[0], q[1], q[2], T_base_optical), n, d)
        return (apply_h(H, p1) - p2).ravel()

    r = least_squares(f, np.asarray(init, float), loss="soft_l1", f_scale=scale_px, x_scale=[0.05, 0.05, 0.01],
                      max_nfev=60)
    res = np.linalg.norm(r.fun.reshape(-1, 2), axis=1)
    return r.x, res

