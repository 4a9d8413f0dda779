"""``./sos sim kinect-stats``: the statistics of real Kinect frames that the realistic camera's
parameters come from, measured the same way on simulated frames to compare.

    ./sos sim kinect-stats ../shared/data/pcl/milk_cartoon_all_small_clorox.pcd [--json OUT]
    ./sos sim kinect-stats --sim-seeds 1,2 --floor carpet [--camera realistic|ideal] [--json OUT]

From one organised RGB-D frame (a PCD with x y z rgb, or a simulated frame):
- RGB noise: per channel and grey-level bin, the 10th percentile over 8x8 blocks of the
  residual standard deviation after a fitted plane (the flattest blocks are mostly noise);
- depth on the floor (a plane fitted to the lower half): the residual's spread in 16 px
  patches with their own plane (``local``) and around the whole plane (``global``, with the
  fixed-pattern error), its correlation along rows and columns, and the depth step between
  the populated depth values per range bin (the disparity quantisation, c in step = c z^2);
- holes: the border without depth, hole runs along rows with a far side left of a near side
  (projector shadow) or right of it (the IR camera's offset), as baselines b = width /
  (f (1/z_near - 1/z_far)), and the hole fraction per grey-level bin away from the border.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import cv2
import numpy as np

from .camera_model import add_camera_argument, camera_choice


def block_noise(rgb: np.ndarray, block: int = 8, pct: float = 10.0, bins: int = 8) -> dict:
    """Per channel: {grey-level bin centre: pct-th percentile of 8x8 blocks' residual std}."""
    H, W = rgb.shape[:2]
    hb, wb = H // block, W // block
    yy, xx = np.mgrid[0:block, 0:block]
    A = np.stack([np.ones(block * block), xx.ravel(), yy.ravel()], 1)
    P = np.eye(block * block) - A @ np.linalg.pinv(A)
    out = {}
    for c, name in enumerate("RGB"):
        a = rgb[:hb * block, :wb * block, c].astype(np.float64)
        a = a.reshape(hb, block, wb, block).transpose(0, 2, 1, 3).reshape(hb, wb, -1)
        sd = (a @ P.T).std(-1) * np.sqrt(block * block / (block * block - 3.0))
        m = a.mean(-1)
        ok = (a.min(-1) > 2) & (a.max(-1) < 253)          # no clipped pixels
        per = {}
        for k in range(bins):
            lo, hi = 256 * k / bins, 256 * (k + 1) / bins
            sel = ok & (m >= lo) & (m < hi)
            if sel.sum() >= 20:
                per[int((lo + hi) / 2)] = round(float(np.percentile(sd[sel], pct)), 2)
        out[name] = per
    return out


def fit_floor(xyz: np.ndarray, iters: int = 6) -> tuple[np.ndarray, float] | None:
    """Plane n.p + d = 0 of the lower half's points, refitted on its 2 % inliers."""
    H = xyz.shape[0]
    pts = xyz[H // 2:].reshape(-1, 3)
    pts = pts[np.isfinite(pts).all(1)]
    if len(pts) < 500:
        return None
    keep = pts
    for _ in range(iters):
        c = keep.mean(0)
        n = np.linalg.svd(keep - c, full_matrices=False)[2][2]
        d = -float(n @ c)
        r = np.abs(pts @ n + d)
        keep = pts[r < max(0.02, float(np.percentile(r, 60)))]
    return n, d


def _patch_sigma(z: np.ndarray, floor: np.ndarray, P: int = 16) -> dict:
    """Median over P x P floor patches (90 % floor) of the residual std around each patch's own
    plane (1/z linear in u, v), in mm, per 0.2 m range bin with >= 5 patches."""
    H, W = z.shape
    vv, uu = np.mgrid[0:H, 0:W]
    per: dict = {}
    for y0 in range(0, H - P, P):
        for x0 in range(0, W - P, P):
            m = floor[y0:y0 + P, x0:x0 + P]
            if m.mean() < 0.9:
                continue
            zz = z[y0:y0 + P, x0:x0 + P][m]
            A = np.stack([uu[y0:y0 + P, x0:x0 + P][m], vv[y0:y0 + P, x0:x0 + P][m], np.ones(m.sum())], 1)
            inv = np.linalg.lstsq(A, 1.0 / zz, rcond=None)[0]
            key = round(round(float(np.median(zz)) * 5) / 5, 1)
            per.setdefault(key, []).append(float((zz - 1 / (A @ inv)).std()))
    return {k: round(1000 * float(np.median(v)), 2) for k, v in sorted(per.items()) if len(v) >= 5}


def _row_col_correlation(res: np.ndarray, floor: np.ndarray) -> dict:
    """Correlation of the floor residual (each row's mean removed) at lags along x and y."""
    R = np.where(floor, res, np.nan)
    with np.errstate(invalid="ignore"):
        R = R - np.nanmean(np.where(np.isfinite(R).any(1, keepdims=True), R, 0.0), axis=1, keepdims=True)
    corr = {}
    for lag in (1, 2, 4, 8):
        for axis, name in ((1, "x"), (0, "y")):
            a = R[:, :-lag] if axis == 1 else R[:-lag]
            b = R[:, lag:] if axis == 1 else R[lag:]
            ok = np.isfinite(a) & np.isfinite(b)
            if ok.sum() > 1000:
                corr[f"{name}{lag}"] = round(float(np.corrcoef(a[ok], b[ok])[0, 1]), 3)
    return corr


def depth_floor_stats(xyz: np.ndarray, K) -> dict:
    """Floor depth noise per range bin (local 16 px patches and global plane), correlation of
    the residual along rows/columns, and the depth quantisation step per range bin."""
    fx, fy, cx, cy = K
    plane = fit_floor(xyz)
    if plane is None:
        return {"error": "fewer than 500 depth points in the lower half"}
    n, d = plane
    H, W = xyz.shape[:2]
    z = xyz[..., 2]
    vv, uu = np.mgrid[0:H, 0:W]
    rays = np.stack([(uu - cx) / fx, (vv - cy) / fy, np.ones((H, W))], -1)
    with np.errstate(divide="ignore", invalid="ignore"):
        zp = -d / (rays @ n)
    res = z - zp
    floor = np.isfinite(res) & (np.abs(res) < 0.03 * np.maximum(zp, 1.0) ** 2)
    glob, steps = {}, {}
    for z0 in np.arange(0.6, 4.6, 0.2):
        m = floor & (zp >= z0) & (zp < z0 + 0.2)
        if m.sum() >= 300:
            r = res[m]
            glob[round(z0 + 0.1, 1)] = round(1000 * 1.4826 * float(np.median(np.abs(r - np.median(r)))), 2)
            u, cnt = np.unique(np.round(z[m] * 1000).astype(int), return_counts=True)
            big = u[cnt > 0.05 * cnt.max()]
            if len(big) > 3:
                steps[round(z0 + 0.1, 1)] = round(float(np.median(np.diff(big))), 1)
    local = _patch_sigma(z, floor)
    c_step = [s / 1000 / k ** 2 for k, s in steps.items()]
    c_local = [s / 1000 / k ** 2 for k, s in local.items()]
    return {"camera_height_m": round(abs(d), 3), "floor_fraction": round(float(floor.mean()), 3),
            "sigma_local_mm": local, "sigma_global_mm": glob, "step_mm": steps,
            "step_c": round(float(np.median(c_step)), 5) if c_step else None,
            "sigma_local_k": round(float(np.median(c_local)), 5) if c_local else None,
            "residual_correlation": _row_col_correlation(res, floor)}


def hole_stats(xyz: np.ndarray, rgb: np.ndarray, fx: float, min_jump: float = 0.1) -> dict:
    """Border margins without depth, shadow / IR-offset baselines from hole runs along rows,
    and the hole fraction per grey-level bin inside the border."""
    z = xyz[..., 2]
    ok = np.isfinite(z)
    H, W = z.shape

    def margin(frac, level):   # lines from the edge before one with more than ``level`` depth
        idx = np.nonzero(frac > level)[0]
        return int(idx[0]) if len(idx) else None

    def border(level):
        return [margin(ok.mean(0), level), margin(ok.mean(1), level), margin(ok.mean(0)[::-1], level),
                margin(ok.mean(1)[::-1], level)]
    left, right = [], []
    for v in range(H):
        idx = np.nonzero(ok[v])[0]
        for g in np.nonzero(np.diff(idx) > 1)[0]:
            a, b = idx[g], idx[g + 1]
            zl, zr = float(np.median(z[v, max(a - 2, 0):a + 1])), float(np.median(z[v, b:b + 3]))
            if zl - zr > min_jump * zr:
                left.append((b - a - 1) / (fx * (1 / zr - 1 / zl)))
            elif zr - zl > min_jump * zl:
                right.append((b - a - 1) / (fx * (1 / zl - 1 / zr)))
    l0, t0, r0, b0 = (m if m is not None else 0 for m in border(0.5))
    inner = np.zeros_like(ok)
    inner[t0 + 10:H - b0 - 10, l0 + 10:W - r0 - 10] = True
    lum = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY)
    by_lum = {}
    for k in range(8):
        m = inner & (lum >= 32 * k) & (lum < 32 * (k + 1))
        if m.sum() >= 500:
            by_lum[16 + 32 * k] = round(float((~ok[m]).mean()), 3)

    def q(v):
        return [round(float(x), 4) for x in np.percentile(v, [25, 50, 75])] if len(v) >= 10 else None
    return {"border_px_left_top_right_bottom": border(0.01), "border_px_half_valid": border(0.5),
            "shadow_runs": len(left),
            "projector_baseline_m_q25_50_75": q(left), "ir_offset_runs": len(right),
            "ir_camera_offset_m_q25_50_75": q(right),
            "interior_hole_fraction": round(float((~ok[inner]).mean()), 3), "hole_fraction_by_grey": by_lum}


def frame_stats(xyz: np.ndarray, rgb: np.ndarray, K) -> dict:
    return {"rgb_noise_block_std": block_noise(rgb), "depth_floor": depth_floor_stats(xyz, K),
            "holes": hole_stats(xyz, rgb, K[0]), "mean_rgb": [round(float(v), 1) for v in rgb.reshape(-1, 3).mean(0)],
            "mean_grey": round(float(cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY).mean()), 1)}


def sim_frames(seeds: list[int], floor: str | None, camera: str | None, distance: float = 1.0):
    """Simulated frames like the real one: the robot 1 m from its nearest object, looking at it."""
    import math

    from .arena import generate_arena
    from .camera_model import KinectRealism
    from .world import World
    for seed in seeds:
        a = generate_arena(seed, floor_type=floor)
        w = World(a, seed=seed, sensor=KinectRealism.from_yaml(camera_choice(camera)))
        x0, y0, _ = a.robot_start
        t = min(w.object_truth(), key=lambda o: math.hypot(o.x - x0, o.y - y0))
        ang = math.atan2(t.y - y0, t.x - x0)
        w.set_robot_pose(t.x - distance * math.cos(ang), t.y - distance * math.sin(ang), ang)
        w.render()   # the second frame: auto exposure has seen the scene once
        f = w.render()
        yield f"sim seed {seed} ({a.floor_type}, {camera or 'kinect.yaml'})", f.cloud(), f.rgb, (
            f.camera.fx, f.camera.fy, f.camera.cx, f.camera.cy)
        w.close()


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="./sos sim kinect-stats", description=__doc__.split("\n")[0])
    ap.add_argument("pcd", nargs="*", help="organised RGB-D PCD files (x y z rgb)")
    ap.add_argument("--sim-seeds", default="", help="also measure simulated frames of these arena seeds")
    ap.add_argument("--floor", choices=("wood", "tiles", "carpet"), default=None)
    add_camera_argument(ap)
    ap.add_argument("--json", help="write the figures here")
    a = ap.parse_args(argv)
    from sos_py.floor.realdata import intrinsics_of
    from sos_py.near.pcd import read_pcd
    sources = []
    for path in a.pcd:
        try:
            xyz, rgb = read_pcd(path)
        except (OSError, ValueError) as e:
            print(f"sos sim kinect-stats: cannot read {path}: {e}", file=sys.stderr)
            return 2
        if xyz.ndim != 3 or xyz.shape[0] < 32:
            print(f"sos sim kinect-stats: {path} is not an organised cloud", file=sys.stderr)
            return 2
        sources.append((Path(path).name, xyz, rgb, intrinsics_of(xyz)))
    seeds = [int(s) for s in a.sim_seeds.split(",") if s.strip()]
    if not sources and not seeds:
        print("sos sim kinect-stats: give PCD files and/or --sim-seeds", file=sys.stderr)
        return 2
    report = {}
    for name, xyz, rgb, K in list(sources) + list(sim_frames(seeds, a.floor, a.camera)):
        report[name] = frame_stats(xyz, rgb, K)
        print(f"{name}:\n{json.dumps(report[name], indent=1)}")
    if a.json:
        Path(a.json).parent.mkdir(parents=True, exist_ok=True)
        Path(a.json).write_text(json.dumps(report, indent=1))
        print(f"wrote {a.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
