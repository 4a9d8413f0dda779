"""The modern peer of the decision graph: POUCT (pomdp_py) over the same candidates and viewpoints.

A hidden state says which candidate is which query (or none); the robot's position is a
viewpoint index. Actions go to a viewpoint and recognise the objects it serves (success with
the viewpoint's recognition belief RB when the object is that query), or explore. Rewards:
``find_reward`` per correct find, ``-distance_cost`` per metre driven, ``-explore_cost`` for
exploring. Planned online (receding horizon): one action per call, the mission core updates the
beliefs from what happened and calls again.
"""
from __future__ import annotations

import math
import random

import pomdp_py

FIND_REWARD = 10.0
DISTANCE_COST = 1.0       # per metre
EXPLORE_COST = 4.0


class S(pomdp_py.State):
    def __init__(self, pos, labels, found, visited, last=()):
        self.pos, self.labels, self.found, self.visited, self.last = pos, labels, found, visited, last
        self._h = hash((pos, labels, found, visited, last))

    def __hash__(self):
        return self._h

    def __eq__(self, o):
        return isinstance(o, S) and (self.pos, self.labels, self.found, self.visited, self.last) == \
            (o.pos, o.labels, o.found, o.visited, o.last)


class A(pomdp_py.Action):
    def __init__(self, k):
        self.k = k            # viewpoint index, -1 = explore

    def __hash__(self):
        return hash(self.k)

    def __eq__(self, o):
        return isinstance(o, A) and o.k == self.k


class Obs(pomdp_py.Observation):
    def __init__(self, res):
        self.res = res

    def __hash__(self):
        return hash(self.res)

    def __eq__(self, o):
        return isinstance(o, Obs) and o.res == self.res


class _World:
    def __init__(self, xy, start, serves, rb, nq):
        self.xy, self.start, self.serves, self.rb, self.nq = xy, start, serves, rb, nq

    def dist(self, a, b):
        pa = self.start if a < 0 else self.xy[a]
        return 1.2 * math.hypot(pa[0] - self.xy[b][0], pa[1] - self.xy[b][1])


class T(pomdp_py.TransitionModel):
    def __init__(self, w):
        self.w = w

    def sample(self, s, a):
        if a.k < 0 or s.found == (1 << self.w.nq) - 1:
            return S(s.pos, s.labels, s.found, s.visited, ())
        found, res = s.found, []
        for j in self.w.serves[a.k]:
            q = s.labels[j]
            ok = q >= 0 and not (found >> q & 1) and random.random() < self.w.rb[a.k][j].get(q, 0.0)
            if ok:
                found |= 1 << q
            res.append((j, q if ok else -1))
        return S(a.k, s.labels, found, s.visited | (1 << a.k), tuple(res))


class Z(pomdp_py.ObservationModel):
    def sample(self, s2, a):
        return Obs(s2.last)

    def probability(self, o, s2, a):
        return 1.0 if o.res == s2.last else 0.0


class R(pomdp_py.RewardModel):
    def __init__(self, w):
        self.w = w

    def sample(self, s, a, s2):
        if a.k < 0:
            return -EXPLORE_COST
        new = bin(s2.found & ~s.found).count("1")
        return FIND_REWARD * new - DISTANCE_COST * self.w.dist(s.pos, a.k)


class P(pomdp_py.RolloutPolicy):
    def __init__(self, n):
        self.actions = [A(k) for k in range(n)] + [A(-1)]

    def sample(self, s):
        return random.choice(self.get_all_actions(s))

    def get_all_actions(self, state=None, history=None):
        if state is None:
            return self.actions
        return [a for a in self.actions if a.k < 0 or not (state.visited >> a.k & 1)]

    def rollout(self, s, history=None):
        return self.sample(s)


def choose_viewpoint(vps, eps: dict, robot_pose, queries: list, sims: int = 300, depth: int = 4,
                     seed: int = 0, particles: int = 500):
    """Index into ``vps`` (sos_py.vop Viewpoint list) of the next viewpoint, or None to explore.

    ``eps``: object id -> {query: EP} for the candidates."""
    random.seed(seed)
    objs = sorted(eps)
    oj = {o: j for j, o in enumerate(objs)}
    qi = {q: i for i, q in enumerate(queries)}
    serves = [[oj[o] for o in v.object_ids if o in oj] for v in vps]
    rb = [{oj[o]: {qi[q]: float(r) for q, r in v.rb_by_object[o].items() if q in qi}
           for o in v.object_ids if o in oj} for v in vps]
    w = _World([v.pose[:2] for v in vps], robot_pose[:2], serves, rb, len(queries))
    parts = []
    for _ in range(particles):
        labels = []
        for o in objs:
            e = {qi[q]: p for q, p in eps[o].items() if q in qi}
            tot = sum(e.values())
            r, acc, lab = random.random() * max(1.0, tot), 0.0, -1
            for q, p in e.items():
                acc += p
                if r < acc:
                    lab = q
                    break
            labels.append(lab)
        parts.append(S(-1, tuple(labels), 0, 0))
    agent = pomdp_py.Agent(pomdp_py.Particles(parts), P(len(vps)), T(w), Z(), R(w))
    planner = pomdp_py.POUCT(max_depth=depth, discount_factor=0.95, num_sims=sims,
                             exploration_const=FIND_REWARD, rollout_policy=agent.policy_model,
                             show_progress=False)
    a = planner.plan(agent)
    return None if a.k < 0 else a.k
