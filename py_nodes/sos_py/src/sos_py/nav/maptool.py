"""Python side of the C++ mapping tool (octomap_mapper_tool from sos_cpp's map part): finds the
binary, writes scans in its format and drives its ``serve`` mode through a pipe, so the
benchmarks measure the same OctoMap code and insertion path (gate, stride, transform, footprint;
sos_cpp::map::Mapper) the ROS node runs, with its parameters (config/octomap_mapper.yaml)."""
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


def map_options(resolution=None, max_range=None, floor_max_z=None, bounds=None, stride=None,
                params=None) -> list[str]:
    """Command-line options of the tool; None keeps the parameter file's value (``params``, by
    default the sos_cpp package's config/octomap_mapper.yaml, which the node loads too)."""
    opts = ["--params", str(params)] if params is not None else []
    for flag, v in (("--resolution", resolution), ("--max-range", max_range),
                    ("--floor-max-z", floor_max_z), ("--stride", stride)):
        if v is not None:
            opts += [flag, str(v)]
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


def _pose_text(T) -> str:
    """The 3 x 4 top of a 4 x 4 pose, row-major, at full precision."""
    return " ".join(repr(float(v)) for v in np.asarray(T, float)[:3, :4].ravel())


class MapServer:
    """The tool in ``serve`` mode: one map kept alive across requests (see the tool's header)."""

    def __init__(self, tool: Path, options: list[str]):
        self.proc = subprocess.Popen([str(tool), "serve", *options], stdin=subprocess.PIPE,
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE)

    def _request(self, line: str, payload: bytes = b"", grid: bool = True):
        try:
            self.proc.stdin.write(line.encode() + b"\n" + payload)
            self.proc.stdin.flush()
            stats = json.loads(self.proc.stdout.readline())
            if "error" in stats:
                raise RuntimeError(f"{TOOL} serve: {stats['error']}")
            if not grid:
                return stats, None
            w, h, ox, oy, res = read_grid_header(self.proc.stdout.readline())
            data = np.frombuffer(self.proc.stdout.read(w * h), np.int8)
        except (BrokenPipeError, json.JSONDecodeError, ValueError) as e:
            err = self.proc.stderr.read().decode(errors="replace") if self.proc.poll() is not None else ""
            raise RuntimeError(f"{TOOL} serve failed: {err.strip() or e}") from e
        return stats, Grid.from_flat(data, w, h, res, ox, oy)

    def insert(self, points: np.ndarray, origin) -> tuple[dict, Grid]:
        """A scan in the map frame (N x 3) from ``origin``: the OctoMap alone (benchmarks)."""
        pts = np.ascontiguousarray(points, dtype=np.float32).reshape(-1, 3)
        o = np.asarray(origin, np.float32)
        return self._request(f"scan {len(pts)} {float(o[0])!r} {float(o[1])!r} {float(o[2])!r}",
                             pts.tobytes())

    def insert_cloud(self, cloud_sensor: np.ndarray, T_map_sensor, T_map_base=None,
                     force: bool = False) -> tuple[dict, Grid]:
        """A sensor-frame cloud (H x W x 3 or N x 3, NaN = no return) through the node's path:
        the gate (unless ``force``), the stride, the transform, the footprint around the base."""
        c = np.asarray(cloud_sensor, np.float32)
        h, w = (c.shape[0], c.shape[1]) if c.ndim == 3 else (1, len(c))
        line = f"insert {w} {h} {'force' if force else 'gate'} {_pose_text(T_map_sensor)}"
        if T_map_base is not None:
            line += " " + _pose_text(T_map_base)
        return self._request(line, np.ascontiguousarray(c.reshape(-1, 3)).tobytes())

    def wants(self, T_map_base) -> bool:
        return bool(self._request(f"wants {_pose_text(T_map_base)}", grid=False)[0]["wants"])

    def free(self, x: float, y: float, radius: float) -> tuple[dict, Grid]:
        return self._request(f"free {float(x)!r} {float(y)!r} {float(radius)!r}")

    def grid(self) -> Grid:
        return self._request("grid")[1]

    def close(self) -> None:
        if self.proc.poll() is None:
            try:
                self.proc.stdin.write(b"quit\n")
                self.proc.stdin.close()
            except BrokenPipeError:
                pass
            self.proc.wait(timeout=10)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
