"""What the mission core sees and says: blobs, recognitions, finds, events, parameters, ports.

The core never imports rospy; the ROS executive and the simulator ports (simports.py) both
implement ``Ports``. Everything here is plain data so that a mission can be logged, recorded
to a bag and turned back into its report.
"""
from __future__ import annotations

import math
from dataclasses import asdict, dataclass, field
from typing import Callable, Protocol

import numpy as np

from sos_py.common.params import Param, params_dataclass

STRATEGIES = ("greedy", "gmm", "gmm_vop", "multiview", "full", "pomdp", "oracle")
# far perception of the simulated missions; all but "camera" are ground truth, for evaluation
PERCEPTIONS = ("camera", "true_blobs", "true_ids")


class PortError(RuntimeError):
    """A module the ports drive cannot work (a tool not built, a model missing or of another version)."""


class MissionInputError(ValueError):
    """A mission request that cannot be run (the message says why, for the action result)."""


@dataclass
class Blob:
    """One tracked floor object as the perception ports report it (map frame)."""
    id: int
    x: float
    y: float
    sigma_m: float = 0.1             # position uncertainty
    n_depth_points: int = 0          # C_s: depth returns on the blob in its latest view
    distance_m: float = math.inf     # robot to blob at its latest view
    n_views: int = 1
    eps: dict = field(default_factory=dict)         # query -> existential probability (far guess)
    yaw: dict = field(default_factory=dict)         # query -> map-frame yaw estimate, rad
    yaw_bins: dict = field(default_factory=dict)    # query -> the model's orientations, rad
    yaw_belief: dict = field(default_factory=dict)  # query -> belief over them


@dataclass
class Recognition:
    """What the near recognizer said about the object near a position."""
    label: str | None                # best class, None when nothing was recognised
    probability: float = 0.0
    probabilities: dict = field(default_factory=dict)
    n_points: int = 0
    frames: int = 1
    xy: tuple | None = None          # where the recognised cluster is (map frame)
    message: str = ""
    failed: bool = False             # the recognizer could not run (no model, no cloud, no tf):
                                     # no evidence about the object either way
    status: str = ""                 # sos_py.near.answer: recognized, no_object, no_depth,
                                     # could_not_look, error ("" = not from the near recognizer)


@dataclass
class NavOutcome:
    ok: bool
    message: str = ""


@dataclass
class Found:
    query: str
    object_id: int
    x: float
    y: float
    probability: float
    how: str                         # 'direct' (C_s >= C_t) or 'viewpoint'
    distance_m: float                # path length when it was found
    t: float                         # mission time (s) when it was found


@dataclass
class Event:
    """A phase change or a notable step, for action feedback, progress lines and the bag."""
    phase: str
    message: str
    t: float = 0.0
    path_length_m: float = 0.0
    data: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        return asdict(self)


@dataclass
class MissionResult:
    status: str                      # 'succeeded' | 'budget' | 'exhausted' | 'cancelled' | 'failed'
    message: str
    strategy: str
    queries: list
    found: list                      # [Found]
    path_length_m: float
    sim_s: float
    recognitions: int
    viewpoints_visited: int
    events: list                     # [Event]
    visits: list = field(default_factory=list)   # [{'object_id','xy','pose','label','prob','queries'}]
    notices: list = field(default_factory=list)  # [(t, sentence)]: the ports' notices (node restarts)

    @property
    def recovered_all(self) -> bool:
        return {f.query for f in self.found} >= set(self.queries)

    def to_dict(self) -> dict:
        """The result as ``mission/report`` carries it (JSON-friendly)."""
        return np_free(asdict(self) | {"recovered_all": self.recovered_all})


# ----------------------------------------------------------------------------- parameters
SPEC = [
    Param("strategy", "full", "search strategy: greedy, gmm, gmm_vop, multiview, full, pomdp, oracle"),
    Param("budget_m", 60.0, "most path length of a mission (0 = no limit)", 0.0, 1e4, unit="m"),
    Param("budget_s", 900.0, "most (simulated) time of a mission (must be > 0)", 0.0, 1e6, unit="s"),
    Param("ct_points", 400, "C_t: depth points on a blob above which it is recognised directly "
          "from the current cloud (002 III step 2)", 1, 1000000),
    Param("direct_min_m", 0.7, "no direct look at a blob closer than this (the camera's blind "
          "zone)", 0.0, 5.0, unit="m"),
    Param("direct_min_points", 450, "points a direct look needs to claim a find; fewer make the blob a "
          "candidate to confirm from a viewpoint", 0, 1000000),
    Param("claim_min_points", 100, "points a look from a viewpoint needs to claim a find; fewer make "
          "the blob a candidate to confirm", 0, 1000000),
    Param("sparse_claim_probability", 0.95, "a look from a viewpoint with fewer than direct_min_points "
          "points claims a find only at this probability; below, the blob is a candidate to confirm", 0.0, 1.0),
    Param("sparse_rule_out_probability", 0.9, "a look with fewer than direct_min_points points rules "
          "the queries out only at this probability of another class", 0.0, 1.0),
    Param("hint_probability", 0.2, "a direct look giving a query at least this probability makes the "
          "blob a candidate for it", 0.0, 1.0),
    Param("sweep_ep", 0.1, "EP given to objects never seen up close in the last pass, once nothing else "
          "is left (0 = no last pass)", 0.0, 1.0),
    Param("ep_threshold", 0.2, "EP below which a blob is not a candidate for a query (001 III-A)",
          0.01, 0.99),
    Param("fallback_ep_threshold", 0.05, "EP threshold once nothing is left at ep_threshold and "
          "the map is explored (0 = give up instead)", 0.0, 0.99),
    Param("accept_probability", 0.6, "recognizer probability needed to claim a query found",
          0.0, 1.0),
    Param("direct_failure_rb", 0.3, "assumed recognition rate of a direct (no viewpoint) look, "
          "for the belief update after it fails", 0.0, 0.99),
    Param("view_distance_m", 1.0, "distance of simple (non-VOP) viewpoints from the object",
          0.5, 3.0, unit="m"),
    Param("frames", 4, "frames registered along an approach trajectory (001 Fig. 7)", 1, 10),
    Param("multiview_views", 2, "viewpoints visited per candidate by 'multiview'", 1, 6),
    Param("step_m", 1.5, "finite step towards unresolved blobs when nothing is promising "
          "(002 III step 5)", 0.2, 5.0, unit="m"),
    Param("unresolved_views", 3, "a blob seen fewer times than this from far is unresolved", 1, 50),
    Param("structure_min_m", 0.6, "a run of occupied map cells this long is a wall or furniture "
          "(blobs on it are not candidates)", 0.1, 10.0, unit="m"),
    Param("structure_margin_m", 0.1, "how close to structure a blob counts as lying on it", 0.0, 1.0, unit="m"),
    Param("frontier_min_cells", 20, "frontiers shorter than this are not explored (depth "
          "shadows of small objects)", 1, 10000, unit="cells"),
    Param("coverage_range_m", 4.0, "exploration counts floor as searched once the camera saw it "
          "from this near (0 = plain frontiers of the map)", 0.0, 6.0, unit="m"),
    Param("look_around", True, "look around at the start (six headings), to detect from far all around"),
    Param("look_around_step_m", 0.15, "drive along each heading of the look-around (parallax)", 0.05, 1.0, unit="m"),
    Param("blind_retries", 2, "looks again after a look the camera could not make (no usable cloud: "
          "all NaN facing a wall, none, stale), each after backing off (0 = never)", 0, 10),
    Param("blind_backoff_m", 0.4, "backing off from the object before looking again after such a "
          "look", 0.05, 2.0, unit="m"),
    Param("max_recognizer_failures", 3, "recognizer errors in a row (no model, no cloud) that end "
          "the mission", 1, 1000),
    Param("min_blob_views", 1, "views before a blob is trusted as an object", 1, 20),
    Param("max_iterations", 200, "decision points per mission (a safety net)", 1, 10000),
    Param("planner_horizon", 6, "most visits along a branch of the decision graph", 1, 20),
    Param("planner_penalty_gain", 3.0, "k of eq. 10: cost gain of a control that led to a failure",
          1.0, 100.0),
    Param("pomdp_simulations", 300, "POUCT simulations per decision ('pomdp')", 10, 100000),
    Param("pomdp_horizon", 4, "POUCT planning depth ('pomdp')", 1, 20),
    Param("seed", 0, "random seed of the strategy (greedy's random viewpoints, POUCT)", 0, 2 ** 31 - 1),
]


@params_dataclass(SPEC, error=MissionInputError, what="mission parameter")
class MissionParams:
    """The mission's parameters: one field per ``SPEC`` entry (config/mission.yaml is made from it)."""

    def __post_init__(self):
        if self.strategy not in STRATEGIES:
            raise MissionInputError(f"unknown strategy '{self.strategy}'; one of {', '.join(STRATEGIES)}")

    @classmethod
    def load(cls, path=None, **overrides) -> "MissionParams":
        """The 'mission' mapping of ``path`` (default: the package's config/mission.yaml), with
        overrides; a missing or unreadable file, or a bad key in it, is an error naming the file."""
        from sos_py.common.config import ConfigError, package_config, read_yaml
        p = path or package_config("mission.yaml")
        data = read_yaml(p, "mission parameter file").get("mission")
        if not isinstance(data, dict):
            raise ConfigError(f"mission parameter file {p} has no 'mission' mapping")
        data = dict(data) | {k: v for k, v in overrides.items() if v is not None}
        try:
            return cls.from_dict(data)
        except MissionInputError as e:
            raise MissionInputError(f"{p}: {e}") from None


# ----------------------------------------------------------------------------- ports
class Ports(Protocol):
    """How the core sees and moves in the world (ROS executive or the simulator, lockstep)."""

    def blobs(self) -> list[Blob]: ...
    def grid(self): ...                                  # sos_py.nav.grid.Grid
    def robot_pose(self) -> tuple[float, float, float]: ...
    def views(self) -> list: ...                         # poses the camera looked from so far
    def distance_travelled(self) -> float: ...
    def time(self) -> float: ...
    def navigate_to(self, pose, stop: Callable[[], bool]) -> NavOutcome: ...
    def capture(self) -> None: ...                      # keep the current frame for the next recognize
    def recognize(self, object_id: int, xy, queries) -> Recognition: ...   # captured frames, else the current
    def known_objects(self) -> list[str]: ...
    def publish(self, kind: str, data) -> None: ...
    def truth(self) -> list: ...                        # 'oracle' only: [(class, x, y, yaw)]
    def notices(self) -> list[str]: ...                 # what happened to the stack since the last
                                                        # call (a perception node restarted, ...)


def blob_from(track, far=None) -> Blob:
    """The mission's view of one tracked floor object, from its track (``floor.tracker.Track``,
    or what the floor_segmenter node published of it) and its far belief (``far.guess.FarSummary``,
    or what the far_guess node published; None before a view could be described). The lockstep
    ports and the ROS executive both build their blobs here."""
    b = Blob(int(track.id), float(track.x), float(track.y), float(track.sigma_m), int(track.n_depth_points),
             float(track.distance_m), int(track.n_views))
    if far is not None:
        b.eps = dict(far.eps)
        b.yaw, b.yaw_bins, b.yaw_belief = dict(far.yaw), dict(far.yaw_bins), dict(far.yaw_belief)
    return b


def validate_request(queries, known, params: MissionParams) -> list[str]:
    """The queries as a list, or MissionInputError with a clear message."""
    if queries is None or isinstance(queries, str):
        queries = [q for q in (queries or "").split(",") if q.strip()]
    queries = [str(q).strip() for q in queries]
    if not queries:
        raise MissionInputError("no queries: name at least one object to search for")
    if len(set(queries)) != len(queries):
        raise MissionInputError(f"queries must be distinct, got {', '.join(queries)}")
    known = list(known or [])
    if known:
        bad = [q for q in queries if q not in known]
        if bad:
            raise MissionInputError(f"unknown quer{'y' if len(bad) == 1 else 'ies'} "
                                    f"{', '.join(map(repr, bad))}; known objects: {', '.join(known)}")
    if not params.budget_s > 0:
        raise MissionInputError(f"time budget must be > 0 s, got {params.budget_s:g}")
    return queries


def stage_gaps(queries, stages: dict) -> str:
    """'' when every running stage knows every query; else which queries which stage does not
    know. ``stages``: stage -> the objects it reported (the far guess: the queries it scores;
    the near recognizer: its model's classes), None when it reported nothing."""
    out = []
    for stage, known in stages.items():
        if known is None:
            out.append(f"{stage} has not reported the objects it knows")
            continue
        missing = [q for q in queries if q not in known]
        if missing:
            out.append(f"{stage} does not know {', '.join(missing)} (it knows {', '.join(known) or 'nothing'})")
    return "; ".join(out)


def np_free(x):
    """JSON-friendly copy (numpy scalars/arrays to Python)."""
    if isinstance(x, dict):
        return {str(k): np_free(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [np_free(v) for v in x]
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, (np.floating, np.integer)):
        return x.item()
    return x
