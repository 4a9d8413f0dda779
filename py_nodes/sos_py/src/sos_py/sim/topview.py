"""A labelled top view of an arena (RGB image), for pictures, reports and debugging."""
from __future__ import annotations

import math

import cv2
import numpy as np

from .objects import LIBRARY

_COLOURS = {"red": (200, 30, 30), "blue": (30, 70, 200), "yellow": (230, 200, 20),
            "black": (30, 30, 30), "white": (245, 245, 245), "green": (30, 150, 60),
            "multi": (200, 100, 200)}
_FLOOR = {"wood": (190, 160, 120), "tiles": (205, 205, 200), "carpet": (150, 150, 170)}


def draw_topview(arena, objects, robot_pose, m_per_px: float = 0.01, labels: bool = True,
                 margin_px: int = 30) -> np.ndarray:
    x0, y0, x1, y1 = arena.bounds
    W = int((x1 - x0) / m_per_px) + 2 * margin_px
    H = int((y1 - y0) / m_per_px) + 2 * margin_px
    img = np.full((H, W, 3), 90, np.uint8)

    def px(x, y):
        return (int(round((x - x0) / m_per_px)) + margin_px,
                int(round((y1 - y) / m_per_px)) + margin_px)

    cv2.rectangle(img, px(x0, y1), px(x1, y0), _FLOOR.get(arena.floor_type, (180, 180, 180)), -1)
    cv2.rectangle(img, px(x0, y1), px(x1, y0), (60, 60, 60), 4)
    # 1 m grid
    for gx in range(int(math.ceil(x0)), int(math.floor(x1)) + 1):
        cv2.line(img, px(gx, y0), px(gx, y1), (160, 140, 110) if arena.floor_type == "wood"
                 else (170, 170, 170), 1)
    for gy in range(int(math.ceil(y0)), int(math.floor(y1)) + 1):
        cv2.line(img, px(x0, gy), px(x1, gy), (160, 140, 110) if arena.floor_type == "wood"
                 else (170, 170, 170), 1)

    def rect(x, y, yaw, sx, sy, colour, thick=-1):
        pts = []
        c, s = math.cos(yaw), math.sin(yaw)
        for dx, dy in ((1, 1), (1, -1), (-1, -1), (-1, 1)):
            lx, ly = dx * sx / 2, dy * sy / 2
            pts.append(px(x + c * lx - s * ly, y + s * lx + c * ly))
        cv2.fillConvexPoly(img, np.array(pts, np.int32), colour) if thick < 0 else \
            cv2.polylines(img, [np.array(pts, np.int32)], True, colour, thick)

    for f in arena.furniture:
        rect(f.x, f.y, f.yaw, f.size[0], f.size[1], (120, 90, 60))
        rect(f.x, f.y, f.yaw, f.size[0], f.size[1], (50, 40, 30), 2)
        cv2.putText(img, f.kind, px(f.x - 0.2, f.y), cv2.FONT_HERSHEY_SIMPLEX, 0.5, (255, 255, 255),
                    1, cv2.LINE_AA)
    font = cv2.FONT_HERSHEY_SIMPLEX
    for o in objects:
        cls = LIBRARY[o.class_name]
        col = _COLOURS.get(cls.color, (128, 128, 128))
        sx, sy, _ = cls.size
        # draw objects 3x their size so they are visible, with a heading tick
        rect(o.x, o.y, o.yaw, max(sx, 0.02) * 3, max(sy, 0.02) * 3, col)
        rect(o.x, o.y, o.yaw, max(sx, 0.02) * 3, max(sy, 0.02) * 3, (0, 0, 0), 1)
        tip = (o.x + 0.15 * math.cos(o.yaw), o.y + 0.15 * math.sin(o.yaw))
        cv2.line(img, px(o.x, o.y), px(*tip), (0, 0, 0), 1, cv2.LINE_AA)
        if labels:
            text = f"{o.id}:{o.class_name}"
            ring = (255, 0, 255) if o.role == "query" else (0, 0, 0)
            if o.role == "query":
                cv2.circle(img, px(o.x, o.y), 16, ring, 2, cv2.LINE_AA)
            org = px(o.x + 0.1, o.y - 0.05)
            cv2.putText(img, text, org, font, 0.42, (255, 255, 255), 3, cv2.LINE_AA)
            cv2.putText(img, text, org, font, 0.42, ring if o.role == "query" else (20, 20, 20),
                        1, cv2.LINE_AA)
    x, y, yaw = robot_pose
    cv2.circle(img, px(x, y), int(0.177 / m_per_px), (40, 40, 40), -1, cv2.LINE_AA)
    cv2.line(img, px(x, y), px(x + 0.3 * math.cos(yaw), y + 0.3 * math.sin(yaw)), (0, 255, 0), 3)
    # field of view wedge (57 deg)
    for s in (-1, 1):
        a = yaw + s * math.radians(28.5)
        cv2.line(img, px(x, y), px(x + 2.0 * math.cos(a), y + 2.0 * math.sin(a)), (0, 200, 0), 1,
                 cv2.LINE_AA)
    cv2.putText(img, f"seed {arena.seed}  floor {arena.floor_type}  queries: "
                + ", ".join(arena.queries), (margin_px, margin_px - 10), font, 0.5, (255, 255, 255),
                1, cv2.LINE_AA)
    return img
