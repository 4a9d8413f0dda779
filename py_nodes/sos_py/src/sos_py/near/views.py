"""Labelled PCD folders rendered by the simulator for training and benchmarking the near
recognizer (002 III-C-1: objects seen from 0.75-2 m all around; 001 III-E: approach sequences).

Layout (what ``sos_near_train`` / ``sos_near_bench`` read): ``ROOT/<class>/<view>.pcd`` for single
frames and ``ROOT/<class>/<sequence>/frame_K.pcd`` for approach sequences. Each PCD is a crop of
the Kinect frame around the object (with the floor around it) in the optical frame; VIEWPOINT
holds the camera pose in the odometry frame.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .pcd import write_pcd


@dataclass(frozen=True)
class View:
    class_name: str
    distance: float     # m, horizontal camera-to-object
    azimuth_deg: float  # in the object frame, 0 = its front
    name: str


def _sim():
    """The simulator's object library and renderer (imported late: it loads PyBullet)."""
    try:
        from sos_py.sim.objects import LIBRARY
        from sos_py.sim.world import render_object_view
    except ImportError as e:  # the simulator is a sibling module; say what is missing
        raise RuntimeError(f"the simulator (sos_py.sim) is not available: {e}") from e
    return LIBRARY, render_object_view


def library_classes() -> list[str]:
    return sorted(_sim()[0])


def crop_frame(frame, margin: float = 0.6, min_px: int = 24):
    """Points and colours of the object's image box grown by ``margin`` (floor included), or
    None when the object is not visible or has no depth."""
    mask = frame.seg == 1
    if mask.sum() < 5:
        return None
    rows, cols = np.nonzero(mask)
    r0, r1, c0, c1 = rows.min(), rows.max(), cols.min(), cols.max()
    gr = max(int((r1 - r0) * margin), min_px)
    gc = max(int((c1 - c0) * margin), min_px)
    H, W = mask.shape
    r0, r1 = max(0, r0 - gr), min(H, r1 + gr + 1)
    c0, c1 = max(0, c0 - gc), min(W, c1 + gc + 1)
    xyz = frame.cloud()[r0:r1, c0:c1].reshape(-1, 3)
    rgb = frame.rgb[r0:r1, c0:c1].reshape(-1, 3)
    obj_depth = np.isfinite(frame.depth[mask]).sum()
    if obj_depth < 5:
        return None
    return xyz, rgb


def render_views(out_dir: Path, views: list[View], log=print, realistic: bool | None = None) -> int:
    """Render each view to ``out_dir/<class>/<name>.pcd``; returns how many were written.
    ``realistic``: the simulated Kinect (None: kinect.yaml's realism)."""
    from sos_py.common.executor import progress

    _, render = _sim()
    written = 0
    for v in progress(views, desc="rendering views", unit="view"):
        path = Path(out_dir) / v.class_name / f"{v.name}.pcd"
        if path.exists():
            written += 1
            continue
        if _no_object_marker(path).exists():
            continue
        frame = render(v.class_name, v.distance, v.azimuth_deg, realistic=realistic)
        crop = crop_frame(frame)
        if crop is None:
            _no_object_marker(path).parent.mkdir(parents=True, exist_ok=True)
            _no_object_marker(path).touch()
            continue
        write_pcd(path, crop[0], crop[1], frame.T_world_optical)
        written += 1
    return written


def _no_object_marker(pcd: Path) -> Path:
    """Beside a view's PCD path: the view was rendered and showed no object (not rendered again)."""
    return pcd.with_suffix(".no_object")


def _rendered(out_dir: Path, v: "View") -> bool:
    pcd = Path(out_dir) / v.class_name / f"{v.name}.pcd"
    return pcd.exists() or _no_object_marker(pcd).exists()


def render_task(out_dir: str, views: list[dict], realistic: bool | None = None) -> dict:
    """Render some views (a task of common.executor: its own process and simulator)."""
    return {"written": render_views(Path(out_dir), [View(**v) for v in views], realistic=realistic)}


def render_parallel(out_dir: Path, views: list[View], jobs: int = 1, realistic: bool | None = None) -> int:
    """``render_views`` with one task per class (its own process) on ``jobs`` local workers: a
    class's views, the Kinect noise included, do not depend on the classes before it or on
    ``jobs`` (the views are drawn here, before they are shared out)."""
    from dataclasses import asdict

    from sos_py.common.executor import Task, run_tasks
    by_class: dict[str, list] = {}
    done = 0
    for v in views:
        if _rendered(out_dir, v):      # a class with nothing left starts no process
            done += Path(out_dir, v.class_name, f"{v.name}.pcd").exists()
            continue
        by_class.setdefault(v.class_name, []).append(asdict(v))
    tasks = [Task(c, "sos_py.near.views:render_task", {"out_dir": str(out_dir), "views": vs,
                                                        "realistic": realistic})
             for c, vs in by_class.items()]
    todo = sum(len(vs) for vs in by_class.values())
    print(f"rendering {todo} of {len(views)} views into {out_dir} ({len(views) - todo} there already)")
    if not tasks:
        return done
    res = run_tasks(tasks, jobs, desc="rendering views", unit="class", describe=lambda t, r: (
        f"  {t.key}: ERROR {r['error']}" if "error" in r else None))
    failed = [f"{k}: {r['error']}" for k, r in res.items() if "error" in r]
    if failed:
        raise RuntimeError("rendering failed: " + "; ".join(failed))
    return done + sum(r["written"] for r in res.values())


def sample_views(classes: list[str], n_per_class: int, rng: np.random.Generator,
                 distances=(0.75, 2.0), prefix: str = "view") -> list[View]:
    """Views all around each object at random distances in ``distances`` (m)."""
    out = []
    for c in classes:
        az0 = rng.uniform(0, 360)
        for k in range(n_per_class):
            # stratified azimuths: every side is seen
            az = (az0 + 360.0 * (k + rng.uniform(0, 1)) / n_per_class) % 360.0
            d = rng.uniform(*distances)
            out.append(View(c, float(d), float(az), f"{prefix}_{k:03d}_d{d:.2f}_a{az:05.1f}"))
    return out


def render_sequences(out_dir: Path, class_name: str, starts: list[tuple[float, float]],
                     shift_deg: float, n_frames: int, rng: np.random.Generator,
                     step_m: float = 0.05, odom_sigma=(0.01, 0.5), realistic: bool | None = None) -> int:
    """Approach sequences: from each (distance, azimuth) start the robot moves ``step_m``
    closer and ``shift_deg`` around the object per frame (001 III-E, Fig. 7). The stored pose
    carries odometry drift (sigma m, deg per frame) that ICP has to correct."""
    _, render = _sim()
    written = 0
    for s, (d0, az0) in enumerate(starts):
        seq = Path(out_dir) / class_name / f"seq_{s:03d}_d{d0:.2f}_a{az0:05.1f}"
        drift_xy = np.zeros(2)
        drift_yaw = 0.0
        for k in range(n_frames):
            path = seq / f"frame_{k}.pcd"
            d = max(0.6, d0 - step_m * k)
            az = az0 + shift_deg * k
            if k > 0:  # drawn whether or not the frame is cached: same noise on every run
                drift_xy += rng.normal(0.0, odom_sigma[0], 2)
                drift_yaw += math.radians(rng.normal(0.0, odom_sigma[1]))
            if path.exists():
                written += 1
                continue
            frame = render(class_name, d, az, realistic=realistic)
            crop = crop_frame(frame)
            if crop is None:
                continue
            T = np.asarray(frame.T_world_optical, dtype=float).copy()
            c, s_ = math.cos(drift_yaw), math.sin(drift_yaw)
            D = np.array([[c, -s_, 0, drift_xy[0]], [s_, c, 0, drift_xy[1]], [0, 0, 1, 0],
                          [0, 0, 0, 1.0]])
            write_pcd(path, crop[0], crop[1], D @ T)
            written += 1
    return written
