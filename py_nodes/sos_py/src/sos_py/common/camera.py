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


# ---- lens distortion: rectification as image_proc does it ------------------------------------
# camera_info.distortion_model -> the number of coefficients OpenCV's model reads from D
DISTORTION_MODELS = {"plumb_bob": 5, "rational_polynomial": 8}


class DistortionError(ValueError):
    """A camera_info D that cannot be this camera's (wrong length, not finite, folds the image)."""


def distortion_coefficients(D, model: str | None = None) -> np.ndarray:
    """camera_info.D as OpenCV's coefficient vector; zeros (or an empty D) mean no distortion.

    Raises DistortionError naming what is wrong: a model other than plumb_bob (5 values) or
    rational_polynomial (8), a length that fits neither, a value that is not finite."""
    d = np.asarray([] if D is None else D, dtype=float).ravel()
    if model not in (None, "") and model not in DISTORTION_MODELS:
        raise DistortionError(f"distortion model '{model}' is not supported (plumb_bob or "
                              "rational_polynomial; image_proc would need its own rectifier)")
    if d.size == 0 or not d.any():
        return np.zeros(5)
    want = DISTORTION_MODELS.get(model) if model else None
    if (want is not None and d.size != want) or (want is None and d.size not in (5, 8)):
        raise DistortionError(f"camera_info D has {d.size} values; "
                              + (f"{model} needs {want}" if want else
                                 "plumb_bob needs 5 (k1 k2 p1 p2 k3), rational_polynomial 8"))
    if not np.isfinite(d).all():
        raise DistortionError(f"camera_info D is not finite: {d.tolist()}")
    return d


def projection_intrinsics(P) -> np.ndarray:
    """The 3x3 intrinsics of camera_info's P: its 12 values as the message holds them (row-major
    3x4), a 3x4 or a 3x3 matrix.  Raises DistortionError for anything else."""
    a = np.asarray(P, dtype=float)
    if a.size not in (9, 12) or not np.isfinite(a).all():
        raise DistortionError(f"camera_info P must be 12 finite values (3x4) or a 3x3 matrix, got "
                              f"{a.size} values")
    return a.reshape(3, -1)[:, :3]


class Rectifier:
    """image_proc's rectification of one camera: ``cv2.initUndistortRectifyMap(K, D, R = I, P,
    size, CV_16SC2)`` once, then ``cv2.remap`` per image, bilinear for colour and nearest for
    depth and labels (pixels whose source lies outside the raw image become 0).  The rectified
    images are pinhole images of the camera ``rectified`` (P's intrinsics; P defaults to K, as
    the openni driver publishes it).  ``identity`` when D is zero: images pass unchanged.

    The constructor checks that D can belong to this image (``DistortionError``): the map must
    not fold the image (rectified pixels keep their order), must keep ``min_valid`` of the
    rectified image inside the raw one, and must not stretch or shrink the image locally by
    more than ``max_scale`` -- a lens whose D says otherwise is another camera's calibration or
    a broken one."""

    def __init__(self, cam: PinholeCamera, D, P: np.ndarray | None = None, model: str | None = None,
                 min_valid: float = 0.6, max_scale: float = 3.0):
        self.camera = cam
        self.D = distortion_coefficients(D, model)
        Pm = projection_intrinsics(P) if P is not None else cam.K
        self.rectified = PinholeCamera(cam.width, cam.height, float(Pm[0, 0]), float(Pm[1, 1]),
                                       float(Pm[0, 2]), float(Pm[1, 2]))
        self.identity = not self.D.any() and np.allclose(Pm, cam.K)
        self.valid = None
        if self.identity:
            return
        import cv2

        size = (cam.width, cam.height)
        self.map1, self.map2 = cv2.initUndistortRectifyMap(cam.K, self.D, np.eye(3), Pm, size,
                                                           cv2.CV_16SC2)
        self.valid = cv2.remap(np.full((cam.height, cam.width), 255, np.uint8), self.map1,
                               self.map2, cv2.INTER_NEAREST) > 0
        self._check(min_valid, max_scale)

    def _check(self, min_valid: float, max_scale: float) -> None:
        import cv2

        frac = float(self.valid.mean())
        if frac < min_valid:
            raise DistortionError(f"rectifying with D = {np.round(self.D, 4).tolist()} leaves "
                                  f"{frac:.0%} of the {self.camera.width}x{self.camera.height} "
                                  f"image (< {min_valid:.0%}): D does not match this image")
        mx, my = cv2.convertMaps(self.map1, self.map2, cv2.CV_32FC1)
        step = 8      # the map's Jacobian on a coarse grid of the valid rectified pixels
        ax, ay = mx[::step, ::step], my[::step, ::step]
        dxu, dyu = np.diff(ax, axis=1)[:-1] / step, np.diff(ay, axis=1)[:-1] / step
        dxv, dyv = np.diff(ax, axis=0)[:, :-1] / step, np.diff(ay, axis=0)[:, :-1] / step
        det = dxu * dyv - dxv * dyu
        ok = self.valid[::step, ::step][:-1, :-1]
        if not ok.any():
            raise DistortionError("D maps no rectified pixel into the image")
        det = det[ok]
        if det.min() <= 0:
            raise DistortionError(f"D = {np.round(self.D, 4).tolist()} folds the image over "
                                  f"itself (the distortion is not monotonic within the "
                                  f"{self.camera.width}x{self.camera.height} view): not this "
                                  "camera's calibration")
        if det.max() > max_scale ** 2 or det.min() < max_scale ** -2:
            raise DistortionError(f"D = {np.round(self.D, 4).tolist()} stretches the image "
                                  f"locally by {np.sqrt(det.max()):.2f}..{np.sqrt(det.min()):.2f} "
                                  f"(beyond {max_scale:.1f}x): not this camera's calibration")

    def _remap(self, img: np.ndarray, interpolation) -> np.ndarray:
        import cv2

        if self.identity:
            return img
        if img.shape[:2] != (self.camera.height, self.camera.width):
            raise DistortionError(f"rectifier for {self.camera.width}x{self.camera.height} got a "
                                  f"{img.shape[1]}x{img.shape[0]} image")
        return cv2.remap(img, self.map1, self.map2, interpolation, borderMode=cv2.BORDER_CONSTANT,
                         borderValue=0)

    def image(self, img: np.ndarray) -> np.ndarray:
        """A colour or grey image, bilinear (image_proc's image_rect_color)."""
        import cv2
        return self._remap(img, cv2.INTER_LINEAR)

    def depth(self, depth: np.ndarray) -> np.ndarray:
        """A depth image (m or mm), nearest neighbour so no depth is invented across edges;
        outside the raw image 0 (no return, as image_proc's depth rectification)."""
        import cv2
        return self._remap(depth, cv2.INTER_NEAREST)

    def labels(self, labels: np.ndarray) -> np.ndarray:
        """A label image (e.g. the simulator's segmentation), nearest neighbour."""
        import cv2
        return self._remap(labels, cv2.INTER_NEAREST)

    def raw_points(self, uv: np.ndarray) -> np.ndarray:
        """Rectified pixels -> where the raw image shows them (Nx2)."""
        import cv2
        uv = np.asarray(uv, float).reshape(-1, 2)
        if self.identity or len(uv) == 0:
            return uv.copy()
        r = self.rectified
        rays = np.stack([(uv[:, 0] - r.cx) / r.fx, (uv[:, 1] - r.cy) / r.fy, np.ones(len(uv))], 1)
        out, _ = cv2.projectPoints(rays, np.zeros(3), np.zeros(3), self.camera.K, self.D)
        return out.reshape(-1, 2)

    def rectified_points(self, uv: np.ndarray) -> np.ndarray:
        """Raw pixels -> rectified pixels (Nx2), as cv2.undistortPoints with P."""
        import cv2
        uv = np.asarray(uv, float).reshape(-1, 2)
        if self.identity or len(uv) == 0:
            return uv.copy()
        out = cv2.undistortPoints(uv.reshape(-1, 1, 2), self.camera.K, self.D, None,
                                  self.rectified.K)
        return out.reshape(-1, 2)


_RECTIFIERS: dict = {}


def rectifier(cam: PinholeCamera, D, P=None, model: str | None = None) -> Rectifier:
    """The Rectifier of (camera, D, P), made once per process (maps cost ~20 ms)."""
    key = (cam, tuple(np.asarray([] if D is None else D, float).ravel()),
           None if P is None else tuple(np.asarray(P, float).ravel()), model)
    r = _RECTIFIERS.get(key)
    if r is None:
        if len(_RECTIFIERS) > 8:
            _RECTIFIERS.clear()
        r = _RECTIFIERS[key] = Rectifier(cam, D, P, model)
    return r


def rectify(img: np.ndarray, cam: PinholeCamera, D, kind: str = "rgb", P=None,
            model: str | None = None) -> np.ndarray:
    """THE rectification (image_proc's): ``kind`` 'rgb' (bilinear) or 'depth'/'labels'
    (nearest).  Everything that shares pixels with the floor detector (its input, ``./sos
    segment``, the far guess's crops, scoring) rectifies through this function."""
    r = rectifier(cam, D, P, model)
    if kind == "rgb":
        return r.image(img)
    if kind in ("depth", "labels"):
        return r.depth(img)
    raise ValueError(f"rectify: kind must be 'rgb', 'depth' or 'labels', got {kind!r}")
