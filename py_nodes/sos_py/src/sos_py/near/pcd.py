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


def _lzf_decompress(src: bytes, size: int) -> bytes:
    """LZF (liblzf), as PCD ``binary_compressed`` stores its data."""
    out = bytearray()
    i, n = 0, len(src)
    while i < n:
        ctrl = src[i]
        i += 1
        if ctrl < 32:                      # literal run of ctrl + 1 bytes
            out += src[i:i + ctrl + 1]
            i += ctrl + 1
            continue
        length = ctrl >> 5
        if length == 7:
            length += src[i]
            i += 1
        ref = len(out) - ((ctrl & 0x1F) << 8) - src[i] - 1
        i += 1
        length += 2
        if ref < 0:
            raise ValueError("corrupt LZF data")
        if ref + length <= len(out):       # no overlap: one slice
            out += out[ref:ref + length]
        else:                              # overlapping back-reference repeats a pattern
            for k in range(length):
                out.append(out[ref + k])
    if len(out) != size:
        raise ValueError(f"LZF gave {len(out)} bytes, the header says {size}")
    return bytes(out)


def read_pcd(path: str | Path) -> tuple[np.ndarray, np.ndarray]:
    """x y z and colour of a PCD file (ascii, binary or binary_compressed; rgb or rgba field).

    Returns (HxWx3 float32 xyz with NaN where there is no point, HxWx3 uint8 RGB); an
    unorganised cloud comes back as 1xN. Raises ValueError with one sentence when it cannot.
    """
    path = Path(path)
    with open(path, "rb") as f:
        raw = f.read()
    head: dict[str, list[str]] = {}
    pos = 0
    while pos < len(raw):
        end = raw.find(b"\n", pos)
        if end < 0:
            raise ValueError(f"{path}: PCD header without DATA line")
        line = raw[pos:end].decode("ascii", errors="replace").strip()
        pos = end + 1
        if line and not line.startswith("#"):
            key, *vals = line.split()
            head[key.upper()] = vals
            if key.upper() == "DATA":
                break
    try:
        fields, sizes, types = head["FIELDS"], [int(s) for s in head["SIZE"]], head["TYPE"]
        counts = [int(c) for c in head.get("COUNT", ["1"] * len(fields))]
        width, height = int(head["WIDTH"][0]), int(head.get("HEIGHT", ["1"])[0])
        mode = head["DATA"][0]
    except (KeyError, ValueError, IndexError) as e:
        raise ValueError(f"{path}: not a PCD header ({e})") from None
    if not {"x", "y", "z"} <= set(fields):
        raise ValueError(f"{path} has no x y z fields")
    n = width * height
    kinds = {("F", 4): "<f4", ("F", 8): "<f8", ("U", 1): "u1", ("U", 2): "<u2", ("U", 4): "<u4",
             ("I", 1): "i1", ("I", 2): "<i2", ("I", 4): "<i4"}
    dt = [(name, kinds[(t, s)], (c,)) if c > 1 else (name, kinds[(t, s)])
          for name, t, s, c in zip(fields, types, sizes, counts)]
    dt = [(f"_{k}" if d[0] == "_" else d[0],) + d[1:] for k, d in enumerate(dt)]  # PCL pads with "_"
    dtype = np.dtype(dt)
    body = raw[pos:]
    if mode == "ascii":
        vals = np.loadtxt(body.decode().splitlines(), dtype=np.float64, ndmin=2)
        data = np.zeros(n, dtype)
        col = 0
        for name in dtype.names:
            c = dtype[name].shape[0] if dtype[name].shape else 1
            data[name] = vals[:, col] if c == 1 else vals[:, col:col + c]
            col += c
    elif mode == "binary":
        data = np.frombuffer(body, dtype, n)
    elif mode == "binary_compressed":
        import struct
        comp, size = struct.unpack("<II", body[:8])
        buf = _lzf_decompress(body[8:8 + comp], size)
        data = np.zeros(n, dtype)
        off = 0
        for name in dtype.names:    # column-major: all x, then all y, ...
            fdt = dtype[name]
            nbytes = fdt.itemsize * n
            data[name] = np.frombuffer(buf, fdt.base, n * max(1, int(np.prod(fdt.shape))),
                                       off).reshape(data[name].shape)
            off += nbytes
    else:
        raise ValueError(f"{path}: unknown PCD DATA mode {mode}")
    xyz = np.stack([data["x"], data["y"], data["z"]], -1).astype(np.float32).reshape(height, width, 3)
    cname = "rgb" if "rgb" in fields else "rgba" if "rgba" in fields else None
    if cname is None:
        rgb = np.zeros((height, width, 3), np.uint8)
    else:
        v = np.ascontiguousarray(data[cname]).view(np.uint32) if data[cname].dtype.kind == "f" \
            else data[cname].astype(np.uint32)
        rgb = np.stack([(v >> 16) & 255, (v >> 8) & 255, v & 255], -1).astype(np.uint8)
        rgb = rgb.reshape(height, width, 3)
    return xyz, rgb
