"""PCD files as PCL reads them: binary x y z rgb, with the camera pose in VIEWPOINT."""
from __future__ import annotations

from pathlib import Path

import numpy as np


def rotation_to_quaternion(R: np.ndarray) -> tuple[float, float, float, float]:
    """(w, x, y, z) of a 3x3 rotation matrix."""
    R = np.asarray(R, dtype=float)
    t = np.trace(R)
    if t > 0:
        s = 0.5 / np.sqrt(t + 1.0)
        return 0.25 / s, (R[2, 1] - R[1, 2]) * s, (R[0, 2] - R[2, 0]) * s, (R[1, 0] - R[0, 1]) * s
    i = int(np.argmax(np.diag(R)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * np.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
    q = np.empty(4)
    q[0] = (R[k, j] - R[j, k]) / s
    q[1 + i] = 0.25 * s
    q[1 + j] = (R[j, i] + R[i, j]) / s
    q[1 + k] = (R[k, i] + R[i, k]) / s
    return tuple(float(v) for v in q)


def pack_rgb(rgb: np.ndarray) -> np.ndarray:
    """Nx3 uint8 -> PCL's packed float 'rgb' (0x00RRGGBB in the float's bits)."""
    c = np.asarray(rgb, dtype=np.uint32).reshape(-1, 3)
    return ((c[:, 0] << 16) | (c[:, 1] << 8) | c[:, 2]).astype(np.uint32).view(np.float32)


def write_pcd(path: str | Path, xyz: np.ndarray, rgb: np.ndarray,
              T_world_sensor: np.ndarray | None = None) -> None:
    """Write Nx3 points (sensor frame, NaN rows dropped) and Nx3 uint8 colours as a binary PCD.

    ``T_world_sensor`` (4x4) goes into VIEWPOINT, where PCL keeps the sensor pose.
    """
    xyz = np.asarray(xyz, dtype=np.float32).reshape(-1, 3)
    rgb = np.asarray(rgb, dtype=np.uint8).reshape(-1, 3)
    if len(xyz) != len(rgb):
        raise ValueError(f"{len(xyz)} points but {len(rgb)} colours")
    keep = np.isfinite(xyz).all(axis=1)
    xyz, rgb = xyz[keep], rgb[keep]
    data = np.empty(len(xyz), dtype=[("x", "<f4"), ("y", "<f4"), ("z", "<f4"), ("rgb", "<f4")])
    data["x"], data["y"], data["z"] = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    data["rgb"] = pack_rgb(rgb)
    T = np.eye(4) if T_world_sensor is None else np.asarray(T_world_sensor, dtype=float)
    w, x, y, z = rotation_to_quaternion(T[:3, :3])
    tx, ty, tz = T[:3, 3]
    header = (
        "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\nFIELDS x y z rgb\n"
        "SIZE 4 4 4 4\nTYPE F F F F\nCOUNT 1 1 1 1\n"
        f"WIDTH {len(data)}\nHEIGHT 1\n"
        f"VIEWPOINT {tx:.6f} {ty:.6f} {tz:.6f} {w:.8f} {x:.8f} {y:.8f} {z:.8f}\n"
        f"POINTS {len(data)}\nDATA binary\n")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as f:
        f.write(header.encode("ascii"))
        f.write(data.tobytes())


def read_pcd_header(path: str | Path) -> dict[str, str]:
    """The header lines of a PCD file as a dict (FIELDS, POINTS, VIEWPOINT, DATA, ...)."""
    out: dict[str, str] = {}
    with open(path, "rb") as f:
        for raw in f:
            line = raw.decode("ascii", errors="replace").strip()
            if not line or line.startswith("#"):
                continue
            key, _, value = line.partition(" ")
            out[key] = value
            if key == "DATA":
                break
    return out
