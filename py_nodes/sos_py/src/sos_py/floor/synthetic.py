"""A tiny ray-casting renderer of a textured floor with boxes on it, for tests without the simulator.

The scene is a plane z = 0 (base/world frame: x forward, y left, z up) with a procedural carpet
texture, axis-aligned boxes standing on it and optionally a wall.  ``render`` returns RGB, depth
along the optical axis and an object-id mask, so tests can check recall, IoU and localisation
against exact ground truth.  Rendering at ``supersample`` x resolution and area-averaging keeps the
far floor from aliasing, as a real lens does.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from sos_py.common.camera import PinholeCamera, optical_from_base


@dataclass
class Box:
    x: float            # m, centre on the floor
    y: float
    size: float         # m, footprint side
    height: float       # m
    color: tuple[int, int, int] = (200, 40, 40)   # RGB

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        h = self.size / 2.0
        return (np.array([self.x - h, self.y - h, 0.0]),
                np.array([self.x + h, self.y + h, self.height]))


@dataclass
class Scene:
    boxes: list[Box] = field(default_factory=list)
    wall_x: float | None = None     # m, a wall plane x = wall_x facing the robot
    texture_seed: int = 0
    texture_contrast: float = 1.0   # 0 gives a texture-less floor
    texture_m: float = 20.0         # m covered by the texture tile
    texture_px: int = 2048
    _tex: list | None = field(default=None, repr=False)

    def texture(self) -> list[np.ndarray]:
        """Mip-map pyramid of the floor texture (level k is 2^k times coarser)."""
        if self._tex is None:
            t = carpet_texture(self.texture_px, self.texture_seed, self.texture_contrast)
            levels = [t]
            while levels[-1].shape[0] > 16 and len(levels) < 9:
                levels.append(cv2.pyrDown(levels[-1]))
            self._tex = levels
        return self._tex


def carpet_texture(n: int, seed: int, contrast: float = 1.0) -> np.ndarray:
    """Multi-octave noise in carpet colours (uint8 RGB, n x n), blobs of 1-20 cm."""
    rng = np.random.default_rng(seed)
    acc = np.zeros((n, n), np.float32)
    for cells, amp in ((8, 0.3), (32, 0.3), (128, 0.3), (512, 0.3), (n, 0.15)):
        small = rng.standard_normal((cells, cells)).astype(np.float32)
        acc += amp * cv2.resize(small, (n, n), interpolation=cv2.INTER_CUBIC)
    acc /= acc.std() + 1e-6
    base = np.array([120.0, 110.0, 95.0], np.float32)
    tint = np.array([28.0, 26.0, 22.0], np.float32)
    img = base + contrast * acc[..., None] * tint
    return np.clip(img, 0, 255).astype(np.uint8)


def camera_pose(x: float, y: float, yaw_deg: float, height: float, tilt_deg: float,
                x_offset: float = 0.0) -> np.ndarray:
    """T_world_optical for a robot at (x, y, yaw) carrying a camera at height/tilt."""
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    T_wb = np.eye(4)
    T_wb[:2, :2] = [[c, -s], [s, c]]
    T_wb[:2, 3] = [x, y]
    return T_wb @ optical_from_base(height, tilt_deg, x_offset)


def render(scene: Scene, cam: PinholeCamera, T_world_optical: np.ndarray, supersample: int = 2,
           noise_sigma: float = 0.0, rng: np.random.Generator | None = None
           ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Render (rgb uint8 HxWx3, depth float32 m along z with NaN for none, ids int32, 0 = floor/none)."""
    ss = max(1, int(supersample))
    hc = cam.scaled(ss) if ss > 1 else cam
    vv, uu = np.mgrid[0:hc.height, 0:hc.width].astype(np.float32)
    rays_o = np.stack([(uu - hc.cx) / hc.fx, (vv - hc.cy) / hc.fy, np.ones_like(uu)], -1)
    R, o = T_world_optical[:3, :3], T_world_optical[:3, 3]
    d = rays_o @ R.T                                  # world direction with optical z = 1
    tmin = np.full(uu.shape, np.inf)
    ids = np.zeros(uu.shape, np.int32)
    face = np.zeros(uu.shape, np.int8)                # 0 floor, 1 top, 2 side-x, 3 side-y, 4 wall
    with np.errstate(divide="ignore", invalid="ignore"):
        t_floor = np.where(d[..., 2] < 0, -o[2] / d[..., 2], np.inf)
        tmin = np.minimum(tmin, t_floor)
        if scene.wall_x is not None:
            t_wall = np.where(d[..., 0] > 0, (scene.wall_x - o[0]) / d[..., 0], np.inf)
            t_wall[t_wall <= 0] = np.inf
            closer = t_wall < tmin
            tmin[closer], face[closer] = t_wall[closer], 4
        T_ow = np.linalg.inv(T_world_optical)
        for k, box in enumerate(scene.boxes, start=1):
            lo, hi = box.bounds()
            corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1])
                                for z in (lo[2], hi[2])])
            pc = corners @ T_ow[:3, :3].T + T_ow[:3, 3]
            if (pc[:, 2] <= 0.05).any():
                continue                      # behind or at the camera: not in these test scenes
            uv = hc.project(pc)
            u0, v0 = np.floor(uv.min(0)).astype(int) - 1
            u1, v1 = np.ceil(uv.max(0)).astype(int) + 2
            u0, v0, u1, v1 = max(u0, 0), max(v0, 0), min(u1, hc.width), min(v1, hc.height)
            if u0 >= u1 or v0 >= v1:
                continue
            win = (slice(v0, v1), slice(u0, u1))
            dw = d[win]
            t1 = (lo - o) / dw
            t2 = (hi - o) / dw
            tn = np.minimum(t1, t2)
            tf = np.maximum(t1, t2)
            t_enter = tn.max(-1)
            t_exit = tf.min(-1)
            hit = (t_enter <= t_exit) & (t_enter > 0) & (t_enter < tmin[win])
            tmin[win][hit] = t_enter[hit]
            ids[win][hit] = k
            axis = tn.argmax(-1)
            face[win][hit] = np.where(axis[hit] == 2, 1, np.where(axis[hit] == 0, 2, 3))
    finite = np.isfinite(tmin)
    p = o + d * np.where(finite, tmin, 0.0)[..., None]
    rgb = np.zeros(uu.shape + (3,), np.float32)
    pyr = scene.texture()
    tex = pyr[0]
    scale = scene.texture_px / scene.texture_m
    floor = finite & (ids == 0) & (face == 0)
    # shifted by half a tile so the tile's wrap-around seam stays out of a scene around the origin
    mx = (np.mod(p[..., 0] + scene.texture_m / 2, scene.texture_m) * scale).astype(np.float32)
    my = (np.mod(p[..., 1] + scene.texture_m / 2, scene.texture_m) * scale).astype(np.float32)
    # trilinear mip-mapping: the texel footprint of a pixel picks the pyramid level, as a real
    # lens integrates the far floor instead of point-sampling (and aliasing) it
    fx = np.hypot(*np.gradient(p[..., 0] * scale)) + np.hypot(*np.gradient(p[..., 1] * scale))
    lev = np.clip(np.log2(np.maximum(fx / 1.4, 1.0)), 0, len(pyr) - 1).astype(np.float32)
    floor_rgb = np.zeros(uu.shape + (3,), np.float32)
    lo = np.floor(lev).astype(int)
    frac = (lev - lo)[..., None]
    for k in range(len(pyr)):
        sel = floor & ((lo == k) | (lo + 1 == k))
        if not sel.any():
            continue
        f = 2.0 ** k
        smp = cv2.remap(pyr[k], (mx + 0.5) / f - 0.5, (my + 0.5) / f - 0.5, cv2.INTER_LINEAR,
                        borderMode=cv2.BORDER_WRAP).astype(np.float32)
        wgt = np.where((lo == k)[..., None], 1.0 - frac, np.where((lo + 1 == k)[..., None], frac, 0.0))
        floor_rgb += smp * wgt
    rgb[floor] = floor_rgb[floor]
    wall = finite & (face == 4)
    if wall.any():
        wy = (np.mod(p[..., 1] * 2.0, scene.texture_m) * scale).astype(np.float32)
        wz = (np.mod(p[..., 2] * 2.0, scene.texture_m) * scale).astype(np.float32)
        wall_rgb = cv2.remap(tex, wy, wz, cv2.INTER_LINEAR, borderMode=cv2.BORDER_WRAP)
        rgb[wall] = 0.6 * wall_rgb[wall] + np.array([80.0, 80.0, 90.0])
    shade = np.array([1.0, 1.0, 0.8, 0.65, 1.0], np.float32)
    for k, box in enumerate(scene.boxes, start=1):
        m = ids == k
        if not m.any():
            continue
        col = np.array(box.color, np.float32)
        # a little texture on the box so it carries KLT features like a real product
        pm = p[m]
        pattern = 0.85 + 0.15 * np.sign(np.sin(pm[:, 0] * 90.0) * np.sin(pm[:, 1] * 90.0 + 1.0)
                                        * np.sin(pm[:, 2] * 90.0 + 2.0))
        rgb[m] = col * (shade[face[m]] * pattern)[:, None]
    depth = np.where(finite, tmin, np.nan).astype(np.float32)   # optical z because ray z = 1
    if ss > 1:
        rgb = cv2.resize(rgb, (cam.width, cam.height), interpolation=cv2.INTER_AREA)
        depth = depth[ss // 2::ss, ss // 2::ss]
        ids = ids[ss // 2::ss, ss // 2::ss]
    if noise_sigma > 0:
        rng = rng or np.random.default_rng(0)
        rgb = rgb + rng.normal(0.0, noise_sigma, rgb.shape)
    return np.clip(rgb, 0, 255).astype(np.uint8), depth, ids


def random_scene(seed: int, n_boxes: int = 8, dist_range=(1.0, 6.0), height_range=(0.02, 0.10),
                 wall_x: float | None = None) -> Scene:
    """Boxes of random colour and height scattered in front of a robot at the origin looking along x."""
    rng = np.random.default_rng(seed)
    boxes = []
    palette = [(200, 40, 40), (40, 160, 60), (40, 70, 200), (230, 200, 40), (240, 240, 240),
               (30, 30, 30), (180, 60, 180), (250, 130, 30)]
    while len(boxes) < n_boxes:
        r = rng.uniform(*dist_range)
        a = rng.uniform(-0.4, 0.4) * min(1.0, 3.0 / r + 0.3)
        x, y = r * math.cos(a), r * math.sin(a)
        h = rng.uniform(*height_range)
        size = max(h, rng.uniform(0.04, 0.10))
        if any(math.hypot(x - b.x, y - b.y) < 0.3 for b in boxes):
            continue
        boxes.append(Box(x, y, size, h, palette[int(rng.integers(len(palette)))]))
    return Scene(boxes=boxes, wall_x=wall_x, texture_seed=seed)
