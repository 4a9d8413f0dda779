"""Python side of the C++ mapping tool (octomap_mapper_tool from sos_cpp's map part): finds the
binary, writes scans in its format and drives its ``serve`` mode through a pipe, so the
benchmarks measure the same OctoMap code the ROS node runs."""
from __future__ import annotations

import json
import os
import shutil
import struct
import subprocess
from pathlib import Path

import numpy as np

from .grid import Grid

TOOL = "octomap_mapper_tool"


def find_tool(explicit: str | None = None) -> Path:
    """The tool binary: ``explicit``, $SOS_MAP_TOOL, the workspace's devel/install spaces, PATH."""
    if explicit:
        if Path(explicit).is_file() and os.access(explicit, os.X_OK):
            return Path(explicit)
        raise FileNotFoundError(f"{explicit} is not an executable {TOOL}")
    cands = [os.environ.get("SOS_MAP_TOOL")]
    try:
        from sos_py.common.config import workspace_root
        root = workspace_root()
        cands += [root / "devel" / "lib" / "sos_cpp" / TOOL, root / "install" / "lib" / "sos_cpp" / TOOL]
    except RuntimeError:
        pass
    for dev in os.environ.get("CMAKE_PREFIX_PATH", "").split(":"):
        if dev:
            cands.append(Path(dev) / "lib" / "sos_cpp" / TOOL)
    cands.append(shutil.which(TOOL))
    for c in cands:
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            return Path(c)
    raise FileNotFoundError(f"cannot find {TOOL} (build sos_cpp with catkin_make, or pass --tool "
                            f"PATH / set SOS_MAP_TOOL)")


def map_options(resolution=0.05, max_range=4.0, floor_max_z=0.025, bounds=None) -> list[str]:
    opts = ["--resolution", str(resolution), "--max-range", str(max_range),
            "--floor-max-z", str(floor_max_z)]
    if bounds is not None:
        opts += ["--bounds", *(str(float(b)) for b in bounds)]
    return opts


def frame_scan(frame, stride: int = 1) -> tuple[np.ndarray, np.ndarray]:
    """World-frame points (N, 3) float32 and the sensor origin of a simulator Frame."""
    pts = frame.cloud()[::stride, ::stride].reshape(-1, 3)
    T = frame.T_world_optical
    world = (pts @ T[:3, :3].T + T[:3, 3]).astype(np.float32)  # NaN rows stay NaN
    return world, T[:3, 3].astype(np.float32)


def write_scans(path, scans) -> None:
    """scans: iterable of (points (N, 3), origin (3,)) in the tool's SOSSCAN1 format."""
    with open(path, "wb") as f:
        f.write(b"SOSSCAN1")
        for pts, origin in scans:
            pts = np.ascontiguousarray(pts, dtype=np.float32).reshape(-1, 3)
            f.write(struct.pack("<I", len(pts)))
            f.write(np.asarray(origin, np.float32).tobytes())
            f.write(pts.tobytes())


def read_grid_header(line: bytes) -> tuple[int, int, float, float, float]:
    parts = line.split()
    if len(parts) != 6 or parts[0] != b"SOSGRID1":
        raise RuntimeError(f"{TOOL}: unexpected grid header {line[:80]!r}")
    return int(parts[1]), int(parts[2]), float(parts[3]), float(parts[4]), float(parts[5])


def read_grid_file(path) -> Grid:
    with open(path, "rb") as f:
        w, h, ox, oy, res = read_grid_header(f.readline())
        data = np.frombuffer(f.read(w * h), np.int8)
    return Grid.from_flat(data, w, h, res, ox, oy)


def run_batch(tool: Path, scans_path, options: list[str], grid_path=None, bt_path=None) -> dict:
    cmd = [str(tool), "batch", str(scans_path), *options]
    if grid_path:
        cmd += ["--grid", str(grid_path)]
    if bt_path:
        cmd += ["--bt", str(bt_path)]
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        raise RuntimeError(f"{TOOL} failed: {r.stderr.strip()}")
    return json.loads(r.stdout.strip().splitlines()[-1])


class MapServer:
    """The tool in ``serve`` mode: one OctoMap kept alive across scans."""

    def __init__(self, tool: Path, options: list[str]):
        self.proc = subprocess.Popen([str(tool), "serve", *options], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE)

    def insert(self, points: np.ndarray, origin) -> tuple[dict, Grid]:
        pts = np.ascontiguousarray(points, dtype=np.float32).reshape(-1, 3)
        try:
            self.proc.stdin.write(struct.pack("<I", len(pts)))
            self.proc.stdin.write(np.asarray(origin, np.float32).tobytes())
            self.proc.stdin.write(pts.tobytes())
            self.proc.stdin.flush()
            stats = json.loads(self.proc.stdout.readline())
            w, h, ox, oy, res = read_grid_header(self.proc.stdout.readline())
            data = np.frombuffer(self.proc.stdout.read(w * h), np.int8)
        except (BrokenPipeError, json.JSONDecodeError, ValueError) as e:
            err = self.proc.stderr.read().decode(errors="replace") if self.proc.poll() is not None else ""
            raise RuntimeError(f"{TOOL} serve failed: {err.strip() or e}") from e
        return stats, Grid.from_flat(data, w, h, res, ox, oy)

    def close(self) -> None:
        if self.proc.poll() is None:
            try:
                self.proc.stdin.write(struct.pack("<I", 0xFFFFFFFF))
                self.proc.stdin.close()
            except BrokenPipeError:
                pass
            self.proc.wait(timeout=10)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
