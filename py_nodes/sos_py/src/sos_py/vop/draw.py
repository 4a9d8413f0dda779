"""Pictures of CVOPs and viewpoints (like 001 Fig. 3 / 8(b)), and a small demo scene.

``python -m sos_py.vop.draw --vops DIR --out PNG`` lays two blobs (one ambiguous between two
queries, as in 001 Fig. 3) next to a wall, plans viewpoints and draws the CVOPs, the start
viewpoints and their approach trajectories.
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

from .cvop import Blob, GridSpec, OccupancyGrid, QueryBelief
from .viewpoints import Viewpoint, plan_viewpoints
from .vop import VopError, load_vops


def plot_cvops(path, occupancy: OccupancyGrid, cvops: dict[int, np.ndarray], blobs: list[Blob],
               viewpoints: list[Viewpoint], title: str = "CVOPs and viewpoints") -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    spec = occupancy.spec
    total = np.zeros(spec.shape)
    for cv in cvops.values():
        total = np.maximum(total, cv)
    ext = [spec.origin_x, spec.origin_x + spec.width * spec.resolution,
           spec.origin_y, spec.origin_y + spec.height * spec.resolution]
    fig, ax = plt.subplots(figsize=(6.4, 5.2), dpi=100)
    im = ax.imshow(np.ma.masked_where(total <= 0, total), origin="lower", extent=ext, cmap="jet",
                   vmin=0, vmax=max(1e-6, float(total.max())))
    occ = np.ma.masked_where(occupancy.data == 0, np.where(occupancy.data < 0, 0.4, 0.0))
    ax.imshow(occ, origin="lower", extent=ext, cmap="gray", vmin=0, vmax=1, alpha=0.8)
    for b in blobs:
        ax.plot(b.x, b.y, "k*", ms=12)
        ax.annotate(f"blob {b.id}: " + ", ".join(f"{q.query} {q.ep:.2f}" for q in b.beliefs),
                    (b.x, b.y), xytext=(6, 6), textcoords="offset points", fontsize=7)
    for v in viewpoints:
        xs = [p[0] for p in v.approach]
        ys = [p[1] for p in v.approach]
        col = "magenta" if len(v.object_ids) > 1 else "white"
        ax.plot(xs, ys, "-", color=col, lw=1.5)
        x, y, h = v.pose
        ax.arrow(x, y, 0.15 * math.cos(h), 0.15 * math.sin(h), width=0.015, color=col)
        ax.annotate(f"{v.id}: {v.success_probability:.2f}", (x, y), xytext=(-10, -12),
                    textcoords="offset points", fontsize=6, color="k")
    fig.colorbar(im, ax=ax, label="CVOP potential (max over blobs)")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path)
    plt.close(fig)
    return path


def demo_scene(classes: list[str]):
    """Two blobs near a wall: blob 1 may be either of the first two classes (yaws 0 and 30 deg,
    001 Fig. 3), blob 2 is the third class."""
    spec = GridSpec(0.05, 140, 100, -3.5, -2.5)
    occ = np.zeros(spec.shape, dtype=np.int8)
    occ[:, 118:122] = 100          # a wall at x = 2.4 m
    occ[70:100, 0:30] = -1         # an unexplored corner
    occ[20:30, 60:66] = 100        # a box
    a, b, c = (classes + classes + classes)[:3]
    blobs = [Blob(1, 0.0, 0.0, [QueryBelief(a, 0.8, 0.0), QueryBelief(b, 0.6, 30.0)]),
             Blob(2, 1.2, 0.9, [QueryBelief(c, 0.9, 60.0)])]
    return OccupancyGrid(spec, occ), blobs


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="python -m sos_py.vop.draw", description=__doc__.splitlines()[0])
    ap.add_argument("--vops", required=True, help="VOP folder")
    ap.add_argument("--classes", default=None, help="three comma-separated classes (default: the first three)")
    ap.add_argument("--out", default="out/vop/cvop_demo.png")
    a = ap.parse_args(argv)
    try:
        vops = load_vops(a.vops)
        classes = a.classes.split(",") if a.classes else sorted(vops)[:3]
        missing = [c for c in classes if c not in vops]
        if missing:
            raise VopError(f"no VOP for {', '.join(missing)} in {a.vops}")
        occ, blobs = demo_scene(classes)
        vps, cvops = plan_viewpoints(blobs, vops, occ, robot_pose=(-3.0, -2.0, 0.0))
        out = plot_cvops(a.out, occ, cvops, blobs, vps)
    except (VopError, OSError) as e:
        print(f"vop draw: {e}", file=sys.stderr)
        return 1
    for v in vps:
        print(f"viewpoint {v.id}: objects {v.object_ids} at ({v.pose[0]:.2f}, {v.pose[1]:.2f}) "
              f"P_s {v.success_probability:.3f} path {v.path_length_m:.2f} m, {len(v.approach)} poses")
    print(f"wrote {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
