"""The realistic Kinect v1: what a real one does to the frames the renderer draws.

The renderer gives an ideal pinhole image, its optical z and labels. ``KinectCamera.process``
turns them into what the openni driver publishes, in this order (each step a parameter of
``catkin_ws_config/kinect.yaml``, documented there with its source):

1. geometry: lens blur, plumb_bob lens distortion (``camera_info.D``; K is the pinhole's),
   rolling shutter (each row exposed later) and motion blur along the image motion that the
   camera's velocity and the scene's depth give (``motion_field``), in one set of remaps;
2. light: vignetting, auto exposure and grey-world white balance that follow the scene slowly
   and jitter (``AutoExposure``), saturation;
3. sensor: a GRBG Bayer mosaic, shot and read noise on it (more with a higher analog gain, more
   in blue after white balance), 8-bit quantisation and bilinear demosaicing;
4. depth (``depth_model``): disparity noise and 1/8 px quantisation, a fixed-pattern error, no
   return in the projector's shadow, behind the IR camera's view of edges, on dark, grazing,
   shiny or metal surfaces and outside 0.5-4.5 m; registered to the RGB image (same pixels).

Random draws come from cv2's generator seeded per frame (``frame_seed``), so a frame depends
only on the world seed, the frame index and the frames before it (the AE/AWB state).
``reexpose`` applies the photometric steps (2-3, and a uniform motion blur) to an existing
image, e.g. a real Kinect frame, to make a second exposure of it.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import cv2
import numpy as np

from sos_py.common.camera import PinholeCamera
from sos_py.common.config import ConfigError, load_yaml

# colour filter layouts: channel (0 R, 1 G, 2 B) at rows/cols (even, even), (even, odd),
# (odd, even), (odd, odd), and the OpenCV code that demosaics them (OpenCV names a pattern by
# its second row, hence GRBG -> BayerGB)
BAYER = {"GRBG": ((1, 0, 2, 1), cv2.COLOR_BayerGB2RGB), "RGGB": ((0, 1, 1, 2), cv2.COLOR_BayerBG2RGB),
         "BGGR": ((2, 1, 1, 0), cv2.COLOR_BayerRG2RGB), "GBRG": ((1, 2, 0, 1), cv2.COLOR_BayerGR2RGB)}
_SITES = ((0, 0), (0, 1), (1, 0), (1, 1))


def _check(obj, ranges: dict) -> None:
    for name, (lo, hi) in ranges.items():
        vals = getattr(obj, name)
        for v in (vals if isinstance(vals, tuple) else (vals,)):
            if not (isinstance(v, (int, float)) and math.isfinite(v) and lo <= v <= hi):
                raise ConfigError(f"kinect.yaml {type(obj).SECTION}/{name} must be in [{lo}, {hi}], "
                                  f"got {vals}")


@dataclass(frozen=True)
class RgbParams:
    """The colour camera's effects (kinect.yaml ``kinect/rgb``; units and sources there)."""
    SECTION = "rgb"
    bayer: str
    lens_blur_px: float
    vignetting: float
    sensitivity: tuple
    read_noise_dn: float
    shot_noise_dn2: float
    exposure_max_s: float
    room_exposure: float
    analog_gain_max: float
    row_time_s: float
    ae_target_dn: float
    ae_time_constant_s: float
    ae_jitter: float
    awb_strength: float
    awb_time_constant_s: float
    awb_jitter: float

    def __post_init__(self):
        if self.bayer not in BAYER:
            raise ConfigError(f"kinect.yaml rgb/bayer must be one of {', '.join(BAYER)}, got {self.bayer!r}")
        if len(self.sensitivity) != 3:
            raise ConfigError(f"kinect.yaml rgb/sensitivity needs 3 values (R G B), got {self.sensitivity}")
        _check(self, {"lens_blur_px": (0, 5), "vignetting": (0, 1), "sensitivity": (0.05, 2),
                      "read_noise_dn": (0, 50), "shot_noise_dn2": (0, 5), "exposure_max_s": (0, 0.2),
                      "room_exposure": (0.01, 10), "analog_gain_max": (1, 64), "row_time_s": (0, 1e-3),
                      "ae_target_dn": (1, 250), "ae_time_constant_s": (0.001, 60), "ae_jitter": (0, 0.5),
                      "awb_strength": (0, 1), "awb_time_constant_s": (0.001, 60), "awb_jitter": (0, 0.5)})


@dataclass(frozen=True)
class DepthParams:
    """The depth camera's effects (kinect.yaml ``kinect/depth``; units and sources there)."""
    SECTION = "depth"
    disparity_focal_px: float
    baseline_m: float
    subpixel: int
    disparity_noise_px: float
    noise_correlation_px: tuple
    fixed_pattern_px: float
    fixed_pattern_scale_px: float
    projector_x_m: float
    ir_camera_x_m: float
    edge_jump: float
    edge_band_px: int
    edge_drop: float
    return_none: float
    return_full: float
    specular_cos: float
    hole_blob_px: float
    border_px: tuple
    materials: dict

    def __post_init__(self):
        if len(self.noise_correlation_px) != 2 or len(self.border_px) != 4:
            raise ConfigError("kinect.yaml depth/noise_correlation_px needs (x, y) and "
                              "depth/border_px (left, top, right, bottom)")
        if not self.return_none < self.return_full:
            raise ConfigError(f"kinect.yaml depth/return_none ({self.return_none}) must be below "
                              f"return_full ({self.return_full})")
        for name, v in self.materials.items():
            if len(v) != 2 or not (0 <= v[0] <= 2 and 0 <= v[1] <= 1):
                raise ConfigError(f"kinect.yaml depth/materials/{name} must be [albedo 0-2, gloss 0-1], got {v}")
        _check(self, {"disparity_focal_px": (50, 5000), "baseline_m": (0.01, 1), "subpixel": (1, 64),
                      "disparity_noise_px": (0, 5), "noise_correlation_px": (0, 20),
                      "fixed_pattern_px": (0, 5), "fixed_pattern_scale_px": (2, 1000),
                      "projector_x_m": (-0.5, 0.5), "ir_camera_x_m": (-0.5, 0.5), "edge_jump": (0.001, 1),
                      "edge_band_px": (0, 20), "edge_drop": (0, 1), "return_none": (0, 10),
                      "return_full": (0, 10), "specular_cos": (0, 1.01), "hole_blob_px": (0, 20),
                      "border_px": (0, 200)})

    def material(self, name: str) -> tuple[float, float]:
        if name not in self.materials:
            raise ConfigError(f"no IR material '{name}' in kinect.yaml depth/materials "
                              f"(known: {', '.join(sorted(self.materials))})")
        return tuple(self.materials[name])


@dataclass(frozen=True)
class KinectRealism:
    """Whether frames go through the realistic Kinect, and its parameters (all of them from
    kinect.yaml: ``from_yaml``; no defaults here, so there is one source of the values)."""
    enabled: bool
    device_seed: int
    distortion: tuple
    rgb: RgbParams
    depth: DepthParams

    def __post_init__(self):
        if len(self.distortion) != 5 or not all(math.isfinite(float(v)) for v in self.distortion):
            raise ConfigError(f"kinect.yaml distortion needs 5 finite values k1 k2 p1 p2 k3, got "
                              f"{self.distortion}")

    @property
    def D(self) -> np.ndarray:
        """camera_info.D of the published images: the lens' when enabled, zeros for the ideal camera."""
        return np.asarray(self.distortion if self.enabled else (0.0,) * 5, float)

    @classmethod
    def from_dict(cls, k: dict, enabled: bool | None = None) -> "KinectRealism":
        """From kinect.yaml's ``kinect`` mapping; unknown keys in rgb/depth are errors."""
        def section(kind, d):
            d = dict(d or {})
            names = {f.name for f in fields(kind)}
            bad, lack = sorted(set(d) - names), sorted(names - set(d))
            if bad or lack:
                raise ConfigError(f"kinect.yaml {kind.SECTION}: " + "; ".join(
                    ([f"unknown parameter(s) {', '.join(bad)}"] if bad else [])
                    + ([f"missing {', '.join(lack)}"] if lack else [])))
            for key, v in d.items():
                if isinstance(v, list):
                    d[key] = tuple(v)
            if "materials" in d:
                d["materials"] = {m: tuple(v) for m, v in d["materials"].items()}
            return kind(**d)
        missing = [n for n in ("realism", "device_seed", "distortion", "rgb", "depth") if n not in k]
        if missing:
            raise ConfigError(f"kinect.yaml kinect/ lacks {', '.join(missing)}")
        on = bool(k["realism"]) if enabled is None else bool(enabled)
        return cls(on, int(k["device_seed"]), tuple(float(v) for v in k["distortion"]),
                   section(RgbParams, k["rgb"]), section(DepthParams, k["depth"]))

    @classmethod
    def from_yaml(cls, enabled: bool | None = None) -> "KinectRealism":
        """catkin_ws_config/kinect.yaml; ``enabled`` overrides its ``realism`` switch."""
        return cls.from_dict(load_yaml("kinect.yaml")["kinect"], enabled)

    def with_enabled(self, on: bool) -> "KinectRealism":
        return replace(self, enabled=bool(on))


def camera_choice(value: str | None) -> bool | None:
    """--camera ideal|realistic (None: kinect.yaml's realism) -> the ``enabled`` override."""
    if value in (None, ""):
        return None
    if value not in ("ideal", "realistic"):
        raise ValueError(f"--camera must be 'ideal' or 'realistic', got {value!r}")
    return value == "realistic"


def add_camera_argument(ap) -> None:
    """The one switch on commands that render: --camera ideal|realistic (and --ideal-camera)."""
    ap.add_argument("--camera", choices=("ideal", "realistic"), default=None,
                    help="simulated Kinect: 'realistic' (noise, Bayer, AE/AWB, blur, rolling shutter, "
                    "distortion, Kinect depth) or 'ideal'; default: kinect.yaml's realism")
    ap.add_argument("--ideal-camera", dest="camera", action="store_const", const="ideal",
                    help="same as --camera ideal")


@dataclass(frozen=True)
class CameraMotion:
    """The camera's velocity w.r.t. the world during the exposure, in its optical frame."""
    linear: tuple = (0.0, 0.0, 0.0)    # m/s
    angular: tuple = (0.0, 0.0, 0.0)   # rad/s

    @property
    def moving(self) -> bool:
        return any(v != 0.0 for v in self.linear + self.angular)

    @classmethod
    def of_base(cls, v: float, w: float, T_base_optical: np.ndarray) -> "CameraMotion":
        """A diff-drive base moving at (v m/s, w rad/s) carrying the camera at T_base_optical."""
        p = T_base_optical[:3, 3]
        lin_b = np.array([v - w * p[1], w * p[0], 0.0])
        R_ob = T_base_optical[:3, :3].T
        return cls(tuple(float(x) for x in R_ob @ lin_b), tuple(float(x) for x in R_ob @ [0.0, 0.0, w]))


def frame_key(t: float) -> int:
    """The key of a frame's noise: its simulated time in ms (the same for whoever renders it)."""
    return int(round(t * 1000.0))


def frame_seed(world_seed: int, frame_index: int) -> int:
    """cv2's RNG seed for one frame (a 31-bit mix of the two, stable across runs)."""
    x = (int(world_seed) * 0x9E3779B1 + int(frame_index) * 0x85EBCA77 + 0x165667B1) & 0xFFFFFFFF
    x ^= x >> 15
    x = (x * 0x2C1B3C6D) & 0xFFFFFFFF
    return int(x ^ (x >> 12)) & 0x7FFFFFFF


# ---- geometry ------------------------------------------------------------------------------
def distortion_source_map(cam: PinholeCamera, D) -> tuple[np.ndarray, np.ndarray]:
    """For every pixel of the distorted image, the pinhole pixel it sees (float32 HxW maps for
    cv2.remap): the inverse of the plumb_bob model, as cv2.undistortPoints computes it."""
    H, W = cam.height, cam.width
    vv, uu = np.mgrid[0:H, 0:W].astype(np.float32)
    pts = np.stack([uu.ravel(), vv.ravel()], 1).reshape(-1, 1, 2)
    D = np.asarray(D, np.float64)
    if not D.any():
        return uu, vv
    crit = (cv2.TERM_CRITERIA_COUNT | cv2.TERM_CRITERIA_EPS, 40, 1e-7)
    und = cv2.undistortPointsIter(pts, cam.K, D, None, cam.K, crit).reshape(H, W, 2)
    return und[..., 0].astype(np.float32), und[..., 1].astype(np.float32)


def distort_points(uv: np.ndarray, cam: PinholeCamera, D) -> np.ndarray:
    """Pinhole pixels -> where the distorted image shows them (Nx2), as cv2.projectPoints."""
    uv = np.asarray(uv, float).reshape(-1, 2)
    rays = np.stack([(uv[:, 0] - cam.cx) / cam.fx, (uv[:, 1] - cam.cy) / cam.fy, np.ones(len(uv))], 1)
    out, _ = cv2.projectPoints(rays, np.zeros(3), np.zeros(3), cam.K, np.asarray(D, float))
    return out.reshape(-1, 2)


def motion_field(xn: np.ndarray, yn: np.ndarray, z: np.ndarray, cam: PinholeCamera,
                 motion: CameraMotion) -> tuple[np.ndarray, np.ndarray]:
    """Image velocity (px/s, u and v) of static scene points at normalised pinhole coordinates
    (xn, yn) and optical depth z while the camera moves (Longuet-Higgins & Prazdny 1980);
    z = inf contributes rotation only."""
    tx, ty, tz = (np.float32(v) for v in motion.linear)
    wx, wy, wz = (np.float32(v) for v in motion.angular)
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.where(np.isfinite(z) & (z > 0), 1.0 / z, 0.0).astype(np.float32)
    xy = xn * yn
    du = (-tx + xn * tz) * inv + xy * wx - (1 + xn * xn) * wy + yn * wz
    dv = (-ty + yn * tz) * inv + (1 + yn * yn) * wx - xy * wy - xn * wz
    return (np.float32(cam.fx) * du).astype(np.float32), (np.float32(cam.fy) * dv).astype(np.float32)


def vignette(xn: np.ndarray, yn: np.ndarray, strength: float) -> np.ndarray:
    """Relative illumination: the cos^4 law of the field angle, ``strength`` of it kept."""
    c4 = 1.0 / (1.0 + xn * xn + yn * yn) ** 2
    return (1.0 - strength * (1.0 - c4)).astype(np.float32)


# ---- photometric ---------------------------------------------------------------------------
def bayer_mosaic(rgb: np.ndarray, pattern: str) -> np.ndarray:
    """The raw frame a Bayer sensor records of ``rgb``: one channel per pixel (HxW, same dtype)."""
    lay, _ = BAYER[pattern]
    out = np.empty(rgb.shape[:2], rgb.dtype)
    for (i, j), ch in zip(_SITES, lay):
        out[i::2, j::2] = rgb[i::2, j::2, ch]
    return out


def site_map(values, shape: tuple[int, int], pattern: str) -> np.ndarray:
    """A HxW float32 map holding ``values[c]`` at every pixel whose filter is channel c."""
    lay, _ = BAYER[pattern]
    out = np.empty(shape, np.float32)
    for (i, j), ch in zip(_SITES, lay):
        out[i::2, j::2] = values[ch]
    return out


def demosaic(raw: np.ndarray, pattern: str) -> np.ndarray:
    """Bilinear demosaicing (libfreenect's method) of a uint8 Bayer frame -> HxWx3 RGB."""
    return cv2.cvtColor(raw, BAYER[pattern][1])


def channel_means(raw: np.ndarray, pattern: str, step: int = 4) -> np.ndarray:
    """Mean raw value of the R, G and B sites (every ``step``-th row and column pair)."""
    lay, _ = BAYER[pattern]
    s = 2 * step
    sums, counts = np.zeros(3), np.zeros(3)
    for (i, j), ch in zip(_SITES, lay):
        sums[ch] += float(raw[i::s, j::s].mean())
        counts[ch] += 1
    return sums / counts


@dataclass
class ExposureState:
    """Auto exposure and white balance of one frame."""
    gain: float           # exposure time / exposure_max x analog gain
    wb: np.ndarray        # R G B white-balance gains (G = 1)
    stamp: float          # s, when the frame was taken

    def exposure_s(self, p: RgbParams) -> float:
        return p.exposure_max_s * min(self.gain, 1.0)

    def analog_gain(self) -> float:
        return max(self.gain, 1.0)


class AutoExposure:
    """AE and grey-world AWB, history-free: a frame's settings are those settled on its own
    scene, off by a slow drift (the controller's lag and hunting: a smooth random function of
    time with the controllers' time constants, as big as three jitters) and a per-frame jitter.
    A frame thus depends on its scene and its time only, not on which frames were rendered
    before it (the lockstep ports render on demand, the simulator node every tick)."""

    def __init__(self, p: RgbParams, world_seed: int = 0):
        self.p = p
        rng = np.random.default_rng([int(world_seed), 0xAE])
        # 4 sinusoids per channel (exposure, WB red, WB blue), periods 2-9 time constants
        self._f = rng.uniform(1 / 9.0, 1 / 2.0, (3, 4)) / np.array(
            [[p.ae_time_constant_s], [p.awb_time_constant_s], [p.awb_time_constant_s]])
        self._phase = rng.uniform(0, 2 * math.pi, (3, 4))

    def _wb_target(self, raw_means: np.ndarray) -> np.ndarray:
        """The gains for the room's light (1 / sensitivity), times a grey-world correction of
        what is left, ``awb_strength`` of it (in log): a warm scene keeps part of its cast."""
        sens = np.asarray(self.p.sensitivity, float)
        m = np.maximum(raw_means, 1e-3) / sens
        grey = np.array([m[1] / m[0], 1.0, m[1] / m[2]]) ** self.p.awb_strength
        return sens[1] / sens * grey

    def drift(self, stamp: float) -> np.ndarray:
        """(log exposure, log WB red, log WB blue) offsets at ``stamp``: std 3 jitters each."""
        p = self.p
        amp = np.array([p.ae_jitter, p.awb_jitter, p.awb_jitter]) * 3.0 * math.sqrt(2.0 / 4)
        return amp * np.sin(2 * math.pi * self._f * stamp + self._phase).sum(axis=1)

    def at(self, raw_means_unit: np.ndarray, stamp: float, rng: np.random.Generator) -> ExposureState:
        """The settings of a frame taken at ``stamp`` of a scene with these raw channel means at
        unit gain."""
        p = self.p
        d = self.drift(stamp)
        jit = rng.standard_normal(4)
        wb = self._wb_target(raw_means_unit) * np.exp(np.array([d[1], 0.0, d[2]]) +
                                                      p.awb_jitter * jit[:3] * [1, 0, 1])
        mean_at_unit_gain = float((raw_means_unit * wb) @ [0.25, 0.5, 0.25])  # the mosaic's mix
        g = p.ae_target_dn / max(mean_at_unit_gain, 1e-3) * math.exp(d[0] + p.ae_jitter * jit[3])
        return ExposureState(float(np.clip(g, 1e-3, p.analog_gain_max)), wb, stamp)


def sensor_noise(raw: np.ndarray, p: RgbParams, analog_gain: float) -> np.ndarray:
    """Add shot and read noise (cv2's generator, seeded by the caller) to a float32 raw frame
    in place and return it: variance = shot x gain x signal + (read x gain)^2, in DN^2."""
    var = cv2.max(raw, 0.0) * np.float32(p.shot_noise_dn2 * analog_gain) + \
        np.float32((p.read_noise_dn * analog_gain) ** 2)
    n = np.empty(raw.shape, np.float32)
    cv2.randn(n, 0.0, 1.0)
    raw += n * cv2.sqrt(var)
    return raw


def expose(img: np.ndarray, site_gain: np.ndarray, wb_site: np.ndarray, p: RgbParams,
           analog_gain: float) -> tuple[np.ndarray, np.ndarray, float]:
    """The sensor's frame of a (geometrically final) uint8 RGB image: mosaic, gain (vignetting,
    channel response, exposure), noise, saturation, white balance, 8 bits, demosaicing.
    Returns (RGB uint8, raw channel means before white balance, output mean)."""
    raw = bayer_mosaic(img, p.bayer).astype(np.float32) * site_gain
    raw = cv2.min(sensor_noise(raw, p, analog_gain), 255.0)
    raw_means = channel_means(raw, p.bayer)
    out = cv2.convertScaleAbs(raw * wb_site)           # rounds and saturates to uint8
    return demosaic(out, p.bayer), raw_means, float(out[::4, ::4].mean())


def line_kernel(dx: float, dy: float) -> np.ndarray | None:
    """A normalised box kernel along (dx, dy) px (the blur of a uniform image motion)."""
    L = math.hypot(dx, dy)
    if L < 0.5:
        return None
    n = int(math.ceil(L)) | 1
    k = np.zeros((n, n), np.float32)
    c = (n - 1) / 2.0
    for t in np.linspace(-0.5, 0.5, 4 * n):
        x, y = c + t * dx, c + t * dy
        x0, y0 = int(math.floor(x)), int(math.floor(y))
        fx, fy = x - x0, y - y0
        for ix, iy, w in ((x0, y0, (1 - fx) * (1 - fy)), (x0 + 1, y0, fx * (1 - fy)),
                          (x0, y0 + 1, (1 - fx) * fy), (x0 + 1, y0 + 1, fx * fy)):
            if 0 <= ix < n and 0 <= iy < n:
                k[iy, ix] += w
    return k / k.sum()


def reexpose(rgb: np.ndarray, p: RgbParams, seed: int, blur_px=(0.0, 0.0), gain: float | None = None,
             wb=None, analog_gain: float = 1.0) -> tuple[np.ndarray, dict]:
    """A second exposure of an existing RGB frame (e.g. a real Kinect frame warped to another
    view): uniform motion blur of ``blur_px`` (dx, dy) over the exposure, an exposure change
    ``gain`` and white-balance change ``wb`` (R, G, B; drawn from the AE/AWB jitter when None),
    a new Bayer mosaic with its own shot and read noise, and demosaicing.
    Returns (uint8 RGB, the applied {gain, wb, blur_px})."""
    rgb = np.asarray(rgb)
    if rgb.ndim != 3 or rgb.shape[2] != 3 or rgb.dtype != np.uint8:
        raise ValueError(f"reexpose wants an HxWx3 uint8 RGB image, got {rgb.dtype} {rgb.shape}")
    rng = np.random.default_rng(seed)
    if gain is None:
        gain = float(math.exp(3 * p.ae_jitter * rng.standard_normal()))
    if wb is None:
        wb = np.exp(3 * p.awb_jitter * rng.standard_normal(3) * [1, 0, 1])
    wb = np.asarray(wb, float)
    k = line_kernel(*blur_px)
    img = cv2.filter2D(rgb, -1, k, borderType=cv2.BORDER_REFLECT) if k is not None else rgb
    # the image already holds a camera's colour balance: only the change multiplies it
    site_gain = site_map(np.full(3, gain), img.shape[:2], p.bayer)
    cv2.setRNGSeed(int(seed) & 0x7FFFFFFF)
    out, _, _ = expose(img, site_gain, site_map(wb, img.shape[:2], p.bayer), p, analog_gain)
    return out, {"gain": float(gain), "wb": [float(v) for v in wb], "blur_px": [float(v) for v in blur_px]}
