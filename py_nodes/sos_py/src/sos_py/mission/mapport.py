"""The mission's map on the OctoMap tool (sos_cpp ``octomap_mapper_tool serve``, driven through
a pipe by ``sos_py.nav.maptool``): the same OctoMap code and 2-D projection the ROS node
``octomap_mapper`` runs, offered with what ``SimPorts`` needs of a mapper:
``insert(cloud_opt, T_map_optical)``, ``mark_free_disc(x, y, r)`` and ``grid()``.

Clouds are inserted every ``stride``-th row and column (default 2: a quarter of the VGA points),
which keeps lockstep missions fast; the 5 cm voxels are still hit by several rays each at the
ranges that matter (measured in the module README)."""
from __future__ import annotations

import time
import weakref

import numpy as np

from sos_py.nav.grid import FREE, UNKNOWN, Grid

from .simports import PortError


class MapPortError(PortError):
    """The OctoMap tool is not built or failed; one sentence for the user."""


def _close(server):
    try:
        server.close()
    except Exception:  # noqa: BLE001 - a dead tool at exit has nothing left to close
        pass


class MapPort:
    """An OctoMap kept alive in one ``octomap_mapper_tool serve`` process per mission.

    ``mark_free_disc`` is kept on the Python side (a mask over the tool's fixed grid geometry):
    unknown cells under the robot's footprint are free, as ``Grid.with_free_disc`` says; a cell
    the map holds as occupied stays occupied."""

    def __init__(self, bounds, resolution: float = 0.05, max_range: float = 4.0,
                 floor_max_z: float = 0.025, stride: int = 2, tool: str | None = None):
        from sos_py.nav.maptool import MapServer, find_tool, map_options
        try:
            path = find_tool(tool)
        except FileNotFoundError as e:
            raise MapPortError(str(e)) from None
        if stride < 1:
            raise MapPortError(f"stride must be >= 1, got {stride}")
        self.stride = int(stride)
        self.tool = str(path)
        self.server = MapServer(path, map_options(resolution, max_range, floor_max_z, bounds))
        self._finalizer = weakref.finalize(self, _close, self.server)
        self.insert_ms: list[float] = []       # wall time per insert, pipe and projection included
        self.points: list[int] = []            # points sent per insert
        self._raw: Grid | None = None           # the tool's last projection
        self._free = None                       # cells forced free (robot footprints)
        self._grid: Grid | None = None          # cached result of grid() (SimPorts compares ids)
        self._send(np.zeros((0, 3), np.float32), np.zeros(3))   # the grid geometry, before any scan

    def _send(self, pts, origin):
        try:
            _, g = self.server.insert(pts, origin)
        except (RuntimeError, OSError) as e:
            raise MapPortError(str(e)) from None
        if self._free is None or self._free.shape != g.data.shape:
            self._free = np.zeros(g.data.shape, bool)
        self._raw = g
        self._grid = None

    def insert(self, cloud_opt: np.ndarray, T_map_optical: np.ndarray) -> None:
        """Insert an organized optical-frame cloud (H x W x 3, NaN = no return) seen from
        ``T_map_optical`` (4 x 4)."""
        s = self.stride
        pts = np.asarray(cloud_opt, np.float32)[::s, ::s].reshape(-1, 3)
        pts = pts[np.isfinite(pts).all(axis=1)]
        T = np.asarray(T_map_optical, float)
        if pts.size == 0:
            return
        W = pts @ T[:3, :3].T.astype(np.float32) + T[:3, 3].astype(np.float32)
        t0 = time.perf_counter()
        self._send(W, T[:3, 3])
        self.insert_ms.append(1000.0 * (time.perf_counter() - t0))
        self.points.append(len(W))

    def mark_free_disc(self, x: float, y: float, radius: float) -> None:
        self._free |= self._raw.cells_within(x, y, radius)
        self._grid = None

    def grid(self) -> Grid:
        if self._grid is None:
            d = self._raw.data.copy()
            d[self._free & (d == UNKNOWN)] = FREE
            self._grid = Grid(d, self._raw.resolution, self._raw.origin_x, self._raw.origin_y)
        return self._grid

    def close(self) -> None:
        self._finalizer()
