"""Depth-only baseline: RANSAC floor plane + Euclidean clusters of the points above it.

What a Kinect-only pipeline sees: no returns past ~4.5 m and noise sigma_z = k z^2, so it cannot
find small objects far away.  The baseline is the near-recognition library's own segmentation
(C++/PCL, tool ``sos_clusters``): the organised cloud goes to it as a PCD and its clusters come
back as point indices (``--indices``), which are pixels.  ``depth_clusters`` is a Python
re-implementation kept only as the fallback when the tool is not built.
"""
from __future__ import annotations

import functools
import resource
import subprocess
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy import ndimage

from sos_py.common.camera import PinholeCamera
from sos_py.near.pcd import write_pcd
from sos_py.near.tools import ToolError, run_tool, tool_path

CPP_TOOL = "sos_clusters"
CPP_METHOD = "sos_clusters (C++/PCL near library)"
# The library's defaults are for near recognition (< 2 m).  Out to the Kinect's 4.5 m they lose
# everything past ~3.3 m: the lowest point of an object must be within 4 cm of the plane, but only
# points above the noise band 3 k r^2 (4 cm at 3.3 m) are kept.  Outlier removal (20 neighbours)
# and 40 points per cluster also delete small far objects.  Measured on 16 simulated frames
# (seeds 1-4): 2-4 m recall 0.53 -> 0.93 for 5-10 cm objects, FP/frame 0.19 -> 0.50.
FAR_ARGS = ("--max-base-gap", "0.10", "--sor-k", "0", "--min-points", "15", "--tolerance", "0.03")
PY_METHOD = "Python fallback (sos_clusters not usable)"


@dataclass
class DepthCluster:
    bbox: tuple[int, int, int, int]
    mask: np.ndarray              # bbox-sized bool
    ground_xy: np.ndarray | None  # base frame (m); None without a camera mount
    n_points: int
    height_m: float
    centroid: np.ndarray | None = None  # optical frame (m), from the C++ tool


@functools.lru_cache(maxsize=4)
def _probe(path: str) -> str | None:
    proc = subprocess.run([path, "--help"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    missing = [o for o in ("--indices",) + FAR_ARGS[::2] if o not in proc.stderr]
    if missing:
        return f"{path} predates its option {missing[0]}; rebuild it (./sos setup)"
    return None


def cpp_status() -> str | None:
    """None when the C++ tool can serve the baseline, else why not (one sentence)."""
    try:
        path = tool_path(CPP_TOOL)
    except ToolError as e:
        return str(e)
    return _probe(str(path))


def organised_clusters(xyz: np.ndarray, rgb: np.ndarray, up: np.ndarray | None = None,
                       max_tilt_deg: float | None = None, extra_args: tuple = ()
                       ) -> tuple[list[DepthCluster], dict]:
    """Plane + clusters of an organised cloud (HxWx3, optical frame, NaN = no point) by the C++
    tool; each cluster's points are mapped back to the pixels they came from.

    ``up`` is the expected floor normal in the optical frame (the tool's default is -y within
    45 deg, a camera held upright).  Returns the clusters (ground_xy None) and the tool's JSON
    without the index lists.  Raises ToolError when the tool is missing or fails.
    """
    h, w = xyz.shape[:2]
    valid = np.isfinite(xyz).all(-1)
    flat = np.flatnonzero(valid)      # the PCD holds the valid pixels in row-major order
    args: list = ["--indices"]
    if up is not None:
        args += ["--up", ",".join(f"{v:.6f}" for v in up)]
    if max_tilt_deg is not None:
        args += ["--max-tilt", f"{max_tilt_deg:g}"]
    args += list(extra_args)
    with tempfile.TemporaryDirectory(prefix="sos_baseline_") as tmp:
        pcd = Path(tmp) / "frame.pcd"
        write_pcd(pcd, xyz[valid], rgb.reshape(h, w, -1)[valid][:, :3])
        result = run_tool(CPP_TOOL, [pcd] + args, json_out=Path(tmp) / "clusters.json")
    out = []
    for c in result["clusters"]:
        idx = np.asarray(c.pop("indices"), dtype=np.int64)
        if len(idx) == 0:
            continue
        vv, uu = np.divmod(flat[idx], w)
        x0, x1, y0, y1 = int(uu.min()), int(uu.max()) + 1, int(vv.min()), int(vv.max()) + 1
        m = np.zeros((y1 - y0, x1 - x0), bool)
        m[vv - y0, uu - x0] = True
        out.append(DepthCluster((x0, y0, x1, y1), m, None, int(len(idx)), float(c["height"]),
                                np.asarray(c["centroid"], float)))
    return out, result


def depth_to_cloud(depth: np.ndarray, cam: PinholeCamera, max_range: float) -> np.ndarray:
    """Organised optical-frame cloud of a depth image (NaN beyond ``max_range`` or no return)."""
    h, w = depth.shape
    z = np.where(np.isfinite(depth) & (depth > 0.1) & (depth < max_range), depth, np.nan)
    uu, vv = np.meshgrid(np.arange(w), np.arange(h))
    return np.stack([(uu - cam.cx) / cam.fx * z, (vv - cam.cy) / cam.fy * z, z], -1).astype(np.float32)


def cpp_depth_clusters(depth: np.ndarray, rgb: np.ndarray, cam: PinholeCamera,
                       T_base_optical: np.ndarray, max_range: float = 4.5,
                       max_tilt_deg: float = 10.0, extra_args: tuple = FAR_ARGS
                       ) -> list[DepthCluster]:
    """The baseline by the C++ library: the floor plane is searched within ``max_tilt_deg`` of the
    base's up axis (the robot stands on the floor), positions are cluster centroids in base."""
    R, t = T_base_optical[:3, :3], T_base_optical[:3, 3]
    up = R.T @ np.array([0.0, 0.0, 1.0])
    cl, _ = organised_clusters(depth_to_cloud(depth, cam, max_range), rgb, up, max_tilt_deg,
                               extra_args)
    for c in cl:
        c.ground_xy = (R @ c.centroid + t)[:2]
    return cl


def run_depth_baseline(depth: np.ndarray, rgb: np.ndarray, cam: PinholeCamera,
                       T_base_optical: np.ndarray, impl: str = "auto"
                       ) -> tuple[list[DepthCluster], str, float]:
    """(clusters, method, CPU ms).  ``impl``: "cpp", "python", or "auto" (C++ when usable).

    The CPU time is this thread's (cloud, PCD file, masks) plus the tool process's, start-up
    included, so it is comparable with the Python fallback's thread time."""
    if impl == "auto":
        impl = "cpp" if cpp_status() is None else "python"
    if impl == "python":
        t = time.thread_time()
        cl = depth_clusters(depth, cam, T_base_optical)
        return cl, PY_METHOD, (time.thread_time() - t) * 1e3
    t = time.thread_time()
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cl = cpp_depth_clusters(depth, rgb, cam, T_base_optical)
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    child = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    return cl, CPP_METHOD, ((time.thread_time() - t) + child) * 1e3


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
    """Objects standing on the floor from one depth image (metres along z, NaN = no return).

    The Python fallback of the baseline (voxel connectivity instead of PCL's clustering)."""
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
