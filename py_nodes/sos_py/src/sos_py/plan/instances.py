"""Random planning instances for the tests and the benchmark (seeded, no data files)."""
from __future__ import annotations

import math

import numpy as np

from .model import Candidate, Viewpoint


def random_instance(rng: np.random.Generator, n_candidates: int, viewpoints_per_candidate: int,
                    n_queries: int = 2, arena_m: float = 8.0, joint_fraction: float = 0.2,
                    ep_one: bool = False):
    """(start, candidates, viewpoints) in an arena_m x arena_m room.

    Each candidate may be one query (sometimes two), with an EP in [0.2, 0.95]; its
    viewpoints sit 0.6-1.2 m around it with p_recognize in [0.4, 0.98]. About
    ``joint_fraction`` of the viewpoints also serve the nearest other candidate (a viewpoint in
    the intersection of two VOPs, 000 Fig. 6). ``ep_one``: EP = 1 and the paper's fixed P_s.
    """
    queries = [f"q{i}" for i in range(max(1, n_queries))]
    start = (0.5, 0.5)
    objs = rng.uniform(1.0, arena_m - 1.0, size=(n_candidates, 2))
    cands = []
    for i in range(n_candidates):
        q = queries[i % len(queries)]
        ep = {q: 1.0 if ep_one else float(rng.uniform(0.2, 0.95))}
        if len(queries) > 1 and rng.random() < 0.25 and not ep_one:
            q2 = queries[(i + 1) % len(queries)]
            ep[q2] = float(rng.uniform(0.0, 1.0 - ep[q]))
        cands.append(Candidate(100 + i, ep))
    vps = []
    vid = 0
    for i in range(n_candidates):
        for k in range(viewpoints_per_candidate):
            ang = 2 * math.pi * (k + rng.uniform(-0.3, 0.3)) / max(1, viewpoints_per_candidate)
            r = rng.uniform(0.6, 1.2)
            pos = (float(np.clip(objs[i, 0] + r * math.cos(ang), 0.3, arena_m - 0.3)),
                   float(np.clip(objs[i, 1] + r * math.sin(ang), 0.3, arena_m - 0.3)))
            pr = {100 + i: float(rng.uniform(0.4, 0.98))}
            if n_candidates > 1 and rng.random() < joint_fraction:
                dist = np.hypot(*(objs - objs[i]).T)
                dist[i] = np.inf
                other = int(np.argmin(dist))
                pr[100 + other] = float(rng.uniform(0.3, 0.8))
            vps.append(Viewpoint(vid, pos, pr))
            vid += 1
    return start, cands, vps
