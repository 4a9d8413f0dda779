"""Pinhole camera model shared by the simulator, the floor segmenter and the planners.

Frames follow ROS: the optical frame has z forward, x right, y down; the base frame has x
forward, y left, z up. ``tilt`` is positive when the camera looks down at the floor.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .config import load_yaml


@dataclass(frozen=True)
class PinholeCamera:
    width: int = 640
    height: int = 480
    fx: float = 525.0
    fy: float = 525.0
    cx: float = 319.5
    cy: float = 239.5

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def hfov_deg(self) -> float:
        return math.degrees(2.0 * math.atan(self.width / (2.0 * self.fx)))

    @property
    def vfov_deg(self) -> float:
        return math.degrees(2.0 * math.atan(self.height / (2.0 * self.fy)))

    def project(self, pts_cam: np.ndarray) -> np.ndarray:
        """Project Nx3 points in the optical frame to Nx2 pixels (NaN behind the camera)."""
        pts = np.asarray(pts_cam, dtype=float).reshape(-1, 3)
        z = pts[:, 2]
        with np.errstate(divide="ignore", invalid="ignore"):
            u = self.fx * pts[:, 0] / z + self.cx
            v = self.fy * pts[:, 1] / z + self.cy
        uv = np.stack([u, v], axis=1)
        uv[z <= 0] = np.nan
        return uv

    def rays(self, uv: np.ndarray) -> np.ndarray:
        """Unit-depth rays (z = 1) in the optical frame for Nx2 pixels."""
        uv = np.asarray(uv, dtype=float).reshape(-1, 2)
        return np.stack([(uv[:, 0] - self.cx) / self.fx, (uv[:, 1] - self.cy) / self.fy,
                         np.ones(len(uv))], axis=1)

    def scaled(self, factor: float) -> "PinholeCamera":
        """The same camera at another resolution (e.g. 0.5 for 320x240)."""
        return PinholeCamera(int(round(self.width * factor)), int(round(self.height * factor)),
                             self.fx * factor, self.fy * factor,
                             (self.cx + 0.5) * factor - 0.5, (self.cy + 0.5) * factor - 0.5)


def kinect() -> PinholeCamera:
    """The Kinect RGB camera from ``catkin_ws_config/kinect.yaml``."""
    k = load_yaml("kinect.yaml")["kinect"]
    return PinholeCamera(int(k["width"]), int(k["height"]), float(k["fx"]), float(k["fy"]),
                         float(k["cx"]), float(k["cy"]))


def optical_from_base(height: float, tilt_deg: float, x_offset: float = 0.0) -> np.ndarray:
    """4x4 transform taking points in the optical frame to the base frame (z up, at the floor).

    The camera sits ``height`` above the floor, ``x_offset`` ahead of the base origin, pitched
    down by ``tilt_deg``.
    """
    t = math.radians(tilt_deg)
    # optical axes expressed in a level camera frame (x fwd, y left, z up)
    R_level = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    # pitch down by t about the camera's y (left) axis
    R_pitch = np.array([[math.cos(t), 0.0, math.sin(t)], [0.0, 1.0, 0.0],
                        [-math.sin(t), 0.0, math.cos(t)]])
    T = np.eye(4)
    T[:3, :3] = R_pitch @ R_level
    T[:3, 3] = [x_offset, 0.0, height]
    return T


def ground_point(cam: PinholeCamera, uv, T_base_optical: np.ndarray) -> np.ndarray:
    """Intersect pixel rays with the floor (z = 0 in the base frame): Nx3 points, NaN above the horizon."""
    rays = cam.rays(uv) @ T_base_optical[:3, :3].T
    o = T_base_optical[:3, 3]
    with np.errstate(divide="ignore", invalid="ignore"):
        s = -o[2] / rays[:, 2]
    pts = o + rays * s[:, None]
    pts[~(s > 0)] = np.nan
    return pts
