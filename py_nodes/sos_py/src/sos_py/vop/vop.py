"""Viewpoint Object Potential (VOP): P(correct recognition) by viewing angle and distance.

A VOP (000 sec. 3.5.2, 002 Fig. 4) is a polar histogram in the object's own frame. The angle
of a bin is the bearing of the viewer seen from the object, measured counter-clockwise from the
object's +x axis (0 deg = the robot stands on the object's +x axis looking back at it). The
distance is from the object centre to the camera, on the floor plane. The inner radius is
0.75 m (closer, the Kinect cannot see a floor object: it leaves the bottom of the image and
the depth minimum); the outer radius is where every angle falls below 25 %.

Files are JSON (``.json``) or npz (``.npz``) with a format version and provenance; no pickle.
"""
from __future__ import annotations

import datetime as _dt
import json
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

FORMAT = "sos-vop"
FORMAT_VERSION = 1


class VopError(ValueError):
    """A VOP file or argument is not usable; the message says why."""


@dataclass
class Vop:
    """A VOP of one object class.

    ``p[i, j]`` is P(correct) for angle bin ``i`` (``[i*bin, (i+1)*bin)`` deg) and distance
    ring ``j`` (``[edges[j], edges[j+1])`` m). ``n[i, j]`` is the number of trials behind it
    (0 for analytic VOPs).
    """

    object_class: str
    angle_bin_deg: float
    distance_edges_m: np.ndarray
    p: np.ndarray
    n: np.ndarray | None = None
    version: str = "1"
    provenance: dict = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.distance_edges_m = np.asarray(self.distance_edges_m, dtype=float)
        self.p = np.asarray(self.p, dtype=float)
        if self.n is None:
            self.n = np.zeros(self.p.shape, dtype=int)
        self.n = np.asarray(self.n, dtype=int)
        if not (0.0 < self.angle_bin_deg <= 180.0):
            raise VopError(f"VOP '{self.object_class}': angle_bin_deg must be in (0, 180], "
                           f"got {self.angle_bin_deg}")
        n_ang = 360.0 / self.angle_bin_deg
        if abs(n_ang - round(n_ang)) > 1e-6:
            raise VopError(f"VOP '{self.object_class}': 360 must be a multiple of angle_bin_deg "
                           f"({self.angle_bin_deg})")
        e = self.distance_edges_m
        if e.ndim != 1 or len(e) < 2 or np.any(np.diff(e) <= 0) or e[0] < 0:
            raise VopError(f"VOP '{self.object_class}': distance_edges_m must be >= 2 increasing "
                           f"non-negative values, got {e.tolist()}")
        want = (int(round(n_ang)), len(e) - 1)
        if self.p.shape != want:
            raise VopError(f"VOP '{self.object_class}': p has shape {self.p.shape}, "
                           f"expected {want} (angles x distances)")
        if self.n.shape != want:
            raise VopError(f"VOP '{self.object_class}': n has shape {self.n.shape}, expected {want}")
        if not np.all(np.isfinite(self.p)) or self.p.min() < 0 or self.p.max() > 1:
            raise VopError(f"VOP '{self.object_class}': p must be probabilities in [0, 1]")

    # ------------------------------------------------------------------ geometry
    @property
    def n_angle(self) -> int:
        return self.p.shape[0]

    @property
    def n_dist(self) -> int:
        return self.p.shape[1]

    @property
    def r_min(self) -> float:
        return float(self.distance_edges_m[0])

    @property
    def r_max(self) -> float:
        return float(self.distance_edges_m[-1])

    def angle_centres_deg(self) -> np.ndarray:
        return (np.arange(self.n_angle) + 0.5) * self.angle_bin_deg

    def distance_centres_m(self) -> np.ndarray:
        e = self.distance_edges_m
        return 0.5 * (e[:-1] + e[1:])

    def value(self, angle_deg, dist_m) -> np.ndarray:
        """P(correct) for viewer bearings ``angle_deg`` (object frame) and distances ``dist_m``.

        Nearest-bin lookup (a histogram, as in the papers); 0 outside [r_min, r_max).
        Broadcasts like numpy.
        """
        a = np.asarray(angle_deg, dtype=float)
        d = np.asarray(dist_m, dtype=float)
        a, d = np.broadcast_arrays(a, d)
        ia = (np.floor(np.mod(a, 360.0) / self.angle_bin_deg).astype(int)) % self.n_angle
        jd = np.searchsorted(self.distance_edges_m, d, side="right") - 1
        inside = (jd >= 0) & (jd < self.n_dist) & np.isfinite(d)
        out = np.zeros(a.shape, dtype=float)
        out[inside] = self.p[ia[inside], jd[inside]]
        return out

    def best_angles_deg(self, k: int = 1) -> np.ndarray:
        """Centres of the k angle bins with the highest mean P(correct) over distance
        (3-bin circular average, so a single lucky bin does not win)."""
        m = self.p.mean(axis=1)
        m = (np.roll(m, 1) + m + np.roll(m, -1)) / 3.0
        order = np.argsort(-m, kind="stable")
        return self.angle_centres_deg()[order[:k]]

    # ------------------------------------------------------------------ files
    def to_dict(self) -> dict:
        return {"format": FORMAT, "format_version": FORMAT_VERSION, "version": self.version,
                "object_class": self.object_class, "angle_bin_deg": float(self.angle_bin_deg),
                "distance_edges_m": [float(x) for x in self.distance_edges_m],
                "p": np.round(self.p, 6).tolist(), "n": self.n.tolist(),
                "provenance": self.provenance}

    @classmethod
    def from_dict(cls, d: dict, source: str = "<dict>") -> "Vop":
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise VopError(f"{source}: not a VOP file (format field is not '{FORMAT}')")
        if int(d.get("format_version", -1)) > FORMAT_VERSION:
            raise VopError(f"{source}: VOP format version {d.get('format_version')} is newer "
                           f"than this code reads ({FORMAT_VERSION})")
        try:
            return cls(object_class=str(d["object_class"]), angle_bin_deg=float(d["angle_bin_deg"]),
                       distance_edges_m=np.asarray(d["distance_edges_m"], dtype=float),
                       p=np.asarray(d["p"], dtype=float),
                       n=np.asarray(d["n"], dtype=int) if d.get("n") is not None else None,
                       version=str(d.get("version", "1")), provenance=dict(d.get("provenance", {})))
        except KeyError as e:
            raise VopError(f"{source}: VOP file lacks field {e}") from None
        except (TypeError, ValueError) as e:
            if isinstance(e, VopError):
                raise VopError(f"{source}: {e}") from None
            raise VopError(f"{source}: malformed VOP field: {e}") from None

    def save(self, path: str | Path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if path.suffix == ".json":
            path.write_text(json.dumps(self.to_dict(), indent=1) + "\n")
        elif path.suffix == ".npz":
            d = self.to_dict()
            np.savez_compressed(path, p=self.p, n=self.n, distance_edges_m=self.distance_edges_m,
                                meta=np.array(json.dumps({k: v for k, v in d.items()
                                                          if k not in ("p", "n", "distance_edges_m")})))
        else:
            raise VopError(f"{path}: VOP files end in .json or .npz")
        return path

    @classmethod
    def load(cls, path: str | Path) -> "Vop":
        path = Path(path)
        try:
            if path.suffix == ".json":
                d = json.loads(path.read_text())
            elif path.suffix == ".npz":
                with np.load(path, allow_pickle=False) as z:
                    d = json.loads(str(z["meta"]))
                    d.update(p=z["p"], n=z["n"], distance_edges_m=z["distance_edges_m"])
            else:
                raise VopError(f"{path}: VOP files end in .json or .npz")
        except OSError as e:
            raise VopError(f"cannot read VOP file {path}: {e.strerror or e}") from None
        except (json.JSONDecodeError, KeyError, ValueError) as e:
            if isinstance(e, VopError):
                raise
            raise VopError(f"{path}: not a readable VOP file ({e})") from None
        return cls.from_dict(d, str(path))

    # ------------------------------------------------------------------ picture
    def plot(self, path: str | Path, title: str | None = None) -> Path:
        """Polar heat map like 000 Fig. 3 / 002 Fig. 4 (red high, blue low)."""
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        theta = np.radians(np.arange(self.n_angle + 1) * self.angle_bin_deg)
        r = self.distance_edges_m
        fig = plt.figure(figsize=(4.6, 4.0), dpi=100)
        ax = fig.add_subplot(111, projection="polar")
        ax.grid(False)
        T, R = np.meshgrid(theta, r, indexing="ij")
        mesh = ax.pcolormesh(T, R, self.p, cmap="jet", vmin=0.0, vmax=1.0, shading="flat")
        ax.set_ylim(0.0, self.r_max)
        ax.set_rorigin(0.0)
        ax.set_thetagrids(np.arange(0, 360, 45))
        ax.set_rticks(np.round(np.unique([r[0], r[len(r) // 2], r[-1]]), 2))
        ax.set_rlabel_position(112.0)
        ax.tick_params(labelsize=7)
        for t in ax.get_yticklabels():
            t.set_bbox({"facecolor": "white", "alpha": 0.7, "pad": 1, "linewidth": 0})
        fig.colorbar(mesh, ax=ax, fraction=0.046, pad=0.1, label="P(correct recognition)")
        ax.set_title(title or f"VOP: {self.object_class} (radius in m)", fontsize=9)
        fig.tight_layout()
        fig.savefig(path)
        plt.close(fig)
        return path


# ---------------------------------------------------------------------- building
def distance_edges(r_min: float = 0.75, r_max: float = 3.0, step: float = 0.25) -> np.ndarray:
    """Ring edges from ``r_min`` to at least ``r_max`` in ``step`` metres."""
    if not (0 < step and 0 <= r_min < r_max):
        raise VopError(f"bad distance range r_min={r_min}, r_max={r_max}, step={step}")
    n = int(math.ceil((r_max - r_min) / step - 1e-9))
    return r_min + step * np.arange(n + 1)


def ring_best(p: np.ndarray) -> np.ndarray:
    """Best angle per ring after a 3-bin circular average, so one noisy bin does not count."""
    sm = (np.roll(p, 1, axis=0) + p + np.roll(p, -1, axis=0)) / 3.0
    return sm.max(axis=0)


def truncate_outer(p: np.ndarray, n: np.ndarray, edges: np.ndarray, floor: float = 0.25):
    """Drop the outer rings beyond the first one where every angle is below ``floor``.

    The papers' outer radius is where recognition 'falls below 25 %'; a ring counts as fallen
    when its best angle (3-bin average) is below it. At least one ring is kept.
    """
    best = ring_best(p)
    keep = len(best)
    for j in range(len(best)):
        if best[j] < floor:
            keep = j
            break
    keep = max(1, keep)
    return p[:, :keep], n[:, :keep], edges[: keep + 1]


def _pool(x: np.ndarray, w: float) -> np.ndarray:
    """x plus w times each of its 8 neighbours (circular in angle, clipped in distance)."""
    if w <= 0:
        return x
    a = x + w * (np.roll(x, 1, axis=0) + np.roll(x, -1, axis=0))
    out = a.copy()
    out[:, 1:] += w * a[:, :-1]
    out[:, :-1] += w * a[:, 1:]
    return out


def vop_from_trials(object_class: str, angles_deg, dists_m, correct, angle_bin_deg: float,
                    edges_m, floor: float = 0.25, prior: tuple[float, float] = (1.0, 1.0),
                    smooth: float = 0.0, provenance: dict | None = None) -> Vop:
    """Estimate a VOP from recognition trials (viewer bearing, distance, correct?).

    Each cell holds the posterior mean of a Beta(prior) - binomial model, so empty or sparse
    cells do not read as certain; with ``smooth`` > 0 the trials of the 8 neighbouring cells
    count with that weight (angles wrap around), since accuracy varies smoothly with angle
    and distance and a handful of trials per cell is noisy. Then the outer rings are cut where
    recognition fell below ``floor``.
    """
    a = np.mod(np.asarray(angles_deg, dtype=float), 360.0)
    d = np.asarray(dists_m, dtype=float)
    c = np.asarray(correct, dtype=bool)
    if not (a.shape == d.shape == c.shape):
        raise VopError("angles, distances and outcomes must have the same length")
    edges = np.asarray(edges_m, dtype=float)
    n_ang = int(round(360.0 / angle_bin_deg))
    ia = np.floor(a / angle_bin_deg).astype(int) % n_ang
    jd = np.searchsorted(edges, d, side="right") - 1
    ok = (jd >= 0) & (jd < len(edges) - 1)
    hits = np.zeros((n_ang, len(edges) - 1))
    tot = np.zeros((n_ang, len(edges) - 1), dtype=int)
    np.add.at(hits, (ia[ok], jd[ok]), c[ok].astype(float))
    np.add.at(tot, (ia[ok], jd[ok]), 1)
    H, T = _pool(hits, smooth), _pool(tot.astype(float), smooth)
    pa, pb = prior
    with np.errstate(invalid="ignore", divide="ignore"):
        p = (H + pa) / (T + pa + pb)
    p[T == 0] = 0.0
    p, tot, edges = truncate_outer(p, tot, edges, floor)
    prov = {"created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
            "trials": int(ok.sum()), "floor": floor, "beta_prior": list(prior), "smooth": smooth}
    prov.update(provenance or {})
    return Vop(object_class, float(angle_bin_deg), edges, p, tot, provenance=prov)


def uniform_vop(object_class: str, p: float = 0.9, angle_bin_deg: float = 10.0,
                edges_m=(0.75, 1.0, 1.25, 1.5)) -> Vop:
    """A VOP equal to ``p`` everywhere: a fallback for a class without a trained VOP."""
    edges = np.asarray(edges_m, dtype=float)
    n_ang = int(round(360.0 / angle_bin_deg))
    return Vop(object_class, angle_bin_deg, edges, np.full((n_ang, len(edges) - 1), float(p)),
               provenance={"kind": "uniform", "p": p})


def load_vops(directory: str | Path, classes=None) -> dict[str, Vop]:
    """All ``<class>.json`` / ``<class>.npz`` VOPs in a folder, keyed by object class."""
    directory = Path(directory)
    if not directory.is_dir():
        raise VopError(f"VOP folder {directory} does not exist; run ./sos train vop")
    out: dict[str, Vop] = {}
    for f in sorted(directory.iterdir()):
        if f.suffix in (".json", ".npz") and not f.name.startswith("_"):
            v = Vop.load(f)
            if classes is None or v.object_class in classes:
                out[v.object_class] = v
    if classes is not None:
        missing = sorted(set(classes) - set(out))
        if missing:
            raise VopError(f"no VOP for {', '.join(missing)} in {directory}")
    return out
