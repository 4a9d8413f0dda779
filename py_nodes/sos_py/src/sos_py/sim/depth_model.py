"""Kinect v1 depth as the device measures it, on the renderer's pinhole grid (ROS-free).

The Kinect triangulates a projected IR dot pattern seen by an IR camera beside the projector:
it measures a disparity d = f b / z, in 1/8 px steps, so the depth step and the noise grow with
z^2 (Khoshelham & Elberink 2012). A point gets no depth when the projector does not light it
(its shadow, left of near objects: the projector is right of the cameras), when the IR camera
does not see it (right of near objects, after registration to the RGB camera), near occlusion
edges, when too little IR comes back (dark, grazing, far, shiny or metal surfaces) or when a
glossy surface faces the camera (saturation). Random fields come from cv2's generator, which
the caller seeds per frame.
"""
from __future__ import annotations

import math

import cv2
import numpy as np

from sos_py.common.camera import PinholeCamera

from .camera_model import DepthParams


def correlated_normal(shape: tuple[int, int], sigma_xy, coarse: int = 1) -> np.ndarray:
    """A float32 field of unit-variance Gaussian noise smoothed by a Gaussian of (sx, sy) px;
    with ``coarse`` > 1 drawn on a grid that much coarser and interpolated (4x cheaper at 2;
    for fields correlated over a few pixels anyway)."""
    H, W = shape
    h, w = -(-H // coarse), -(-W // coarse)
    n = np.empty((h, w), np.float32)
    cv2.randn(n, 0.0, 1.0)
    sx, sy = (float(v) / coarse for v in sigma_xy)
    if sx > 0 or sy > 0:
        kx = cv2.getGaussianKernel(2 * int(math.ceil(3 * sx)) + 1, sx) if sx > 0 else np.ones((1, 1))
        ky = cv2.getGaussianKernel(2 * int(math.ceil(3 * sy)) + 1, sy) if sy > 0 else np.ones((1, 1))
        n = cv2.sepFilter2D(n, -1, kx, ky, borderType=cv2.BORDER_REFLECT)
    if coarse > 1:
        n = cv2.resize(n, (w * coarse, h * coarse), interpolation=cv2.INTER_LINEAR)[:H, :W]
    sd = float(n[::7, ::7].std())
    n *= np.float32(1.0 / max(sd, 1e-6))
    return n


def fixed_pattern(shape: tuple[int, int], p: DepthParams, seed: int) -> np.ndarray:
    """The sensor's own smooth disparity error (px), the same in every frame of one device
    (its features ``fixed_pattern_scale_px`` wide at 640 columns, as wide in the view at others)."""
    H, W = shape
    if p.fixed_pattern_px <= 0:
        return np.zeros(shape, np.float32)
    rng = np.random.default_rng(seed)
    s = p.fixed_pattern_scale_px * W / 640.0
    g = rng.standard_normal((int(H / s) + 3, int(W / s) + 3)).astype(np.float32)
    f = cv2.resize(g, (W, H), interpolation=cv2.INTER_CUBIC)
    f -= f.mean()
    return (f * np.float32(p.fixed_pattern_px / max(float(f.std()), 1e-6))).astype(np.float32)


def inverse_depth(z: np.ndarray) -> np.ndarray:
    """1 / z as float32, 0 where z is inf, NaN or not positive (nothing there)."""
    with np.errstate(divide="ignore", invalid="ignore"):
        inv = np.float32(1.0) / z.astype(np.float32)
    inv[~(inv > 0) | ~np.isfinite(inv)] = 0.0
    return inv


def disparity_depth(inv_z: np.ndarray, p: DepthParams, fixed: np.ndarray | None) -> np.ndarray:
    """Measured depth (float32 m, NaN where the disparity is not positive) for inverse depth
    ``inv_z``: disparity f b / z plus correlated noise and the fixed pattern, rounded to
    1/subpixel px."""
    fb = np.float32(p.disparity_focal_px * p.baseline_m)
    d = inv_z * fb
    if p.disparity_noise_px > 0:
        px = inv_z.shape[1] / 640.0   # the correlation is given in pixels at 640 columns
        d += correlated_normal(inv_z.shape, [c * px for c in p.noise_correlation_px], coarse=2) * \
            np.float32(p.disparity_noise_px)
    if fixed is not None:
        d += fixed
    q = np.float32(p.subpixel)
    d = np.rint(d * q) / q
    with np.errstate(divide="ignore", invalid="ignore"):
        out = fb / d
    out[~(d > 0)] = np.nan
    return out


def unseen_from(inv_z: np.ndarray, fx: float, x_m: float, eps_px: float = 0.1) -> np.ndarray:
    """Pixels a second viewpoint ``x_m`` to the right (+x, negative = left) of the camera does
    not see (inv_z = 1/z, 0 = nothing there). It sees pixel u at column u - fx x / z of the same
    row (rectified, a pure x offset): a point is hidden when a point on its far side in the
    image lands at or past it there (columns no longer in order), so a running minimum (or
    maximum) along the rows finds every hidden point."""
    H, W = inv_z.shape
    hidden = np.zeros((H, W), bool)
    if x_m == 0:
        return hidden
    up = np.arange(W, dtype=np.float32)[None, :] - inv_z * np.float32(fx * x_m)
    if x_m > 0:   # hidden by nearer points to its right, which move further left
        run = np.minimum.accumulate(up[:, ::-1], axis=1)[:, ::-1]
        np.greater(up[:, :-1], run[:, 1:] + np.float32(eps_px), out=hidden[:, :-1])
    else:
        run = np.maximum.accumulate(up, axis=1)
        np.less(up[:, 1:], run[:, :-1] - np.float32(eps_px), out=hidden[:, 1:])
    return hidden


def occlusion_edges(inv_z: np.ndarray, jump: float, band_px: int) -> np.ndarray:
    """Pixels within ``band_px`` of a depth jump larger than ``jump`` x z between neighbours
    (in inverse depth: |1/z1 - 1/z2| > jump x max(1/z1, 1/z2), nothing there counting as far)."""
    e = np.zeros(inv_z.shape, np.uint8)
    j = np.float32(jump)
    dx = np.abs(inv_z[:, 1:] - inv_z[:, :-1]) > j * np.maximum(inv_z[:, 1:], inv_z[:, :-1])
    dy = np.abs(inv_z[1:] - inv_z[:-1]) > j * np.maximum(inv_z[1:], inv_z[:-1])
    e[:, 1:] |= dx
    e[:, :-1] |= dx
    e[1:] |= dy
    e[:-1] |= dy
    k = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * band_px + 1, 2 * band_px + 1))
    return cv2.dilate(e, k) > 0


def incidence_cos(inv_z: np.ndarray, cam: PinholeCamera) -> np.ndarray:
    """|cos| of the angle between each pixel's ray and its surface's normal, from the gradient
    of the inverse depth (a plane n.P = d has 1/z = (n . ray) / d, linear in u and v); 1 where
    there is nothing."""
    h, w = inv_z.shape
    gu = np.zeros_like(inv_z)
    gv = np.zeros_like(inv_z)
    gu[:, 1:-1] = (inv_z[:, 2:] - inv_z[:, :-2]) * np.float32(0.5)
    gv[1:-1] = (inv_z[2:] - inv_z[:-2]) * np.float32(0.5)
    xn = ((np.arange(w, dtype=np.float32) - np.float32(cam.cx)) / np.float32(cam.fx))[None, :]
    yn = ((np.arange(h, dtype=np.float32) - np.float32(cam.cy)) / np.float32(cam.fy))[:, None]
    A = gu * np.float32(cam.fx)          # n / d, up to the ray's components
    B = gv * np.float32(cam.fy)
    C = inv_z - xn * A - yn * B
    with np.errstate(divide="ignore", invalid="ignore"):
        c = inv_z / (np.sqrt(A * A + B * B + C * C) * np.sqrt(np.float32(1) + xn * xn + yn * yn))
    return np.where((inv_z > 0) & np.isfinite(c), np.minimum(c, 1.0), 1.0).astype(np.float32)


def weak_return(zs: np.ndarray, lum: np.ndarray, albedo: np.ndarray, gloss: np.ndarray,
                cos_i: np.ndarray, blobs: np.ndarray, p: DepthParams) -> np.ndarray:
    """Where too little IR comes back (or a glossy surface faces the camera), all on one
    (coarse) grid: return = albedo x (0.5 + 0.5 visible grey) x (1 - gloss) x cos / z^2; no
    depth below return_none, always depth above return_full, holes in blobs between."""
    with np.errstate(divide="ignore", invalid="ignore"):
        r = albedo * (0.5 + 0.5 * lum) * (1.0 - gloss) * cos_i / (zs * zs)
    r = np.where(np.isfinite(r), r, 0.0).astype(np.float32)
    p_hole = np.clip((p.return_full - r) / (p.return_full - p.return_none), 0.0, 1.0)
    u = 1.0 / (1.0 + np.exp(np.float32(-1.702) * blobs))   # ~ uniform, in blobs (``blobs``: N(0, 1))
    hole = u < p_hole
    hole |= (gloss > 0.2) & (cos_i > p.specular_cos)
    return hole


def material_maps(seg: np.ndarray, lut: dict, step: int = 2) -> tuple[np.ndarray, np.ndarray]:
    """IR (albedo, gloss) per pixel of seg[::step, ::step] from ``lut`` {label: (albedo, gloss)}
    (labels not in it: matte)."""
    s = seg[::step, ::step]
    lo = min(int(s.min()), min(lut, default=0), 0)
    hi = max(int(s.max()), max(lut, default=0))
    a = np.ones(hi - lo + 1, np.float32)
    g = np.zeros(hi - lo + 1, np.float32)
    for lab, (al, gl) in lut.items():
        a[lab - lo], g[lab - lo] = al, gl
    return a[s - lo], g[s - lo]


def kinect_depth(z: np.ndarray, rgb: np.ndarray, seg: np.ndarray, materials: dict,
                 cam: PinholeCamera, p: DepthParams, depth_min: float, depth_max: float,
                 fixed: np.ndarray | None) -> np.ndarray:
    """The Kinect's depth image (float32 m, NaN = no return) of true optical depth ``z`` on the
    pinhole grid, before registration's distortion and borders (KinectCamera does those).
    Values are per pixel; where returns are lost is decided on every second pixel (the
    device's depth has about half the RGB's lateral resolution, Khoshelham & Elberink 2012)."""
    inv_z = inverse_depth(z)
    out = disparity_depth(inv_z, p, fixed)
    # the device searches a limited disparity range: the limits apply to what it measures
    np.putmask(out, ~((out >= depth_min) & (out <= depth_max)), np.float32(np.nan))
    h, w = z.shape[0] // 2, z.shape[1] // 2   # every second pixel (nearest: what [::2, ::2] picks)
    half = [cv2.resize(a, (w, h), interpolation=cv2.INTER_NEAREST) for a in (z, inv_z, rgb, seg)]
    lost = lost_returns(*half, materials, cam.scaled(0.5), p)
    lost = cv2.resize(lost.view(np.uint8), (z.shape[1], z.shape[0]), interpolation=cv2.INTER_NEAREST)
    np.putmask(out, lost.view(bool), np.float32(np.nan))
    return out


def lost_returns(z: np.ndarray, inv_z: np.ndarray, rgb: np.ndarray, seg: np.ndarray, materials: dict,
                 cam: PinholeCamera, p: DepthParams) -> np.ndarray:
    """Where the Kinect returns no depth (bool, on the grid of ``z``, ``cam`` its camera): the
    projector's shadow, points the IR camera does not see, occlusion edges (in blobs) and weak
    or saturated IR returns."""
    px = cam.width / 640.0   # the parameters' pixels are full-resolution pixels
    lost = unseen_from(inv_z, cam.fx, p.projector_x_m)
    lost |= unseen_from(inv_z, cam.fx, p.ir_camera_x_m)
    blobs = correlated_normal(z.shape, (p.hole_blob_px * px,) * 2)
    if p.edge_band_px > 0 and p.edge_drop > 0:
        band = max(1, int(round(p.edge_band_px * px)))
        lost |= occlusion_edges(inv_z, p.edge_jump, band) & (blobs < _probit(p.edge_drop))
    cos_i = incidence_cos(inv_z, cam)
    albedo, gloss = material_maps(seg, materials, 1)
    lum = cv2.cvtColor(rgb, cv2.COLOR_RGB2GRAY).astype(np.float32) * np.float32(1 / 255.0)
    lost |= weak_return(z, lum, albedo, gloss, cos_i, blobs, p)
    return lost


def _probit(prob: float) -> float:
    """x with P(N(0,1) < x) = prob (the logistic approximation used for the hole fields)."""
    prob = min(max(prob, 1e-6), 1 - 1e-6)
    return math.log(prob / (1 - prob)) / 1.702
