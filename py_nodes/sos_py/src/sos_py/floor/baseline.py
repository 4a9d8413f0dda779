"""Depth-only baseline: RANSAC floor plane + Euclidean clusters of the points above it.

What a Kinect-only pipeline sees (the near-recognition library does the same in C++/PCL): no
returns past ~4.5 m and noise sigma_z = k z^2, so it cannot find small objects far away.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage

from sos_py.common.camera import PinholeCamera


@dataclass
class DepthCluster:
    bbox: tuple[int, int, int, int]
    mask: np.ndarray          # bbox-sized bool
    ground_xy: np.ndarray     # base frame (m)
    n_points: int
    height_m: float


def ransac_plane(pts: np.ndarray, thresh: float, iters: int, rng: np.random.Generator
                 ) -> tuple[np.ndarray, float] | None:
    """Plane n . p + d = 0 (unit n, pointing up in the frame of ``pts``) with most inliers."""
    if len(pts) < 3:
        return None
    sub = pts if len(pts) <= 6000 else pts[rng.choice(len(pts), 6000, replace=False)]
    best, best_n = None, 0
    for _ in range(iters):
        a, b, c = sub[rng.choice(len(sub), 3, replace=False)]
        n = np.cross(b - a, c - a)
        nn = np.linalg.norm(n)
        if nn < 1e-9:
            continue
        n = n / nn
        d = -float(n @ a)
        k = int((np.abs(sub @ n + d) < thresh).sum())
        if k > best_n:
            best, best_n = (n, d), k
    if best is None:
        return None
    n, d = best
    inl = pts[np.abs(pts @ n + d) < thresh]
    if len(inl) >= 3:   # least-squares refit on the inliers
        c = inl.mean(0)
        _, _, vt = np.linalg.svd(inl - c, full_matrices=False)
        n = vt[2]
        d = -float(n @ c)
    if n[2] < 0:
        n, d = -n, -d
    return n, d


def depth_clusters(depth: np.ndarray, cam: PinholeCamera, T_base_optical: np.ndarray,
                   max_range: float = 4.5, min_height: float = 0.012, noise_k: float = 0.0012,
                   voxel: float = 0.02, min_points: int = 15, max_width: float = 0.6,
                   max_height: float = 0.5, seed: int = 0) -> list[DepthCluster]:
    """Objects standing on the floor from one depth image (metres along z, NaN = no return)."""
    h, w = depth.shape
    rng = np.random.default_rng(seed)
    vv, uu = np.nonzero(np.isfinite(depth) & (depth > 0.1) & (depth < max_range))
    if len(vv) < 100:
        return []
    z = depth[vv, uu].astype(np.float64)
    pts_o = np.stack([(uu - cam.cx) / cam.fx * z, (vv - cam.cy) / cam.fy * z, z], 1)
    pts = pts_o @ T_base_optical[:3, :3].T + T_base_optical[:3, 3]
    # the floor is the dominant roughly horizontal plane near z = 0
    low = pts[:, 2] < 0.15
    plane = ransac_plane(pts[low], 0.015, 120, rng)
    if plane is None:
        return []
    n, d = plane
    height = pts @ n + d
    # above the floor by more than the depth noise at that range (3 sigma, sigma = k z^2)
    above = (height > np.maximum(min_height, 3.0 * noise_k * z * z)) & (height < max_height)
    if above.sum() < min_points:
        return []
    P = pts[above]
    iu, iv = uu[above], vv[above]
    lo = P.min(0)
    idx = np.floor((P - lo) / voxel).astype(int)
    dims = idx.max(0) + 1
    if np.prod(dims) > 40_000_000:
        return []
    occ = np.zeros(dims, bool)
    occ[idx[:, 0], idx[:, 1], idx[:, 2]] = True
    lab, nlab = ndimage.label(occ, structure=np.ones((3, 3, 3), bool))
    pl = lab[idx[:, 0], idx[:, 1], idx[:, 2]]
    out = []
    for k in range(1, nlab + 1):
        sel = pl == k
        if sel.sum() < min_points:
            continue
        c = P[sel]
        ext = c.max(0) - c.min(0)
        if max(ext[0], ext[1]) > max_width:
            continue
        x0, x1 = int(iu[sel].min()), int(iu[sel].max()) + 1
        y0, y1 = int(iv[sel].min()), int(iv[sel].max()) + 1
        m = np.zeros((y1 - y0, x1 - x0), bool)
        m[iv[sel] - y0, iu[sel] - x0] = True
        out.append(DepthCluster((x0, y0, x1, y1), m, np.median(c[:, :2], 0), int(sel.sum()),
                                float(np.max(height[above][sel]))))
    return out
