"""Arena generator: a room with walls, a floor type, optional furniture and small objects.

All coordinates are in the *world* frame, which is the odometry frame at start: the robot
starts at ``robot_start`` (by default the origin, facing +x) and the room is the rectangle
``origin .. origin + room``. An arena is a plain dataclass with a JSON round trip, so a world
file fixes a benchmark trial.
"""
from __future__ import annotations

import json
import math
from dataclasses import asdict, dataclass, field, replace
from pathlib import Path

import numpy as np

from . import textures
from .kinematics import Obstacle
from .objects import LIBRARY, get_class

ARENA_VERSION = 1
DEFAULT_QUERIES = ("shampoo_bottle", "cookie_pack", "tool_pack")  # the papers' SB, RC, BP

FURNITURE_SIZES = {  # (depth x, width y, height z) in metres
    "table": (0.8, 1.2, 0.75),
    "cabinet": (0.45, 1.0, 0.9),
    "shelf": (0.35, 1.2, 1.8),
    "sofa": (0.9, 2.0, 0.8),
    "chair": (0.45, 0.45, 0.9),
}


@dataclass
class PlacedObject:
    id: int
    class_name: str
    x: float
    y: float
    yaw: float
    role: str = "clutter"   # 'query', 'distractor' (a look-alike of a query) or 'clutter'


@dataclass
class Furniture:
    kind: str
    x: float
    y: float
    yaw: float
    size: tuple = (0.5, 0.5, 0.5)

    def obstacle(self) -> Obstacle:
        return Obstacle(self.x, self.y, self.yaw, self.size[0] / 2, self.size[1] / 2, self.kind)


@dataclass
class Arena:
    seed: int
    room: tuple = (12.0, 7.0)        # m, x by y
    origin: tuple = (-1.0, -3.5)     # world position of the room's (min x, min y) corner
    wall_height: float = 2.5
    floor_type: str = "wood"
    objects: list = field(default_factory=list)
    furniture: list = field(default_factory=list)
    queries: tuple = DEFAULT_QUERIES
    robot_start: tuple = (0.0, 0.0, 0.0)
    version: int = ARENA_VERSION

    # ---- geometry ----------------------------------------------------------------------
    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """(xmin, ymin, xmax, ymax) of the room in the world frame."""
        x0, y0 = self.origin
        return x0, y0, x0 + self.room[0], y0 + self.room[1]

    def wall_obstacles(self, thickness: float = 0.2) -> list[Obstacle]:
        x0, y0, x1, y1 = self.bounds
        t = thickness / 2
        cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
        hx, hy = (x1 - x0) / 2 + thickness, (y1 - y0) / 2 + thickness
        return [Obstacle(x0 - t, cy, 0.0, t, hy, "wall"), Obstacle(x1 + t, cy, 0.0, t, hy, "wall"),
                Obstacle(cx, y0 - t, 0.0, hx, t, "wall"), Obstacle(cx, y1 + t, 0.0, hx, t, "wall")]

    def obstacles(self) -> list[Obstacle]:
        return self.wall_obstacles() + [f.obstacle() for f in self.furniture]

    def object_by_id(self, oid: int) -> PlacedObject:
        for o in self.objects:
            if o.id == oid:
                return o
        raise KeyError(f"no object with id {oid}")

    def with_object(self, class_name: str, x: float, y: float, yaw: float = 0.0,
                    role: str = "clutter") -> tuple["Arena", int]:
        """A copy with one more object; returns (arena, new id)."""
        get_class(class_name)
        oid = max([o.id for o in self.objects], default=0) + 1
        objs = list(self.objects) + [PlacedObject(oid, class_name, float(x), float(y), float(yaw),
                                                  role)]
        return replace(self, objects=objs), oid

    # ---- JSON --------------------------------------------------------------------------
    def to_dict(self) -> dict:
        d = asdict(self)
        d["queries"] = list(self.queries)
        return d

    def to_json(self) -> str:
        return json.dumps(self.to_dict(), indent=1)

    @classmethod
    def from_dict(cls, d: dict, where: str = "arena") -> "Arena":
        if not isinstance(d, dict):
            raise ValueError(f"{where}: an arena must be a JSON object")
        if d.get("version") != ARENA_VERSION:
            raise ValueError(f"{where}: arena version {d.get('version')!r} is not supported "
                             f"(expected {ARENA_VERSION})")
        try:
            objs = [PlacedObject(int(o["id"]), str(o["class_name"]), float(o["x"]), float(o["y"]),
                                 float(o["yaw"]), str(o.get("role", "clutter")))
                    for o in d.get("objects", [])]
            furn = [Furniture(str(f["kind"]), float(f["x"]), float(f["y"]), float(f["yaw"]),
                              tuple(float(s) for s in f["size"])) for f in d.get("furniture", [])]
            a = cls(int(d["seed"]), tuple(float(v) for v in d["room"]),
                    tuple(float(v) for v in d["origin"]), float(d.get("wall_height", 2.5)),
                    str(d.get("floor_type", "wood")), objs, furn,
                    tuple(str(q) for q in d.get("queries", ())),
                    tuple(float(v) for v in d.get("robot_start", (0, 0, 0))))
        except (KeyError, TypeError, ValueError) as e:
            raise ValueError(f"{where}: malformed arena ({type(e).__name__}: {e})") from None
        a.validate(where)
        return a

    @classmethod
    def from_json(cls, text: str, where: str = "arena") -> "Arena":
        try:
            d = json.loads(text)
        except json.JSONDecodeError as e:
            raise ValueError(f"{where}: not valid JSON ({e})") from None
        return cls.from_dict(d, where)

    def save(self, path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(self.to_json())
        return path

    @classmethod
    def load(cls, path) -> "Arena":
        try:
            text = Path(path).read_text()
        except OSError as e:
            raise ValueError(f"cannot read world file {path}: {e.strerror}") from None
        return cls.from_json(text, where=f"world file {path}")

    def validate(self, where: str = "arena") -> None:
        if self.floor_type not in textures.FLOOR_TYPES:
            raise ValueError(f"{where}: unknown floor type '{self.floor_type}'; known: "
                             f"{', '.join(textures.FLOOR_TYPES)}")
        if len(self.room) != 2 or not all(math.isfinite(v) and v > 1.0 for v in self.room):
            raise ValueError(f"{where}: room must be two sizes > 1 m, got {self.room}")
        for q in self.queries:
            get_class(q, where)
        x0, y0, x1, y1 = self.bounds
        ids = set()
        for o in self.objects:
            get_class(o.class_name, where)
            if not all(math.isfinite(v) for v in (o.x, o.y, o.yaw)):
                raise ValueError(f"{where}: object {o.id} has a non-finite pose")
            if not (x0 <= o.x <= x1 and y0 <= o.y <= y1):
                raise ValueError(f"{where}: object {o.id} ({o.class_name}) at ({o.x:.2f}, "
                                 f"{o.y:.2f}) is outside the room {self.bounds}")
            if o.id in ids or o.id <= 0:
                raise ValueError(f"{where}: object ids must be unique and > 0 (id {o.id})")
            ids.add(o.id)
        for f in self.furniture:
            if f.kind not in FURNITURE_SIZES:
                raise ValueError(f"{where}: unknown furniture '{f.kind}'; known: "
                                 f"{', '.join(FURNITURE_SIZES)}")


def parse_objects(text: str, where: str = "objects") -> list[tuple[str, float, float, float]]:
    """'class x y [yaw]; ...' -> [(class, x, y, yaw)], with errors naming the bad entry."""
    out = []
    for entry in filter(None, (e.strip() for e in text.replace("\n", ";").split(";"))):
        f = entry.split()
        if len(f) not in (3, 4):
            raise ValueError(f"{where}: entry '{entry}' must be 'class x y [yaw]'")
        try:
            vals = [float(v) for v in f[1:]] + ([0.0] if len(f) == 3 else [])
        except ValueError:
            raise ValueError(f"{where}: entry '{entry}' has a non-number") from None
        if not all(math.isfinite(v) for v in vals):
            raise ValueError(f"{where}: entry '{entry}' is not finite")
        get_class(f[0], where)
        out.append((f[0], vals[0], vals[1], vals[2]))
    return out


def empty_arena(room=(8.0, 8.0), origin=(-4.0, -4.0), floor_type: str = "wood",
                seed: int = 0) -> Arena:
    """A room with no furniture and no objects (for placing objects by hand in tests)."""
    return Arena(seed=seed, room=tuple(room), origin=tuple(origin), floor_type=floor_type,
                 queries=())


def _place_furniture(rng: np.random.Generator, bounds, n: int) -> list[Furniture]:
    x0, y0, x1, y1 = bounds
    out: list[Furniture] = []
    kinds = ["table", "cabinet", "shelf", "sofa", "chair"]
    for _ in range(n * 20):
        if len(out) >= n:
            break
        kind = str(rng.choice(kinds))
        sx, sy, sz = FURNITURE_SIZES[kind]
        if kind == "table" and rng.random() < 0.5:
            # free standing, anywhere in the far part of the room
            yaw = float(rng.choice([0.0, math.pi / 2]))
            x, y = rng.uniform(x0 + 3.5, x1 - 1.5), rng.uniform(y0 + 1.5, y1 - 1.5)
        else:
            # against a wall, back to the wall (the far half, so the start area stays free)
            side = int(rng.integers(0, 3))
            if side == 0:   # far wall (max x)
                yaw, x, y = math.pi, x1 - sx / 2 - 0.05, rng.uniform(y0 + sy, y1 - sy)
            elif side == 1:  # min y wall
                yaw, x, y = math.pi / 2, rng.uniform(x0 + 3.0, x1 - sy), y0 + sx / 2 + 0.05
            else:            # max y wall
                yaw, x, y = -math.pi / 2, rng.uniform(x0 + 3.0, x1 - sy), y1 - sx / 2 - 0.05
        f = Furniture(kind, float(x), float(y), float(yaw), (sx, sy, sz))
        ob = f.obstacle()
        if any(_rects_overlap(ob, g.obstacle(), 0.8) for g in out):
            continue
        out.append(f)
    return out


def _rects_overlap(a: Obstacle, b: Obstacle, margin: float) -> bool:
    ra = math.hypot(a.half_x, a.half_y)
    rb = math.hypot(b.half_x, b.half_y)
    return math.hypot(a.x - b.x, a.y - b.y) < ra + rb + margin


def generate_arena(seed: int, n_objects: int = 20, queries=DEFAULT_QUERIES,
                   room=(12.0, 7.0), furniture: bool = True, floor_type: str | None = None,
                   min_spacing: float = 0.4) -> Arena:
    """A random arena for ``seed``: every query present once, at least two look-alike
    distractors per query, the rest random clutter, all at random positions and yaw."""
    queries = tuple(queries)
    for q in queries:
        get_class(q, "queries")
    if len(set(queries)) != len(queries):
        raise ValueError(f"queries must be distinct, got {queries}")
    if n_objects < 3 * len(queries):
        raise ValueError(f"n_objects={n_objects} is too few for {len(queries)} queries "
                         f"(each needs itself and two look-alike distractors)")
    rng = np.random.default_rng(seed)
    W, H = float(room[0]), float(room[1])
    # robot starts 1-2 m from the min-x wall, facing into the room (+x)
    sx = float(rng.uniform(1.0, 2.0))
    sy = float(rng.uniform(0.3 * H, 0.7 * H))
    origin = (-sx, -sy)
    floor = floor_type or str(rng.choice(textures.FLOOR_TYPES))
    arena = Arena(seed=int(seed), room=(W, H), origin=origin, floor_type=floor, queries=queries)
    bounds = arena.bounds
    if furniture:
        arena.furniture = _place_furniture(rng, bounds, int(rng.integers(2, 5)))

    classes: list[tuple[str, str]] = [(q, "query") for q in queries]
    # an enrolled query is drawn as a library class: that class is no distractor or clutter
    # (two identical objects, one of them not the query)
    taken = set(queries) | {get_class(q).drawn_as for q in queries}
    for q in queries:
        alikes = [c for c in get_class(q).look_alikes() if c not in taken]
        if not alikes:
            raise ValueError(f"query '{q}' has no look-alike that is not itself a query "
                             f"(group '{get_class(q).group}')")
        classes += [(str(rng.choice(alikes)), "distractor") for _ in range(2)]
    others = [c for c in sorted(LIBRARY) if c not in taken]
    while len(classes) < n_objects:
        classes.append((str(rng.choice(others)), "clutter"))

    obstacles = arena.obstacles()
    x0, y0, x1, y1 = bounds
    placed: list[PlacedObject] = []
    for i, (cname, role) in enumerate(classes):
        rad = get_class(cname).footprint_radius
        for _attempt in range(2000):
            x = float(rng.uniform(x0 + 0.35, x1 - 0.35))
            y = float(rng.uniform(y0 + 0.35, y1 - 0.35))
            if math.hypot(x, y) < 1.0:
                continue  # keep the start area clear
            if any(_inflated_contains(ob, x, y, rad + 0.3) for ob in obstacles):
                continue
            if any(math.hypot(x - p.x, y - p.y) < min_spacing for p in placed):
                continue
            break
        else:
            raise ValueError(f"cannot place {n_objects} objects in a {W} x {H} m room "
                             f"with {min_spacing} m spacing")
        placed.append(PlacedObject(i + 1, cname, x, y, float(rng.uniform(-math.pi, math.pi)), role))
    arena.objects = placed
    arena.validate("generated arena")
    return arena


def with_trial(arena: Arena, seed: int, trial: int) -> Arena:
    """Trial ``trial`` of a seed's arena: the same layout, other object yaws and another start
    pose (trial 0 is the arena itself). The benchmark's trials, for the lockstep ports and the
    simulator node alike."""
    if trial:
        rng = np.random.default_rng([seed, trial])
        for o in arena.objects:
            o.yaw = float(rng.uniform(-math.pi, math.pi))
        x, y, _ = arena.robot_start
        arena.robot_start = (x + float(rng.uniform(-0.3, 0.3)), y + float(rng.uniform(-0.5, 0.5)),
                             float(rng.uniform(-0.5, 0.5)))
    return arena


def _inflated_contains(ob: Obstacle, x: float, y: float, margin: float) -> bool:
    c, s = math.cos(ob.yaw), math.sin(ob.yaw)
    dx, dy = x - ob.x, y - ob.y
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    return abs(lx) < ob.half_x + margin and abs(ly) < ob.half_y + margin
