"""Rooms lit like rooms (with kinect.yaml ``realism``): ceiling lamps, the pools of light and
the soft shadows they give on the floor, and their highlights on glossy floors.

The floor's light map (a texture over the floor, rebuilt when objects move) is indirect light
plus each lamp's direct light (cos / r^2), minus the shadows objects and furniture cast away
from each lamp, blurred by the lamp's size (penumbra). Highlights are view-dependent: per
frame, a Blinn-Phong lobe of each lamp on the floor under every pixel (computed on a 4x coarser
grid, they are smooth). Parameters: ``room`` in py_nodes/sos_py/config/sim.yaml.
"""
from __future__ import annotations

import math

import cv2
import numpy as np

from sos_py.common.camera import PinholeCamera
from sos_py.common.config import ConfigError, package_config, read_yaml
from sos_py.common.params import Param, params_dataclass

LAMP_COLOUR = np.array([1.0, 0.95, 0.85], np.float32)   # warm white, RGB


ROOM_SPEC = [
    Param("lamp_spacing_m", 3.5, "ceiling lamps on a grid about this far apart (6 in a 12 x 7 m room)", 0.5, 20.0,
          unit="m"),
    Param("lamp_jitter", 0.25, "relative spread of the lamps' brightness", 0.0, 1.0),
    Param("ambient", 0.45, "share of the floor's light that is indirect: no pools, contact shadows only", 0.0, 1.0),
    Param("lamp_radius_m", 0.15, "a lamp's size: the penumbra of tall things' shadows (> 0)", 0.0, 2.0, unit="m"),
    Param("shadow_strength", 0.7, "share of a lamp's light that an object's shadow takes away", 0.0, 1.0),
    Param("peak", 1.2, "brightest floor point relative to the texture", 0.5, 1.27),
    Param("gloss/wood", (0.25, 40.0), "varnished planks: broad, faint lamp reflections"),
    Param("gloss/tiles", (0.45, 80.0), "glazed tiles: tighter, brighter ones"),
    Param("gloss/carpet", (0.0, 1.0), "none"),
]
FLOOR_TYPES_GLOSS = ("wood", "tiles", "carpet")


@params_dataclass(ROOM_SPEC, error=ConfigError, what="sim.yaml room parameter", frozen=True)
class RoomLighting:
    """sim.yaml ``room``: one field per ``ROOM_SPEC`` entry (the file is made from it)."""

    def __post_init__(self):
        if self.lamp_radius_m <= 0:
            raise ConfigError(f"sim.yaml room/lamp_radius_m must be > 0, got {self.lamp_radius_m}")
        for k in FLOOR_TYPES_GLOSS:
            v = tuple(float(x) for x in getattr(self, "gloss_" + k))
            if len(v) != 2 or not (0 <= v[0] <= 2 and v[1] >= 1):
                raise ConfigError(f"sim.yaml room/gloss/{k} must be [strength 0-2, shininess >= 1], got {list(v)}")
            object.__setattr__(self, "gloss_" + k, v)

    @property
    def gloss(self) -> dict:
        """floor type -> (strength, Blinn-Phong shininess) of the lamps' highlights."""
        return {k: getattr(self, "gloss_" + k) for k in FLOOR_TYPES_GLOSS}

    @classmethod
    def from_yaml(cls, path=None) -> "RoomLighting":
        d = dict(read_yaml(path or package_config("sim.yaml")).get("room") or {})
        gloss = d.pop("gloss", None) or {}
        if not isinstance(gloss, dict):
            raise ConfigError(f"sim.yaml room/gloss must be a mapping of floor types, got {gloss!r}")
        return cls.from_dict(d | {f"gloss/{k}": v for k, v in gloss.items()})


def lamps(bounds, height: float, p: RoomLighting, seed: int) -> np.ndarray:
    """Ceiling lamps on a grid about ``lamp_spacing_m`` apart: Nx4 (x, y, z, brightness)."""
    x0, y0, x1, y1 = bounds
    nx = max(1, int(round((x1 - x0) / p.lamp_spacing_m)))
    ny = max(1, int(round((y1 - y0) / p.lamp_spacing_m)))
    rng = np.random.default_rng(seed)
    out = []
    for i in range(nx):
        for j in range(ny):
            b = max(0.1, 1.0 + p.lamp_jitter * rng.standard_normal())
            out.append((x0 + (i + 0.5) * (x1 - x0) / nx, y0 + (j + 0.5) * (y1 - y0) / ny, height - 0.05, b))
    return np.array(out, float)


def _shadow_mask(shape, origin, m_per_px, lamp, casters, radius_m) -> np.ndarray:
    """One lamp's shadows on the floor (0-1, HxW): each caster (x, y, yaw, sx, sy, height,
    strength) as its footprint stretched away from the lamp to where its top's shadow falls,
    blurred by the penumbra of a lamp of ``radius_m`` (wider for taller casters)."""
    h, w = shape
    lx, ly, lz = lamp[:3]
    mask = np.zeros((h, w), np.float32)
    wide = np.zeros((h, w), np.float32)
    for x, y, yaw, sx, sy, hz, strength in casters:
        k = hz / max(lz - hz, 0.05)                    # top's shadow: k x (object - lamp) further
        dx, dy = (x - lx) * k, (y - ly) * k
        box = cv2.boxPoints((((x - origin[0]) / m_per_px, (y - origin[1]) / m_per_px),
                             (sx / m_per_px, sy / m_per_px), math.degrees(yaw)))
        poly = np.concatenate([box, box + [dx / m_per_px, dy / m_per_px]])
        hull = cv2.convexHull(np.round(poly * 4).astype(np.int32))
        target = wide if hz > 0.3 else mask
        cv2.fillConvexPoly(target, hull, float(strength), lineType=cv2.LINE_AA, shift=2)
    near = cv2.GaussianBlur(mask, (0, 0), max(0.6, 0.02 / m_per_px))
    far = cv2.GaussianBlur(wide, (0, 0), max(1.0, radius_m * 0.5 / m_per_px))
    return np.clip(np.maximum(near, far), 0.0, 1.0)


def floor_light(bounds, lamp_xyzb: np.ndarray, casters, p: RoomLighting, m_per_px: float = 0.02) -> np.ndarray:
    """The floor's light map over ``bounds`` (rows along y), scaled so its brightest point is
    ``peak`` (the plane renderer allows up to 1.27)."""
    x0, y0, x1, y1 = bounds
    w, h = int(round((x1 - x0) / m_per_px)), int(round((y1 - y0) / m_per_px))
    xs = x0 + (np.arange(w, dtype=np.float32) + 0.5) * m_per_px
    ys = y0 + (np.arange(h, dtype=np.float32) + 0.5) * m_per_px
    direct = np.zeros((h, w), np.float32)
    for lamp in lamp_xyzb:
        r2 = (xs[None, :] - lamp[0]) ** 2 + (ys[:, None] - lamp[1]) ** 2 + lamp[2] ** 2
        e = np.float32(lamp[3] * lamp[2] ** 2) * lamp[2] / r2 ** 1.5     # cos / r^2, 1 under it
        shadow = _shadow_mask((h, w), (x0, y0), m_per_px, lamp, casters, p.lamp_radius_m)
        direct += e * (1.0 - p.shadow_strength * shadow)
    direct /= max(float(direct.mean()), 1e-6)
    # indirect light is shadowed only right under things (contact shadows)
    contact = _shadow_mask((h, w), (x0, y0), m_per_px, (0.0, 0.0, 1e6), casters, 0.05)
    lm = p.ambient * (1.0 - 0.5 * contact) + (1.0 - p.ambient) * direct
    return (lm * np.float32(p.peak / max(float(lm.max()), 1e-6))).astype(np.float32)


def floor_highlights(cam: PinholeCamera, T_world_optical: np.ndarray, lamp_xyzb: np.ndarray,
                     strength: float, shininess: float, step: int = 4) -> np.ndarray | None:
    """Specular highlights of the lamps on a glossy floor (z = 0): an HxWx3 uint8 image (RGB,
    the lamps' colour) to add to the floor's pixels, or None for a matte floor."""
    if strength <= 0 or len(lamp_xyzb) == 0:
        return None
    H, W = cam.height, cam.width
    f32 = np.float32
    xs = (np.arange(0, W, step, dtype=f32) + f32((step - 1) / 2 - cam.cx)) / f32(cam.fx)
    ys = (np.arange(0, H, step, dtype=f32) + f32((step - 1) / 2 - cam.cy)) / f32(cam.fy)
    R = T_world_optical[:3, :3].astype(f32)
    C = T_world_optical[:3, 3].astype(f32)
    # world ray of each coarse pixel, one component at a time
    ray = [R[i, 0] * xs[None, :] + R[i, 1] * ys[:, None] + R[i, 2] for i in range(3)]
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(ray[2] < 0, -C[2] / ray[2], np.nan).astype(f32)
    P = [C[i] + ray[i] * t for i in range(2)]                  # the floor point (z = 0)
    vx, vy, vz = C[0] - P[0], C[1] - P[1], np.broadcast_to(C[2], t.shape)
    vn = np.sqrt(vx * vx + vy * vy + vz * vz)
    vx, vy, vz = vx / vn, vy / vn, vz / vn
    spec = np.zeros(t.shape, f32)
    for lx, ly, lz, b in lamp_xyzb:
        lx_, ly_ = f32(lx) - P[0], f32(ly) - P[1]
        d2 = lx_ * lx_ + ly_ * ly_ + f32(lz * lz)
        dn = np.sqrt(d2)
        hx, hy, hz = lx_ / dn + vx, ly_ / dn + vy, f32(lz) / dn + vz
        nh = hz / np.sqrt(hx * hx + hy * hy + hz * hz)          # the floor's normal is +z
        spec += f32(b * lz * lz) * np.exp(f32(shininess) * np.log(np.clip(nh, 1e-6, 1.0))) / d2
    spec = np.nan_to_num(spec) * f32(255.0 * strength)
    coarse = cv2.convertScaleAbs(spec[..., None] * LAMP_COLOUR)      # rounds, saturates to uint8
    return cv2.resize(coarse, (W, H), interpolation=cv2.INTER_LINEAR)
