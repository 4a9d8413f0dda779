"""Pure functions of the simulated Kinect: GL matrices from a pinhole model, depth-buffer
conversion, the depth noise model and the organized point cloud. No PyBullet state here.
"""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from sos_py.common.camera import PinholeCamera
from sos_py.common.config import load_yaml

# OpenGL camera (x right, y up, z backwards) from the ROS optical frame (x right, y down, z fwd)
GL_FROM_OPTICAL = np.diag([1.0, -1.0, -1.0, 1.0])


@dataclass(frozen=True)
class KinectModel:
    """Depth sensor limits and noise (catkin_ws_config/kinect.yaml)."""
    depth_min: float = 0.5        # m, no return closer
    depth_max: float = 4.5        # m, no return farther (RGB still sees)
    noise_k: float = 0.0012       # sigma_z = k z^2, m
    quantization: float = 0.001   # m
    rate: float = 30.0            # Hz

    @classmethod
    def from_yaml(cls) -> "KinectModel":
        k = load_yaml("kinect.yaml")["kinect"]
        return cls(float(k["depth_min"]), float(k["depth_max"]), float(k["depth_noise_k"]),
                   float(k["depth_quantization"]), float(k.get("rate", 30.0)))


def gl_projection(cam: PinholeCamera, near: float, far: float) -> np.ndarray:
    """4x4 OpenGL projection reproducing ``cam`` exactly (pixel centres at integer u, v).

    Row 0 of the rendered image is the top (v = 0), as PyBullet returns it.
    """
    W, H = cam.width, cam.height
    P = np.zeros((4, 4))
    P[0, 0] = 2.0 * cam.fx / W
    P[0, 2] = -(2.0 * (cam.cx + 0.5) / W - 1.0)
    P[1, 1] = 2.0 * cam.fy / H
    P[1, 2] = 2.0 * (cam.cy + 0.5) / H - 1.0
    P[2, 2] = -(far + near) / (far - near)
    P[2, 3] = -2.0 * far * near / (far - near)
    P[3, 2] = -1.0
    return P


def gl_view(T_world_optical: np.ndarray) -> np.ndarray:
    """4x4 OpenGL view matrix (world -> GL camera) for an optical frame pose in the world."""
    return GL_FROM_OPTICAL @ np.linalg.inv(T_world_optical)


def gl_list(M: np.ndarray) -> list[float]:
    """Column-major flattening, as PyBullet expects matrices."""
    return [float(x) for x in np.asarray(M).T.reshape(-1)]


def depth_from_buffer(buf: np.ndarray, near: float, far: float) -> np.ndarray:
    """Optical-axis depth z (m) from an OpenGL depth buffer in [0, 1]; inf where nothing was drawn."""
    b = np.asarray(buf, dtype=np.float32)
    with np.errstate(divide="ignore"):
        z = np.float32(far * near) / (np.float32(far) - np.float32(far - near) * b)
    z[b >= 1.0 - 1e-7] = np.inf
    return z


def kinect_depth(true_z: np.ndarray, model: KinectModel, rng: np.random.Generator) -> np.ndarray:
    """What the Kinect reports for true depth ``true_z``: Gaussian noise with sigma k z^2,
    quantized to ``model.quantization``, NaN outside [depth_min, depth_max] (and where inf/NaN).
    """
    z = np.asarray(true_z, dtype=np.float32)
    valid = np.isfinite(z) & (z >= model.depth_min) & (z <= model.depth_max)
    out = np.full(z.shape, np.nan, dtype=np.float32)
    zv = z[valid]
    if model.noise_k > 0:
        zv = zv + rng.standard_normal(zv.shape, dtype=np.float32) * np.float32(model.noise_k) * zv * zv
    if model.quantization > 0:
        q = np.float32(model.quantization)
        zv = np.round(zv / q) * q
    out[valid] = zv
    return out


def organized_cloud(depth: np.ndarray, cam: PinholeCamera) -> np.ndarray:
    """HxWx3 float32 points in the optical frame from a depth image (NaN stays NaN)."""
    H, W = depth.shape
    u = (np.arange(W, dtype=np.float32) - cam.cx) / cam.fx
    v = (np.arange(H, dtype=np.float32) - cam.cy) / cam.fy
    z = depth.astype(np.float32)
    xyz = np.empty((H, W, 3), np.float32)
    xyz[..., 0] = u[None, :] * z
    xyz[..., 1] = v[:, None] * z
    xyz[..., 2] = z
    return xyz


def pack_rgb_float(rgb: np.ndarray) -> np.ndarray:
    """PCL's packed 'rgb' field: 0x00RRGGBB stored in the bits of a float32 (HxW)."""
    rgb = np.asarray(rgb, dtype=np.uint32)
    packed = (rgb[..., 0] << 16) | (rgb[..., 1] << 8) | rgb[..., 2]
    return packed.astype(np.uint32).view(np.float32)


def xyzrgb_cloud(depth: np.ndarray, rgb: np.ndarray, cam: PinholeCamera) -> np.ndarray:
    """Organized XYZRGB cloud as an HxW structured array (x, y, z, rgb float32; 16 bytes/point),
    laid out like PCL's PointXYZRGB so a PointCloud2 can be filled with ``.tobytes()``."""
    xyz = organized_cloud(depth, cam)
    H, W = depth.shape
    out = np.empty((H, W), dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "<f4")])
    out["x"], out["y"], out["z"] = xyz[..., 0], xyz[..., 1], xyz[..., 2]
    out["rgb"] = pack_rgb_float(rgb)
    return out


def write_pcd(path, cloud: np.ndarray) -> None:
    """Write an organized XYZRGB cloud (from ``xyzrgb_cloud``) as a binary PCD v0.7 file that
    PCL reads (``pcl::io::loadPCDFile<pcl::PointXYZRGB>``); NaN points are kept (organized)."""
    H, W = cloud.shape
    header = ("# .PCD v0.7 - written by sos_py.sim\nVERSION 0.7\nFIELDS x y z rgb\nSIZE 4 4 4 4\n"
              "TYPE F F F F\nCOUNT 1 1 1 1\n"
              f"WIDTH {W}\nHEIGHT {H}\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS {W * H}\nDATA binary\n")
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(np.ascontiguousarray(cloud).tobytes())


def read_pcd(path) -> np.ndarray:
    """Read back a binary PCD written by ``write_pcd`` (HxW structured x, y, z, rgb)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"DATA binary\n") + len(b"DATA binary\n")
    fields = dict(line.split(" ", 1) for line in data[:end].decode("ascii").splitlines()
                  if line and not line.startswith("#"))
    W, H = int(fields["WIDTH"]), int(fields["HEIGHT"])
    dt = np.dtype([("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "<f4")])
    return np.frombuffer(data[end:end + W * H * dt.itemsize], dtype=dt).reshape(H, W)
