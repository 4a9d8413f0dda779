"""``KinectCamera``: the realistic Kinect applied to every rendered frame (see camera_model.py
for the steps and kinect.yaml for the parameters and their sources)."""
from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np

from sos_py.common.camera import PinholeCamera

from . import camera_model as cm
from .depth_model import fixed_pattern, kinect_depth

MAX_BLUR_STAGES = 5   # motion blur: up to 2^5 = 32 samples over the exposure ...
SAMPLE_PX = 3.0       # ... at most 3 px apart at the fastest pixel (looks the same as 1 px apart)


@dataclass
class SensorFrame:
    """What the Kinect publishes for one rendered frame, all on the distorted (raw) pixel grid:
    rgb, registered depth, and the truth resampled to the same pixels."""
    rgb: np.ndarray         # HxWx3 uint8
    depth: np.ndarray       # HxW float32 m, NaN = no return
    true_depth: np.ndarray  # HxW float32 m, inf = nothing hit
    seg: np.ndarray         # HxW int32
    exposure: cm.ExposureState


def exposure_remap(img: np.ndarray, mx: np.ndarray, my: np.ndarray, fu: np.ndarray, fv: np.ndarray,
                   row_t: np.ndarray, exposure_s: float, grid) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The image the sensor integrates: pixel q sees, at time s of its row's exposure, the
    pinhole image at (mx, my)(q) - flow(q) s; rows start ``row_t`` apart (rolling shutter).
    The exposure's 2^n samples are summed by n doublings (each a remap by 2^j sample steps),
    so a blur of L px costs log2(L / SAMPLE_PX) remaps. Returns (image, source maps at
    mid-exposure)."""
    speed = float(np.sqrt((fu * fu + fv * fv).max()))
    L = speed * exposure_s / SAMPLE_PX
    n = 0 if L < 0.75 else min(MAX_BLUR_STAGES, int(math.ceil(math.log2(L))))
    dt = exposure_s / (1 << n)
    mid_x, mid_y = mx - fu * row_t, my - fv * row_t
    s0 = -exposure_s / 2 + dt / 2
    out = cv2.remap(img, cv2.scaleAdd(fu, -s0, mid_x), cv2.scaleAdd(fv, -s0, mid_y), cv2.INTER_LINEAR,
                    borderMode=cv2.BORDER_REPLICATE)
    gx, gy = grid
    for j in range(n):
        tau = -dt * (1 << j)
        sh = cv2.remap(out, cv2.scaleAdd(fu, tau, gx), cv2.scaleAdd(fv, tau, gy), cv2.INTER_LINEAR,
                       borderMode=cv2.BORDER_REPLICATE)
        out = cv2.addWeighted(out, 0.5, sh, 0.5, 0.0)
    return out, mid_x, mid_y


def nearest_index(mx: np.ndarray, my: np.ndarray) -> np.ndarray:
    """Flat index of the pinhole pixel nearest to each map position (clamped to the image)."""
    H, W = mx.shape
    ix = np.clip(np.rint(mx), 0, W - 1).astype(np.int32)
    iy = np.clip(np.rint(my), 0, H - 1).astype(np.int32)
    return (iy * W + ix).ravel()


def gather(a: np.ndarray, idx: np.ndarray) -> np.ndarray:
    """``a`` resampled at the flat indices ``idx`` (nearest neighbour), same shape."""
    return np.take(a.ravel(), idx).reshape(a.shape)


class KinectCamera:
    """The realistic Kinect of one world: lens and sensor geometry (cached), this device's fixed
    pattern, the auto exposure state and a frame counter for the per-frame seeds."""

    def __init__(self, cam: PinholeCamera, realism: cm.KinectRealism, depth_min: float,
                 depth_max: float, world_seed: int = 0, rate_hz: float = 30.0):
        self.cam, self.r = cam, realism
        self.depth_range = (float(depth_min), float(depth_max))
        self.world_seed = int(world_seed)
        p = realism.rgb
        H, W = cam.height, cam.width
        self.mx, self.my = cm.distortion_source_map(cam, realism.distortion)
        self.idx0 = nearest_index(self.mx, self.my)
        xn = ((self.mx - np.float32(cam.cx)) / np.float32(cam.fx)).astype(np.float32)
        yn = ((self.my - np.float32(cam.cy)) / np.float32(cam.fy)).astype(np.float32)
        self.xn2, self.yn2 = xn[::2, ::2].copy(), yn[::2, ::2].copy()   # the motion field's grid
        self.idx2 = self.idx0.reshape(H, W)[::2, ::2].ravel().copy()
        vig = cm.vignette(xn, yn, p.vignetting)
        self.response = cm.site_map(p.sensitivity, (H, W), p.bayer) * vig * np.float32(p.room_exposure)
        # AE's look at the scene: every 4th pixel, mosaicked again on that grid (response[::4, ::4]
        # would hold the G sites' response only and hide the channels' sensitivities from AWB)
        sub = vig[::4, ::4]
        self.response_sub = cm.site_map(p.sensitivity, sub.shape, p.bayer) * sub * np.float32(p.room_exposure)
        self.row_t = ((np.arange(H, dtype=np.float32) - (H - 1) / 2) * np.float32(p.row_time_s))[:, None]
        self.grid = tuple(g.astype(np.float32) for g in np.meshgrid(np.arange(W), np.arange(H)))
        self.fixed = fixed_pattern((H, W), realism.depth, realism.device_seed)
        self.ae = cm.AutoExposure(p, world_seed)

    def process(self, rgb: np.ndarray, z: np.ndarray, seg: np.ndarray, stamp: float,
                motion: cm.CameraMotion = cm.CameraMotion(), materials: dict | None = None) -> SensorFrame:
        """One rendered frame (pinhole rgb, optical z, labels) -> what the Kinect publishes."""
        if rgb.shape[:2] != (self.cam.height, self.cam.width):
            raise ValueError(f"KinectCamera for {self.cam.width}x{self.cam.height} got a "
                             f"{rgb.shape[1]}x{rgb.shape[0]} frame")
        p = self.r.rgb
        seed = cm.frame_seed(self.world_seed, cm.frame_key(stamp))    # the frame's time, not its count
        rng = np.random.default_rng(seed)
        cv2.setRNGSeed(seed)
        depth_pin = kinect_depth(z, rgb, seg, materials or {}, self.cam, self.r.depth, *self.depth_range,
                                 self.fixed)
        img = cv2.GaussianBlur(rgb, (0, 0), p.lens_blur_px) if p.lens_blur_px > 0 else rgb
        state = self.ae.at(self._unit_means(img), stamp, rng)
        idx = self.idx0
        exp_s = state.exposure_s(p)
        if motion.moving and (exp_s > 0 or p.row_time_s > 0):
            fu, fv = self._flow(z, motion)
            img, mid_x, mid_y = exposure_remap(img, self.mx, self.my, fu, fv, self.row_t, exp_s, self.grid)
            idx = nearest_index(mid_x, mid_y)
        else:
            img = cv2.remap(img, self.mx, self.my, cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
        H, W = z.shape
        gain = self.response * np.float32(state.gain)
        out, _, _ = cm.expose(img, gain, cm.site_map(state.wb, (H, W), p.bayer), p,
                                             state.analog_gain())
        depth = gather(depth_pin, idx)
        left, top, right, bottom = (int(round(b * W / 640.0)) for b in self.r.depth.border_px)
        depth[:top], depth[H - bottom:], depth[:, :left], depth[:, W - right:] = np.nan, np.nan, np.nan, np.nan
        return SensorFrame(out, depth, gather(z, idx), gather(seg, idx), state)

    def _flow(self, z: np.ndarray, motion: cm.CameraMotion) -> tuple[np.ndarray, np.ndarray]:
        """Image motion (px/s) at every sensor pixel, computed on every second pixel (it is
        smooth but at depth edges, where a pixel's blur mixes both sides anyway)."""
        H, W = z.shape
        z2 = np.take(z.ravel(), self.idx2).reshape(self.xn2.shape)
        fu, fv = cm.motion_field(self.xn2, self.yn2, z2, self.cam, motion)
        return (cv2.resize(fu, (W, H), interpolation=cv2.INTER_LINEAR),
                cv2.resize(fv, (W, H), interpolation=cv2.INTER_LINEAR))

    def _unit_means(self, img: np.ndarray) -> np.ndarray:
        """Raw channel means of the scene at unit gain (every 4th pixel: the mosaic's pattern
        repeats every 2), what AE and AWB settle on."""
        raw = cm.bayer_mosaic(img[::4, ::4], self.r.rgb.bayer).astype(np.float32) * self.response_sub
        return cm.channel_means(raw, self.r.rgb.bayer, step=1)
