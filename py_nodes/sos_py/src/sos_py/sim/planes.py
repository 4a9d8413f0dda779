"""Exact rendering of the room's large planes (floor, walls, ceiling) by homography warps.

TinyRenderer costs about 0.3 us per covered pixel, so a floor and walls that fill the image
would cap the simulator near 10 frames/s. A textured plane seen by a pinhole camera is a
homography of its texture, which OpenCV warps in a few milliseconds; the small objects and the
furniture are still rendered by TinyRenderer and composited by depth (z-buffer). The floor
uses a small mip pyramid chosen per pixel footprint, so far floor does not alias into noise.
"""
from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np

from sos_py.common.camera import PinholeCamera


@dataclass
class TexturedPlane:
    """A rectangle ``origin + a e_u + b e_v`` (0 <= a <= size_u, 0 <= b <= size_v), its texture
    covering ``metres_per_px`` per texel (tiled when ``wrap``), a light map over the whole
    rectangle (optional, multiplies the texture) and the segmentation label it writes."""
    origin: np.ndarray
    e_u: np.ndarray
    e_v: np.ndarray
    size_u: float
    size_v: float
    texture: np.ndarray
    metres_per_px: float
    label: int
    wrap: bool = True
    shade: float = 1.0
    lightmap: np.ndarray | None = None  # float32 HxW over the rectangle (rows along v)
    pyramid: list = field(default_factory=list)
    max_level: int = 5

    def __post_init__(self):
        self.origin = np.asarray(self.origin, float)
        self.e_u = np.asarray(self.e_u, float)
        self.e_v = np.asarray(self.e_v, float)
        self.normal = np.cross(self.e_u, self.e_v)
        lv = [self.texture]
        while len(lv) <= self.max_level and min(lv[-1].shape[:2]) >= 16:
            lv.append(cv2.pyrDown(lv[-1]))
        self.pyramid = lv


class PlaneRenderer:
    """Renders a list of TexturedPlane into rgb, depth (optical z) and a label image.

    Visibility comes from the planes' polygons projected into the image (the camera is inside
    the convex room, so they do not overlap); depth is the exact plane depth per pixel.
    """

    def __init__(self, planes: list[TexturedPlane]):
        self.planes = planes

    def render(self, cam: PinholeCamera, T_world_optical: np.ndarray):
        W, H = cam.width, cam.height
        R = T_world_optical[:3, :3]
        C = T_world_optical[:3, 3]
        M = R @ np.linalg.inv(cam.K)  # pixel (u, v, 1) -> world ray whose optical z is 1
        T_ow = np.linalg.inv(T_world_optical)
        idx = np.full((H, W), 255, np.uint8)
        coef = np.zeros((len(self.planes) + 1, 4), np.float32)
        coef[-1] = (np.inf, 0, 0, 1)  # "no plane": z = inf
        rois = []
        for i, pl in enumerate(self.planes):
            poly = _clip_frustum(_corners(pl) @ T_ow[:3, :3].T + T_ow[:3, 3], cam)
            if len(poly) < 3:
                rois.append(None)
                continue
            uv = np.stack([cam.fx * poly[:, 0] / poly[:, 2] + cam.cx,
                           cam.fy * poly[:, 1] / poly[:, 2] + cam.cy], axis=1)
            pts = np.round(uv * 16).astype(np.int32)
            cv2.fillConvexPoly(idx, pts, i, lineType=cv2.LINE_8, shift=4)
            cv2.polylines(idx, [pts], True, i, 1, lineType=cv2.LINE_8, shift=4)  # close seams
            nM = pl.normal @ M
            coef[i] = (float(pl.normal @ (pl.origin - C)), nM[0], nM[1], nM[2])
            x0, y0 = np.floor(uv.min(axis=0)).astype(int) - 1
            x1, y1 = np.ceil(uv.max(axis=0)).astype(int) + 2
            x0, y0, x1, y1 = max(x0, 0), max(y0, 0), min(x1, W), min(y1, H)
            rois.append((x0, y0, x1, y1) if x1 > x0 and y1 > y0 else None)
        lab = idx.astype(np.int16)
        lab[idx == 255] = len(self.planes)
        c = coef[lab]
        us = np.arange(W, dtype=np.float32)[None, :]
        vs = np.arange(H, dtype=np.float32)[:, None]
        with np.errstate(divide="ignore", invalid="ignore"):
            z = c[..., 0] / (c[..., 1] * us + c[..., 2] * vs + c[..., 3])
        z[~(z > 0)] = np.inf
        rgb = np.zeros((H, W, 3), np.uint8)
        labels = np.array([pl.label for pl in self.planes] + [0], np.int32)
        label = labels[lab]
        for i, (pl, roi) in enumerate(zip(self.planes, rois)):
            if roi is None:
                continue
            x0, y0, x1, y1 = roi
            m = lab[y0:y1, x0:x1] == i
            if not m.any():
                continue
            nM = coef[i, 1:].astype(np.float64)
            num = float(coef[i, 0])
            Ha = (pl.e_u @ (C - pl.origin)) * nM + num * (pl.e_u @ M)
            Hb = (pl.e_v @ (C - pl.origin)) * nM + num * (pl.e_v @ M)
            Hab = np.stack([Ha, Hb, nM]) @ _shift(x0, y0)  # ROI pixel -> [a, b, 1] * den
            colour = self._texture(pl, Hab, z[y0:y1, x0:x1], cam, R, x0, y0, x1 - x0, y1 - y0)
            if pl.lightmap is not None:
                colour = _apply_lightmap(colour, pl, Hab)
            np.copyto(rgb[y0:y1, x0:x1], colour, where=m[..., None])
        return rgb, z, label

    def _texture(self, pl: TexturedPlane, Hab, z, cam, R, x0, y0, w, h):
        """Warp the texture over the ROI, picking the mip level per row by the pixel footprint."""
        nlev = len(pl.pyramid)
        out = np.empty((h, w, 3), np.uint8)
        border = cv2.BORDER_WRAP if pl.wrap else cv2.BORDER_REPLICATE
        if nlev == 1 or h < 2:
            lev = np.zeros(h, int)
        else:
            # footprint (m per pixel) along the ROI's middle column: range / f / |cos(incidence)|
            col = w // 2
            zc = z[:, col].astype(np.float64)
            rays = np.stack([np.full(h, (x0 + col - cam.cx) / cam.fx),
                             (np.arange(y0, y0 + h) - cam.cy) / cam.fy, np.ones(h)], axis=1)
            rw = rays @ R.T
            norm = np.linalg.norm(rw, axis=1)
            cosi = np.abs(rw @ pl.normal) / norm
            with np.errstate(divide="ignore", invalid="ignore"):
                fp = zc * norm / cam.fx / np.maximum(cosi, 0.05)
                lev = np.floor(np.log2(np.maximum(fp / pl.metres_per_px, 1.0)) * 0.7)
            lev = np.where(np.isfinite(lev), lev, nlev - 1).clip(0, nlev - 1).astype(int)
        k = 0
        while k < h:
            L = lev[k]
            e = k
            while e < h and lev[e] == L:
                e += 1
            tex = pl.pyramid[L]
            th, tw = tex.shape[:2]
            S = np.array([[tw / (pl.texture.shape[1] * pl.metres_per_px), 0, -0.5],
                          [0, th / (pl.texture.shape[0] * pl.metres_per_px), -0.5], [0, 0, 1]])
            out[k:e] = cv2.warpPerspective(tex, S @ Hab @ _shift(0, k), (w, e - k),
                                           flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                                           borderMode=border)
            k = e
        if pl.shade != 1.0:
            out = cv2.convertScaleAbs(out, alpha=pl.shade)
        return out


def _apply_lightmap(colour: np.ndarray, pl: TexturedPlane, Hab: np.ndarray, sub: int = 4):
    """Multiply by the plane's (smooth) light map, warped at 1/sub resolution then upsampled."""
    h, w = colour.shape[:2]
    lh, lw = pl.lightmap.shape
    S = np.array([[lw / pl.size_u, 0, -0.5], [0, lh / pl.size_v, -0.5], [0, 0, 1]])
    # small-image pixel (x', y') sits at ROI pixel (sub x' + (sub-1)/2, ...)
    D = np.array([[sub, 0, (sub - 1) / 2], [0, sub, (sub - 1) / 2], [0, 0, 1.0]])
    ws, hs = max(1, (w + sub - 1) // sub), max(1, (h + sub - 1) // sub)
    lm = cv2.warpPerspective(pl.lightmap, S @ Hab @ D, (ws, hs),
                             flags=cv2.INTER_LINEAR | cv2.WARP_INVERSE_MAP,
                             borderMode=cv2.BORDER_REPLICATE)
    lm = cv2.resize(lm, (ws * sub, hs * sub), interpolation=cv2.INTER_LINEAR)[:h, :w]
    lm8 = cv2.convertScaleAbs(lm, alpha=200.0)  # 200 = 1.0, so up to 1.27x brighter
    return cv2.multiply(colour, cv2.merge([lm8, lm8, lm8]), scale=1.0 / 200.0)


def _corners(pl: TexturedPlane) -> np.ndarray:
    o, u, v = pl.origin, pl.e_u * pl.size_u, pl.e_v * pl.size_v
    return np.array([o, o + u, o + u + v, o + v])


def _clip_frustum(poly: np.ndarray, cam: PinholeCamera, znear: float = 1e-3,
                  margin_px: float = 2.0) -> np.ndarray:
    """Clip a convex polygon (Nx3, optical frame) to the view frustum (a little wider than the
    image), so its projection stays inside the image (Sutherland-Hodgman, one plane at a time)."""
    lo_u = (-margin_px - cam.cx) / cam.fx
    hi_u = (cam.width - 1 + margin_px - cam.cx) / cam.fx
    lo_v = (-margin_px - cam.cy) / cam.fy
    hi_v = (cam.height - 1 + margin_px - cam.cy) / cam.fy
    # half-spaces n . p + d >= 0
    planes = [((0, 0, 1), -znear), ((1, 0, -lo_u), 0.0), ((-1, 0, hi_u), 0.0),
              ((0, 1, -lo_v), 0.0), ((0, -1, hi_v), 0.0)]
    for n, d in planes:
        if len(poly) == 0:
            break
        n = np.asarray(n, float)
        s = poly @ n + d
        out = []
        for k in range(len(poly)):
            a, b = poly[k], poly[(k + 1) % len(poly)]
            sa, sb = s[k], s[(k + 1) % len(poly)]
            if sa >= 0:
                out.append(a)
            if (sa >= 0) != (sb >= 0):
                out.append(a + (sa / (sa - sb)) * (b - a))
        poly = np.array(out).reshape(-1, 3)
    return poly


def _shift(x0: float, y0: float) -> np.ndarray:
    return np.array([[1.0, 0, float(x0)], [0, 1.0, float(y0)], [0, 0, 1.0]])
