"""The mission from above (like 001 Fig. 9): room, furniture, objects, map, path, viewpoints and
what was recognised where."""
from __future__ import annotations

import math

import numpy as np


def draw_mission(path_png, bounds, furniture, truth, path, visits, found, queries, grid=None,
                 title: str = "") -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.patches import Polygon, Rectangle

    x0, y0, x1, y1 = bounds
    fig, ax = plt.subplots(figsize=(12, 7.5), dpi=110)
    ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fc="#efe6d8", ec="#444", lw=2, zorder=0))
    if grid is not None:
        g = np.asarray(grid["data"]).reshape(grid["height"], grid["width"])
        img = np.full(g.shape + (4,), 0.0)
        img[g == 100] = (0.25, 0.25, 0.25, 0.55)
        img[g == 0] = (1.0, 1.0, 1.0, 0.35)
        ext = (grid["origin_x"], grid["origin_x"] + grid["width"] * grid["resolution"],
               grid["origin_y"], grid["origin_y"] + grid["height"] * grid["resolution"])
        ax.imshow(img, origin="lower", extent=ext, zorder=1, interpolation="nearest")
    for f in furniture:
        c, s = math.cos(f["yaw"]), math.sin(f["yaw"])
        hx, hy = f["size"][0] / 2, f["size"][1] / 2
        pts = [(f["x"] + c * a - s * b, f["y"] + s * a + c * b) for a, b in
               ((hx, hy), (hx, -hy), (-hx, -hy), (-hx, hy))]
        ax.add_patch(Polygon(pts, fc="#9c7a55", ec="#4a3a28", zorder=2))
        ax.text(f["x"], f["y"], f["kind"], ha="center", va="center", fontsize=7, color="w", zorder=3)
    for o in truth:
        q = o["class_name"] in queries
        ax.plot(o["x"], o["y"], "s", ms=6 if q else 4, color="#c2185b" if q else "#555", zorder=5)
        ax.plot([o["x"], o["x"] + 0.18 * math.cos(o["yaw"])], [o["y"], o["y"] + 0.18 * math.sin(o["yaw"])],
                "-", color="#333", lw=0.8, zorder=5)
        ax.text(o["x"] + 0.08, o["y"] + 0.08, f"{o['id']}:{o['class_name']}", fontsize=6.5,
                color="#c2185b" if q else "#333", zorder=6, weight="bold" if q else "normal")
        if q:
            ax.add_patch(plt.Circle((o["x"], o["y"]), 0.22, fill=False, ec="#c2185b", lw=1.2, zorder=5))
    if path:
        p = np.asarray(path)
        ax.plot(p[:, 0], p[:, 1], "-", color="#1565c0", lw=2, zorder=7, label="robot path")
        ax.plot(p[0, 0], p[0, 1], "o", color="#1565c0", ms=9, zorder=8)
        ax.text(p[0, 0], p[0, 1] - 0.3, "S", color="#1565c0", fontsize=11, weight="bold", zorder=8)
    for k, v in enumerate(visits):
        x, y, yaw = v["pose"]
        col = "#2e7d32" if v.get("found") else "#e65100"
        ax.annotate("", xy=(x + 0.25 * math.cos(yaw), y + 0.25 * math.sin(yaw)), xytext=(x, y),
                    arrowprops=dict(arrowstyle="->", color=col, lw=1.5), zorder=9)
        ax.plot([x, v["xy"][0]], [y, v["xy"][1]], ":", color=col, lw=1, zorder=8)
        lab = (v.get("label") or "none") + (f" {v['prob']:.2f}" if v.get("label") else "")
        ax.text(x, y - 0.18, f"V{k + 1}: {lab}", fontsize=6.5, color=col, zorder=9)
    for f in found:
        ax.plot(f["x"], f["y"], "*", ms=15, color="#2e7d32" if f.get("correct", True) else "#d50000",
                mec="k", zorder=10)
    ax.set_xlim(x0 - 0.3, x1 + 0.3)
    ax.set_ylim(y0 - 0.3, y1 + 0.3)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(title, fontsize=10)
    ax.plot([], [], "*", color="#2e7d32", mec="k", ms=12, label="found (correct)")
    ax.plot([], [], "*", color="#d50000", mec="k", ms=12, label="found (wrong)")
    ax.plot([], [], ">", color="#2e7d32", label="viewpoint: recognised a query")
    ax.plot([], [], ">", color="#e65100", label="viewpoint: not a query")
    ax.legend(loc="upper right", fontsize=7, framealpha=0.8)
    fig.tight_layout()
    fig.savefig(path_png)
    plt.close(fig)
