"""The mission's map on the OctoMap tool (sos_cpp ``octomap_mapper_tool serve``, driven through
a pipe by ``sos_py.nav.maptool``): the ``octomap_mapper`` node's insertion path
(sos_cpp::map::Mapper) and parameters (``config/octomap_mapper.yaml``), offered as what a
lockstep port needs of a mapper. No map logic here:

* ``wants(T_map_sensor, T_map_base)``: would a cloud taken now be inserted? (the insertion gate:
  the base moved 0.3 m or turned 0.35 rad since the last inserted cloud) -- ask before rendering;
* ``insert(cloud_sensor, T_map_sensor, T_map_base)``: a sensor-frame cloud through the gate, every
  2nd row and column, into the map frame, and the robot's footprint marked free (0.3 m at the
  first cloud, 0.2 m at each);
* ``grid()``: the projection with the footprint cells free.

``insert(cloud, T)`` without a base pose and ``mark_free_disc`` are the former interface (no
gate, footprint marked by the caller), kept until SimPorts calls the one above."""
from __future__ import annotations

import time
import weakref

import numpy as np

from sos_py.nav.grid import Grid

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

    ``bounds`` (x0, y0, x1, y1) fix the grid (None: the parameter file's, as the node); other arguments override the parameter file
    (``params``, default the sos_cpp package's config/octomap_mapper.yaml) when given."""

    def __init__(self, bounds=None, resolution: float | None = None, max_range: float | None = None,
                 floor_max_z: float | None = None, stride: int | None = None, tool: str | None = None,
                 params=None):
        from sos_py.nav.maptool import MapServer, find_tool, map_options
        try:
            path = find_tool(tool)
        except FileNotFoundError as e:
            raise MapPortError(str(e)) from None
        if stride is not None and stride < 1:
            raise MapPortError(f"stride must be >= 1, got {stride}")
        self.tool = str(path)
        self.server = MapServer(path, map_options(resolution, max_range, floor_max_z, bounds, stride, params))
        self._finalizer = weakref.finalize(self, _close, self.server)
        self.insert_ms: list[float] = []       # wall time per inserted cloud, pipe and projection included
        self.points: list[int] = []            # points the stride kept per inserted cloud
        self._grid: Grid = self._call(self.server.grid)   # the tool's last projection (SimPorts compares ids)

    @staticmethod
    def _call(fn):
        try:
            return fn()
        except (RuntimeError, OSError) as e:
            raise MapPortError(str(e)) from None

    def wants(self, T_map_sensor, T_map_base=None) -> bool:
        """Would a cloud seen from ``T_map_sensor`` with the base at ``T_map_base`` (4 x 4, map
        frame) be inserted? The gate follows the base (the sensor when no base is given)."""
        return self._call(lambda: self.server.wants(T_map_sensor if T_map_base is None else T_map_base))

    def insert(self, cloud_sensor: np.ndarray, T_map_sensor: np.ndarray, T_map_base=None) -> bool:
        """Insert an organized sensor-frame cloud (H x W x 3, NaN = no return) seen from
        ``T_map_sensor`` with the base at ``T_map_base``; True when the gate let it in. Without
        ``T_map_base`` (the former interface) the cloud is inserted whatever the gate says and no
        footprint is marked."""
        cloud = np.asarray(cloud_sensor, np.float32)
        if T_map_base is None and not np.isfinite(cloud).all(axis=-1).any():
            return False                       # the former interface skipped clouds without returns
        t0 = time.perf_counter()
        stats, g = self._call(lambda: self.server.insert_cloud(cloud, T_map_sensor, T_map_base,
                                                               force=T_map_base is None))
        if not stats["inserted"]:
            return False
        self.insert_ms.append(1000.0 * (time.perf_counter() - t0))
        self.points.append(int(stats["points"]))
        self._grid = g
        return True

    def mark_free_disc(self, x: float, y: float, radius: float) -> None:
        """The former interface: unknown cells within ``radius`` of (x, y) are free from now on."""
        self._grid = self._call(lambda: self.server.free(x, y, radius))[1]

    def grid(self) -> Grid:
        return self._grid

    def close(self) -> None:
        self._finalizer()
