"""Stand-ins for the simulator and the near recognizer, to test and exercise the VOP pipeline.

``ShapeRenderer`` ray-casts a box or an upright cylinder on the floor through the Kinect model
(intrinsics, mast height and tilt, sigma_z = k z^2, mm quantisation, depth range) and returns
the object's point cloud in the camera frame. ``PointCountRecognizer`` says 'correct' with a
probability that grows with the number of points, the property that makes slim objects hard
from their narrow side (000 sec. 3.5.2). Neither is used once the real simulator and
recognizer are available; both keep the tests free of data and of C++.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..common.camera import PinholeCamera, kinect, optical_from_base
from ..common.config import load_yaml


@dataclass(frozen=True)
class Shape:
    """A floor object in its own frame: 'box' (size x, y, z) or 'cylinder' (radius, -, height)."""

    kind: str
    sx: float
    sy: float
    sz: float


# three classes like the papers' figures: slim-sided wide body, cuboid, symmetric
SHAPES = {
    "slim": Shape("box", 0.025, 0.16, 0.10),
    "cuboid": Shape("box", 0.09, 0.06, 0.08),
    "symmetric": Shape("cylinder", 0.035, 0.0, 0.10),
}


@dataclass
class KinectNoise:
    depth_min: float = 0.5
    depth_max: float = 4.5
    k: float = 0.0012
    quant: float = 0.001

    @classmethod
    def from_config(cls) -> "KinectNoise":
        k = load_yaml("kinect.yaml")["kinect"]
        return cls(float(k["depth_min"]), float(k["depth_max"]), float(k["depth_noise_k"]),
                   float(k["depth_quantization"]))


class ShapeRenderer:
    """Point cloud of a shape seen from viewer bearing ``angle_deg`` at ``dist_m`` (base centre)."""

    def __init__(self, shape: Shape, cam: PinholeCamera | None = None, noise: KinectNoise | None = None,
                 height: float = 0.45, tilt_deg: float = 10.0, x_offset: float = 0.05,
                 yaw_jitter_deg: float = 5.0):
        self.shape = shape
        self.cam = cam or kinect()
        self.noise = noise or KinectNoise()
        self.T_base_opt = optical_from_base(height, tilt_deg, x_offset)
        self.yaw_jitter = yaw_jitter_deg

    def __call__(self, angle_deg: float, dist_m: float, rng: np.random.Generator) -> np.ndarray:
        a = math.radians(angle_deg)
        # robot on the bearing, facing the object (with a small heading error)
        bx, by = dist_m * math.cos(a), dist_m * math.sin(a)
        yaw = a + math.pi + math.radians(rng.uniform(-self.yaw_jitter, self.yaw_jitter))
        c, s = math.cos(yaw), math.sin(yaw)
        T_obj_base = np.array([[c, -s, 0, bx], [s, c, 0, by], [0, 0, 1, 0], [0, 0, 0, 1.0]])
        T = T_obj_base @ self.T_base_opt  # optical -> object frame
        o = T[:3, 3]
        # only pixels near the object's projection matter
        r = max(self.shape.sx, self.shape.sy, self.shape.sz)
        T_opt_obj = np.linalg.inv(T)
        corners = np.array([[x, y, z, 1] for x in (-r, r) for y in (-r, r) for z in (0, self.shape.sz)])
        uvc = self.cam.project((corners @ T_opt_obj.T)[:, :3])
        if not np.isfinite(uvc).all():
            return np.zeros((0, 3))
        u0, v0 = np.clip(np.floor(uvc.min(axis=0)), 0, [self.cam.width - 1, self.cam.height - 1]).astype(int)
        u1, v1 = np.clip(np.ceil(uvc.max(axis=0)), 0, [self.cam.width - 1, self.cam.height - 1]).astype(int)
        if u1 <= u0 or v1 <= v0:
            return np.zeros((0, 3))
        U, V = np.meshgrid(np.arange(u0, u1 + 1), np.arange(v0, v1 + 1))
        rays_opt = self.cam.rays(np.stack([U.ravel(), V.ravel()], axis=1))
        d = rays_opt @ T[:3, :3].T  # ray directions in the object frame, per unit optical depth
        t = self._hit(o, d)
        hit = np.isfinite(t)
        z = t[hit]  # optical depth, since rays have z = 1 in the optical frame
        z = z + rng.normal(0.0, 1.0, z.shape) * self.noise.k * z ** 2
        z = np.round(z / self.noise.quant) * self.noise.quant
        keep = (z >= self.noise.depth_min) & (z <= self.noise.depth_max)
        return rays_opt[hit][keep] * z[keep, None]

    def _hit(self, o: np.ndarray, d: np.ndarray) -> np.ndarray:
        """Smallest positive ray parameter hitting the shape (inf on a miss)."""
        sh = self.shape
        if sh.kind == "box":
            lo = np.array([-sh.sx / 2, -sh.sy / 2, 0.0])
            hi = np.array([sh.sx / 2, sh.sy / 2, sh.sz])
            with np.errstate(divide="ignore", invalid="ignore"):
                t1 = (lo - o) / d
                t2 = (hi - o) / d
            tmin = np.nanmax(np.minimum(t1, t2), axis=1)
            tmax = np.nanmin(np.maximum(t1, t2), axis=1)
            ok = (tmax >= tmin) & (tmin > 0)
            return np.where(ok, tmin, np.inf)
        if sh.kind == "cylinder":
            R = sh.sx
            a = d[:, 0] ** 2 + d[:, 1] ** 2
            b = 2 * (o[0] * d[:, 0] + o[1] * d[:, 1])
            cc = o[0] ** 2 + o[1] ** 2 - R ** 2
            disc = b * b - 4 * a * cc
            with np.errstate(invalid="ignore", divide="ignore"):
                ts = (-b - np.sqrt(disc)) / (2 * a)
            zs = o[2] + ts * d[:, 2]
            t_side = np.where((disc >= 0) & (ts > 0) & (zs >= 0) & (zs <= sh.sz), ts, np.inf)
            with np.errstate(divide="ignore", invalid="ignore"):
                tt = (sh.sz - o[2]) / d[:, 2]
            xt, yt = o[0] + tt * d[:, 0], o[1] + tt * d[:, 1]
            t_top = np.where((tt > 0) & (xt ** 2 + yt ** 2 <= R ** 2), tt, np.inf)
            return np.minimum(t_side, t_top)
        raise ValueError(f"unknown shape kind '{sh.kind}'")


class PointCountRecognizer:
    """'Correct' with probability sigmoid((ln n - ln n50) / scale) for a cloud of n points."""

    def __init__(self, n50: float = 1500.0, scale: float = 0.35, seed: int = 0):
        self.n50, self.scale = n50, scale
        self.rng = np.random.default_rng(seed)

    def probability(self, cloud) -> float:
        """``cloud``: Nx3+ points, or a list of frames (an approach): the frame with most points."""
        if isinstance(cloud, (list, tuple)):
            n = max((len(c) for c in cloud), default=0)
        else:
            n = len(cloud)
        if n == 0:
            return 0.0
        return 1.0 / (1.0 + math.exp(-(math.log(n) - math.log(self.n50)) / self.scale))

    def __call__(self, cloud: np.ndarray) -> bool:
        return bool(self.rng.random() < self.probability(cloud))
