"""Where to go when nothing is promising: a look around at the start, a finite step towards an
unresolved blob (002 III step 5), else the closest frontier (000 4.4) -- of the map, or, in the
coverage phase, of the floor the camera has not yet seen from near enough."""
from __future__ import annotations

import math

from .phases import Phase


class Exploration:
    def __init__(self, m):
        self.m = m
        self.stepped: dict[int, int] = {}      # blob id -> finite steps taken towards it
        self.step_target: int | None = None     # the unresolved blob the last finite step went for
        self._explorer = None
        self._coverage = None                   # floor the camera saw from near enough (nav.coverage)
        self._views_seen = 0

    def step(self, blobs) -> bool:
        """One exploration move; False when there is nowhere left to go."""
        pose = self.m.ports.robot_pose()    # where this exploration move began
        return self.step_towards_unresolved(blobs, pose) or self.frontier(pose)

    def unresolved(self, blobs, pose) -> list:
        """(distance, blob) of the blobs seen too few times or only from far, still possible."""
        m, out = self.m, []
        for b in blobs:
            bb = m.beliefs.of(b.id)
            if bb.found or bb.checked or self.stepped.get(b.id, 0) >= 2:
                continue
            if b.n_views >= m.p.unresolved_views and b.distance_m < 3.5:
                continue
            if m.strategy.uses_far_guess and b.eps and max(m.beliefs.ep(b, q) for q in m.remaining) < 0.05:
                continue
            d = math.hypot(b.x - pose[0], b.y - pose[1])
            if d > 2.5:
                out.append((d, b))
        return out

    def step_towards_unresolved(self, blobs, pose) -> bool:
        m = self.m
        unresolved = self.unresolved(blobs, pose)
        if not unresolved:
            return False
        # keep stepping towards the last target while it is unresolved: the closest one changes
        # with every step, and the robot zig-zagged between two
        last = [t for t in unresolved if t[1].id == self.step_target]
        d, b = last[0] if last else min(unresolved, key=lambda t: t[0])
        self.step_target = b.id
        self.stepped[b.id] = self.stepped.get(b.id, 0) + 1
        s = min(m.p.step_m, d - 2.0)
        ux, uy = (b.x - pose[0]) / d, (b.y - pose[1]) / d
        goal = (pose[0] + s * ux, pose[1] + s * uy, math.atan2(uy, ux))
        m.emit("explore", f"nothing promising: a {s:.1f} m step towards unresolved object "
               f"{b.id} ({d:.1f} m away)", goal=list(goal))
        before = m.ports.distance_travelled()
        nav = m.ports.navigate_to(goal, m.stop)
        return nav.ok or m.ports.distance_travelled() - before > 0.2

    def frontier(self, pose) -> bool:
        from sos_py.nav.explore import Explorer
        m = self.m
        if self._explorer is None:
            self._explorer = Explorer()
        self._explorer.mark_visited(pose[0], pose[1])
        grid, covered = m.ports.grid(), ""
        if Phase.COVERAGE in m.phases and grid is not None:
            grid, covered = self._uncovered(grid)
        goal = None
        # the depth shadows behind small objects are frontiers too; a search skips them until
        # nothing longer is left (then they may hide an object after all)
        for n in (m.p.frontier_min_cells, min(8, m.p.frontier_min_cells)):
            self._explorer.params.min_size = n
            goal, _ = self._explorer.next_goal(grid, pose)
            if goal is not None:
                break
        if goal is None:
            return False
        m.emit("explore", f"closest frontier: view pose ({goal.x:.2f}, {goal.y:.2f}){covered}",
               goal=[goal.x, goal.y, goal.yaw])
        m.ports.navigate_to((goal.x, goal.y, goal.yaw), m.stop)
        return True   # the explorer blacklists the frontier: the next call picks another

    def _uncovered(self, grid):
        """The map with the floor the camera saw from within ``coverage_range_m`` as unknown
        no more: the map is free as far as depth reaches, a search covers only what it saw near."""
        from sos_py.nav.coverage import CoverageParams, SearchCoverage
        if self._coverage is None:
            self._coverage = SearchCoverage(CoverageParams(range_m=self.m.p.coverage_range_m))
        views = self.m.ports.views()
        self._coverage.add_views(grid, views[self._views_seen:])
        self._views_seen = len(views)
        return (self._coverage.masked(grid),
                f" ({self._coverage.fraction(grid):.0%} of the free floor searched)")

    def look_around(self) -> None:
        """A turn on the spot before the first decision: the far detector sees the whole room
        around the start for no path length (the camera sees 57 degrees of it at a time). Six
        headings with a short drive along each (the floor segmenter needs parallax); the hexagon
        ends at the start, on the start heading. Its order is a measured choice: the mission
        README's figures table names the variants tried."""
        m = self.m
        x, y, yaw = m.ports.robot_pose()
        m.emit("explore", "looking around from the start", look_around=True)
        s = m.p.look_around_step_m
        for k in range(6):
            if m.stop():
                return
            h = yaw + (k + 1) * math.pi / 3.0
            x, y = x + s * math.cos(h), y + s * math.sin(h)
            m.ports.navigate_to((x, y, h), m.stop)
