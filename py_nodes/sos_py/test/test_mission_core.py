"""The mission loop with fake ports: strategies, alternates after failure, cancel, bad input."""
import math
import threading

import numpy as np
import pytest

from sos_py.mission.core import Mission
from sos_py.mission.model import Blob, MissionInputError, MissionParams, NavOutcome, Recognition
from sos_py.nav.grid import Grid
from sos_py.vop.vop import uniform_vop

KNOWN = ["shampoo_bottle", "cookie_pack", "tool_pack", "soda_can", "cup"]


class FakePorts:
    """Teleporting robot on an all-free 10 x 8 m grid; blobs with fixed EPs; a recognizer that
    fails ``fail_first[obj]`` times before it answers the object's true class."""

    def __init__(self, objects, eps, fail_first=None, n_points=0):
        self.objects = objects                     # id -> (class, x, y)
        self.eps = eps                             # id -> {query: EP}
        self.fail_first = dict(fail_first or {})
        self.pose = (0.0, 0.0, 0.0)
        self.travelled = 0.0
        self.t = 0.0
        self.goals = []
        self.recognized = []
        self.n_points = n_points
        self.on_navigate = None
        self.visible_within = None                 # m: objects appear once a pose came this near
        self._grid = Grid(np.zeros((160, 200), np.int8), 0.05, -1.0, -4.0)

    def _seen(self, x, y):
        r = self.visible_within
        return r is None or any(math.hypot(x - p[0], y - p[1]) <= r for p in [self.pose] + self.goals)

    def blobs(self):
        return [Blob(i, x, y, 0.05, self.n_points, math.hypot(x - self.pose[0], y - self.pose[1]), 5,
                     dict(self.eps.get(i, {})), {q: 0.0 for q in self.eps.get(i, {})})
                for i, (c, x, y) in self.objects.items() if self._seen(x, y)]

    def grid(self):
        return self._grid

    def robot_pose(self):
        return self.pose

    def views(self):
        return list(self.goals)

    def distance_travelled(self):
        return self.travelled

    def time(self):
        return self.t

    def navigate_to(self, pose, stop):
        if self.on_navigate:
            self.on_navigate()
        if stop():
            return NavOutcome(False, "stopped")
        d = math.hypot(pose[0] - self.pose[0], pose[1] - self.pose[1])
        self.travelled += d
        self.t += d / 0.4 + 1.0
        self.pose = tuple(pose)
        self.goals.append(tuple(pose))
        return NavOutcome(True)

    def capture(self):
        pass

    def recognize(self, oid, xy, queries):
        self.recognized.append(oid)
        if self.fail_first.get(oid, 0) > 0:
            self.fail_first[oid] -= 1
            return Recognition(None, 0.0, n_points=300, message="not recognised")  # seen, not known
        # the object nearest the position asked about (the oracle's objects have no track id)
        c, x, y = min(self.objects.values(), key=lambda o: math.hypot(o[1] - xy[0], o[2] - xy[1]))
        cls = c if math.hypot(x - xy[0], y - xy[1]) < 0.3 else None
        return Recognition(cls, 0.9, {cls: 0.9}, 500, 1, xy)

    def known_objects(self):
        return KNOWN

    def publish(self, kind, data):
        pass

    def truth(self):
        return [(c, x, y, 0.0) for c, x, y in self.objects.values()]

    def notices(self):
        out, self.pending_notices = getattr(self, "pending_notices", []), []
        return out


def vops():
    return {q: uniform_vop(q, 0.9, edges_m=(0.75, 1.0, 1.25)) for q in KNOWN}


def run(ports, queries, strategy, **kw):
    p = MissionParams(strategy=strategy, budget_m=kw.pop("budget_m", 80.0), min_blob_views=1, **kw)
    m = Mission(ports, queries, p, vops())
    return m, m.run()


def scene():
    # object 1 is the shampoo (EP high), 2 a look-alike (EP high too), 3 the cookie pack, 4 clutter
    objects = {1: ("shampoo_bottle", 6.0, 2.0), 2: ("soda_can", 2.0, 1.0),
               3: ("cookie_pack", 4.0, -2.0), 4: ("cup", 1.5, -0.5)}
    eps = {1: {"shampoo_bottle": 0.8, "cookie_pack": 0.1}, 2: {"shampoo_bottle": 0.6, "cookie_pack": 0.05},
           3: {"shampoo_bottle": 0.05, "cookie_pack": 0.9}, 4: {"shampoo_bottle": 0.01, "cookie_pack": 0.02}}
    # clutter spread over the room: greedy looks at it, the far guess rules it out
    for k, (x, y) in enumerate([(1.0, -2.5), (3.0, 2.5), (5.0, 0.0), (7.0, -2.5), (2.5, -1.5)]):
        objects[10 + k] = ("cup", x, y)
        eps[10 + k] = {"shampoo_bottle": 0.02, "cookie_pack": 0.03}
    return objects, eps


@pytest.mark.parametrize("strategy", ["greedy", "gmm", "gmm_vop", "multiview", "full", "pomdp", "oracle"])
def test_every_strategy_finds_both(strategy):
    objects, eps = scene()
    ports = FakePorts(objects, eps)
    m, res = run(ports, ["shampoo_bottle", "cookie_pack"], strategy)
    assert res.status == "succeeded", res.message
    if strategy != "oracle":
        assert {(f.query, f.object_id) for f in res.found} == {("shampoo_bottle", 1), ("cookie_pack", 3)}
    assert res.recovered_all


def test_far_guess_strategies_skip_clutter_greedy_does_not():
    objects, eps = scene()
    g = FakePorts(objects, eps)
    run(g, ["shampoo_bottle", "cookie_pack"], "greedy")
    f = FakePorts(objects, eps)
    run(f, ["shampoo_bottle", "cookie_pack"], "full")
    assert 4 in g.recognized          # greedy visits the nearest object, the cup
    assert 4 not in f.recognized      # the far guess ruled the cup out
    assert f.travelled < g.travelled


def test_gmm_visits_nearest_candidate_first():
    objects, eps = scene()
    ports = FakePorts(objects, eps)
    run(ports, ["shampoo_bottle", "cookie_pack"], "gmm")
    assert ports.recognized[0] == 2   # the look-alike at 2.2 m before the shampoo at 6.3 m


def test_full_follows_alternate_after_failure():
    objects = {1: ("shampoo_bottle", 3.0, 0.0)}
    eps = {1: {"shampoo_bottle": 0.9}}
    ports = FakePorts(objects, eps, fail_first={1: 1})
    m, res = run(ports, ["shampoo_bottle"], "full")
    assert res.status == "succeeded"
    assert ports.recognized == [1, 1]                       # a second viewpoint of the same object
    msgs = [e.message for e in res.events if e.phase == "plan"]
    assert any("precomputed alternate" in s for s in msgs)
    assert sum(1 for s in msgs if s.startswith("decision graph")) == 1   # no replanning


def test_failure_lowers_belief_and_single_look_strategies_give_up():
    objects = {1: ("shampoo_bottle", 3.0, 0.0)}
    eps = {1: {"shampoo_bottle": 0.9}}
    ports = FakePorts(objects, eps, fail_first={1: 1})
    m, res = run(ports, ["shampoo_bottle"], "gmm_vop", budget_m=30.0)
    assert ports.recognized == [1]                          # checked once, no decision graph
    assert not res.recovered_all
    b = ports.blobs()[0]
    assert m.beliefs.ep(b, "shampoo_bottle") == 0.0


@pytest.mark.parametrize("strategy", ["greedy", "gmm", "gmm_vop"])
def test_single_look_strategies_try_another_viewpoint_when_one_is_unreachable(strategy):
    objects = {1: ("shampoo_bottle", 3.0, 0.0)}
    ports = FakePorts(objects, {1: {"shampoo_bottle": 0.9}})
    refused = []
    nav = ports.navigate_to

    def navigate_to(pose, stop):
        if not refused and math.hypot(pose[0] - 3.0, pose[1]) < 2.5:
            refused.append(tuple(pose))          # the first viewpoint of the object: blocked
            return NavOutcome(False, "goal too close to an obstacle")
        return nav(pose, stop)
    ports.navigate_to = navigate_to
    m, res = run(ports, ["shampoo_bottle"], strategy, budget_m=30.0, look_around=False)
    assert refused and res.recovered_all, res.message     # not reached is not looked at
    assert ports.recognized == [1]
    assert all(math.hypot(g[0] - refused[0][0], g[1] - refused[0][1]) > 0.2 for g in ports.goals)


def test_direct_recognition_when_cloud_is_clear():
    objects = {1: ("shampoo_bottle", 1.2, 0.0)}
    ports = FakePorts(objects, {1: {"shampoo_bottle": 0.9}}, n_points=2000)
    m, res = run(ports, ["shampoo_bottle"], "full", ct_points=900, look_around=False)
    assert res.found[0].how == "direct"
    assert ports.travelled == 0.0


def test_look_around_drives_a_small_hexagon_back_to_the_start():
    ports = FakePorts({1: ("shampoo_bottle", 4.0, 0.0)}, {1: {"shampoo_bottle": 0.9}})
    m = Mission(ports, ["shampoo_bottle"], MissionParams(strategy="full", look_around_step_m=0.15), vops())
    m.exploration.look_around()
    headings = sorted(round(math.degrees(g[2])) % 360 for g in ports.goals)
    assert headings == [0, 60, 120, 180, 240, 300]
    assert ports.travelled == pytest.approx(0.9, abs=1e-6)
    assert math.hypot(*ports.pose[:2]) < 1e-6


def test_direct_look_against_far_guess_is_confirmed_from_a_viewpoint():
    # the far guess gave the query itself a low EP: a direct look still reads it, and the
    # claim waits for a planned viewpoint instead of trusting one look against the far guess
    objects = {1: ("shampoo_bottle", 1.5, 0.0)}
    ports = FakePorts(objects, {1: {"shampoo_bottle": 0.01}}, n_points=2000)
    m, res = run(ports, ["shampoo_bottle"], "full", ct_points=900)
    assert res.status == "succeeded", res.message
    assert res.found[0].how == "viewpoint"
    assert ports.recognized == [1, 1]
    assert ports.travelled > 0.0
    assert any("against the far guess" in e.message for e in res.events)


def test_sparse_direct_look_is_not_a_claim():
    class Sparse(FakePorts):
        def recognize(self, oid, xy, queries):
            rec = super().recognize(oid, xy, queries)
            rec.n_points = 200 if not self.recognized[:-1] else 800   # the first look is sparse
            return rec
    objects = {1: ("shampoo_bottle", 1.5, 0.0)}
    ports = Sparse(objects, {1: {"shampoo_bottle": 0.9}}, n_points=2000)
    m, res = run(ports, ["shampoo_bottle"], "full", ct_points=900, direct_min_points=450)
    assert res.status == "succeeded"
    assert res.found[0].how == "viewpoint" and len(ports.recognized) == 2
    assert any("only 200 points" in e.message for e in res.events)


def test_empty_direct_look_is_no_evidence_and_is_tried_again_after_a_new_view():
    # C_s comes from the blob's latest detection; from where the robot stopped the position
    # returned no depth at all: no belief update, and another look once the blob is seen again
    class Blind(FakePorts):
        views = 5

        def blobs(self):
            out = super().blobs()
            for b in out:
                b.n_views = self.views
            return out

        def recognize(self, oid, xy, queries):
            if not self.recognized:
                self.recognized.append(oid)
                return Recognition(None, 0.0, {}, 0, 1, None, "no depth within 0.70 m of (1.50, 0.00)")
            return super().recognize(oid, xy, queries)
    ports = Blind({1: ("shampoo_bottle", 1.5, 0.0)}, {1: {"shampoo_bottle": 0.9}}, n_points=2000)
    m = Mission(ports, ["shampoo_bottle"], MissionParams(strategy="full", ct_points=900), vops())
    m.direct_recognitions(ports.blobs())
    assert ports.recognized == [1] and m.remaining == ["shampoo_bottle"]
    assert m.beliefs.of(1).fail_factor == {} and m.beliefs.ep(ports.blobs()[0], "shampoo_bottle") == pytest.approx(0.9)
    m.direct_recognitions(ports.blobs())          # no new view of it: no second look
    assert ports.recognized == [1]
    ports.views = 6
    m.direct_recognitions(ports.blobs())
    assert ports.recognized == [1, 1] and m.found[0].how == "direct"


class BlindCamera(FakePorts):
    """A camera that gives no usable cloud (all NaN: a wall closer than its minimum range) until
    the robot has moved ``blind_until_m`` from where it was at the first look."""
    blind_until_m = 0.3

    def recognize(self, oid, xy, queries):
        if not hasattr(self, "first"):
            self.first = self.pose
        if math.hypot(self.pose[0] - self.first[0], self.pose[1] - self.first[1]) < self.blind_until_m:
            self.recognized.append(oid)
            return Recognition(None, 0.0, {}, 0, 1, None, "no finite point in 1 frame(s) (all NaN or empty)",
                               failed=True, status="could_not_look")
        return super().recognize(oid, xy, queries)


@pytest.mark.parametrize("how,n_points,ct", [("direct", 2000, 900), ("viewpoint", 0, 400)])
def test_a_blind_look_backs_off_and_looks_again(how, n_points, ct):
    # a direct look, or a look from a viewpoint, the camera could not make: the mission backs
    # off and looks again at once; no recognizer failure counted
    ports = BlindCamera({1: ("shampoo_bottle", 2.0, 1.5)}, {1: {"shampoo_bottle": 0.9}}, n_points=n_points)
    m, res = run(ports, ["shampoo_bottle"], "full", ct_points=ct, look_around=False)
    assert res.status == "succeeded", res.message
    assert res.found[0].how == how
    assert m.recognizer_failures == 0
    assert ports.recognized == [1, 1]
    back = [e for e in res.events if "backed off" in e.message]
    assert len(back) == 1 and "all NaN" in back[0].message


def test_a_blind_look_backs_off_straight_away_from_the_object_blind_retries_times():
    ports = BlindCamera({1: ("shampoo_bottle", 2.0, 1.5)}, {1: {"shampoo_bottle": 0.9}}, n_points=2000)
    ports.blind_until_m = 100.0                  # blind wherever it goes
    m = Mission(ports, ["shampoo_bottle"], MissionParams(strategy="full", ct_points=900, blind_retries=2,
                                                         blind_backoff_m=0.4), vops())
    m.direct_recognitions(ports.blobs())
    assert ports.recognized == [1, 1, 1]
    assert m.recognizer_failures == 0 and m.remaining == ["shampoo_bottle"]
    backs = [g for g in ports.goals if math.hypot(g[0], g[1]) > 1e-9]
    assert [round(math.hypot(g[0] - 2.0, g[1] - 1.5), 6) for g in backs] == [2.9, 2.9, 3.3, 3.3]
    assert all(abs(math.remainder(g[2] - math.atan2(1.5 - g[1], 2.0 - g[0]), 2 * math.pi)) < 1e-9 for g in backs)


def test_a_blind_look_that_cannot_back_off_straight_tries_to_the_side():
    class Walled(BlindCamera):
        def navigate_to(self, pose, stop):
            if abs(math.atan2(pose[1], pose[0]) - math.atan2(-1.5, -2.0)) < 1e-6:   # behind: a wall
                return NavOutcome(False, "no path")
            return super().navigate_to(pose, stop)
    ports = Walled({1: ("shampoo_bottle", 2.0, 1.5)}, {1: {"shampoo_bottle": 0.9}}, n_points=2000)
    m, res = run(ports, ["shampoo_bottle"], "full", ct_points=900, look_around=False)
    assert res.status == "succeeded" and ports.recognized == [1, 1]
    side = [g for g in ports.goals if math.hypot(g[0], g[1]) > 1e-9][0]
    assert math.hypot(side[0], side[1]) == pytest.approx(0.4)
    assert abs(math.degrees(math.remainder(math.atan2(side[1], side[0]) - math.atan2(-1.5, -2.0),
                                           2 * math.pi))) == pytest.approx(45.0)


def test_direct_look_giving_a_query_weight_makes_a_low_ep_blob_a_candidate():
    class Unsure(FakePorts):
        def recognize(self, oid, xy, queries):
            rec = super().recognize(oid, xy, queries)
            if len(self.recognized) == 1:     # from afar: "a soda can, or the shampoo"
                return Recognition("soda_can", 0.55, {"soda_can": 0.55, "shampoo_bottle": 0.35}, 800, 1, xy)
            return rec
    objects = {1: ("shampoo_bottle", 1.5, 0.0)}
    ports = Unsure(objects, {1: {"shampoo_bottle": 0.0}}, n_points=2000)
    m, res = run(ports, ["shampoo_bottle"], "full", ct_points=900, hint_probability=0.2)
    assert res.status == "succeeded" and res.found[0].how == "viewpoint"
    ports = Unsure(objects, {1: {"shampoo_bottle": 0.0}}, n_points=2000)
    m, res = run(ports, ["shampoo_bottle"], "full", ct_points=900, hint_probability=0.5, budget_m=20.0)
    assert not res.recovered_all              # below the hint level the far guess's EP 0 stands


def test_blob_on_a_wall_is_not_a_candidate():
    objects = {1: ("shampoo_bottle", 3.0, 0.0), 2: ("shampoo_bottle", 5.0, 2.0)}
    eps = {1: {"shampoo_bottle": 0.9}, 2: {"shampoo_bottle": 0.6}}
    ports = FakePorts(objects, eps)
    g = ports.grid()
    row, col = g.to_cell(5.0, 2.0)
    g.data[row, col - 20:col + 20] = 100          # a 2 m wall through blob 2
    m = Mission(ports, ["shampoo_bottle"], MissionParams(strategy="full", min_blob_views=1), vops())
    assert [b.id for b in m.candidates(ports.blobs())] == [1]
    g.data[row, col - 20:col + 20] = 0
    g.data[row, col - 2:col + 2] = 100            # 20 cm: the object itself, not structure
    assert sorted(b.id for b in m.candidates(ports.blobs())) == [1, 2]


def test_recognizer_errors_are_no_evidence_and_end_the_mission():
    class Broken(FakePorts):
        def recognize(self, oid, xy, queries):
            self.recognized.append(oid)
            return Recognition(None, 0.0, message="no model: set ~model_dir", failed=True)
    objects = {1: ("shampoo_bottle", 3.0, 0.0)}
    ports = Broken(objects, {1: {"shampoo_bottle": 0.9}})
    m, res = run(ports, ["shampoo_bottle"], "full", max_recognizer_failures=2)
    assert res.status == "error" and "no model" in res.message
    assert len(ports.recognized) == 2
    assert m.beliefs.ep(ports.blobs()[0], "shampoo_bottle") == pytest.approx(0.9)   # no belief update


def test_cancel_stops_the_mission():
    objects, eps = scene()
    ports = FakePorts(objects, eps)
    p = MissionParams(strategy="full", min_blob_views=1)
    m = Mission(ports, ["shampoo_bottle", "cookie_pack"], p, vops())
    ports.on_navigate = m.cancel
    res = m.run()
    assert res.status == "cancelled"
    assert res.events[-1].phase == "done"


def test_cancel_from_another_thread():
    objects, eps = scene()
    ports = FakePorts(objects, {k: {} for k in eps})   # nothing promising: explores forever
    p = MissionParams(strategy="full", min_blob_views=1, max_iterations=10000, budget_m=1e4, budget_s=1e6)
    m = Mission(ports, ["shampoo_bottle"], p, vops())
    timer = threading.Timer(0.5, m.cancel)
    timer.start()
    res = m.run()
    timer.cancel()
    assert res.status in ("cancelled", "exhausted")


def test_budget_ends_the_mission():
    objects, eps = scene()
    ports = FakePorts(objects, eps, fail_first={1: 10, 2: 10})
    m, res = run(ports, ["shampoo_bottle", "cookie_pack"], "full", budget_m=5.0)
    assert res.status in ("budget", "exhausted")
    assert not res.recovered_all


@pytest.mark.parametrize("queries,budget,msg", [
    (["no_such_thing"], 60.0, "unknown query 'no_such_thing'"),
    ([], 60.0, "no queries"),
    (["cup", "cup"], 60.0, "distinct"),
    (["cup"], 0.0, "time budget must be > 0"),
])
def test_bad_input_rejected(queries, budget, msg):
    ports = FakePorts({}, {})
    with pytest.raises(MissionInputError, match=msg):
        Mission(ports, queries, MissionParams(budget_s=budget), vops())


def test_unknown_strategy_rejected():
    with pytest.raises(MissionInputError, match="unknown strategy 'fastest'"):
        MissionParams(strategy="fastest")


def test_nothing_at_a_viewpoint_rules_the_blob_out_and_replans():
    objects = {1: ("shampoo_bottle", 3.0, 0.0), 2: ("shampoo_bottle", 5.0, 2.0)}
    ports = FakePorts(objects, {1: {"shampoo_bottle": 0.95}, 2: {"shampoo_bottle": 0.9}})
    real = ports.recognize

    def phantom(oid, xy, queries):       # blob 1 is a phantom: no return near it
        if oid == 1:
            ports.recognized.append(oid)
            return Recognition(None, 0.0, n_points=0, message="no object cluster")
        return real(oid, xy, queries)
    ports.recognize = phantom
    m, res = run(ports, ["shampoo_bottle"], "full")
    assert res.recovered_all and res.found[0].object_id == 2
    assert ports.recognized.count(1) == 1            # not visited again from other viewpoints


def test_fallback_threshold_finds_a_look_alike_the_far_guess_got_wrong():
    # the shampoo looked like the cookie pack from far; once the cookie pack is found elsewhere
    # and nothing is left at 0.45, the renormalized EP (0.077) passes the fallback threshold
    objects = {1: ("cookie_pack", 2.0, 0.0), 2: ("shampoo_bottle", 4.0, 1.0)}
    eps = {1: {"cookie_pack": 0.95, "shampoo_bottle": 0.01},
           2: {"cookie_pack": 0.987, "shampoo_bottle": 0.001}}
    ports = FakePorts(objects, eps)
    m, res = run(ports, ["cookie_pack", "shampoo_bottle"], "full")
    assert res.recovered_all
    assert any("looking at blobs with EP" in e.message for e in res.events)
    m2, res2 = run(FakePorts(objects, eps), ["cookie_pack", "shampoo_bottle"], "full",
                   fallback_ep_threshold=0.0, sweep_ep=0.0)
    assert not res2.recovered_all
    # without the fallback, the last pass over objects never seen up close still finds it
    m3, res3 = run(FakePorts(objects, eps), ["cookie_pack", "shampoo_bottle"], "full",
                   fallback_ep_threshold=0.0, sweep_ep=0.1)
    assert res3.recovered_all
    assert any("last pass" in e.message for e in res3.events)


def test_mapped_floor_seen_only_from_far_is_searched_before_giving_up():
    # the map is all known (no frontier), but the cookie pack 8 m away shows up as a blob only
    # from within 3 m: plain frontier exploration ends the search, coverage exploration finds it
    objects = {1: ("cup", 1.0, 0.5), 2: ("cookie_pack", 7.5, 3.0)}
    eps = {1: {"cookie_pack": 0.01}, 2: {"cookie_pack": 0.9}}
    ports = FakePorts(objects, eps)
    ports.visible_within = 3.0
    m, res = run(ports, ["cookie_pack"], "full", coverage_range_m=4.0)
    assert res.recovered_all
    assert any("not yet seen from within 4 m" in e.message for e in res.events)
    assert any("of the free floor searched" in e.message for e in res.events)
    ports2 = FakePorts(objects, eps)
    ports2.visible_within = 3.0
    m2, res2 = run(ports2, ["cookie_pack"], "full", coverage_range_m=0.0)
    assert not res2.recovered_all and res2.status == "exhausted"


def test_oracle_that_cannot_recognise_does_not_claim_success():
    objects, eps = scene()
    ports = FakePorts(objects, eps, fail_first={-1: 100, -2: 100})   # the oracle's objects
    m, res = run(ports, ["shampoo_bottle", "cookie_pack"], "oracle")
    assert res.status == "exhausted" and not res.found
    assert not any(e.phase == "explore" for e in res.events)


def test_oracle_takes_the_nearest_of_equally_good_viewpoints():
    # a uniform VOP: every angle ties for the best; the first in angle order is behind the
    # object (+x), 2.25 m further than the one facing the robot. A lower bound takes the near one.
    objects = {1: ("shampoo_bottle", 4.0, 0.0), 2: ("cookie_pack", 4.0, -3.0)}
    ports = FakePorts(objects, {})
    m, res = run(ports, ["shampoo_bottle", "cookie_pack"], "oracle")
    assert res.recovered_all
    first = ports.goals[0]
    assert first[0] < 4.0 and math.hypot(first[0] - 4.0, first[1]) == pytest.approx(1.125, abs=0.05)
    # then the cookie pack from its side facing the shampoo's viewpoint: 3 m or so, not 5
    assert res.path_length_m < 2.875 + 3.2


def test_sparse_look_from_a_viewpoint_does_not_rule_a_query_out():
    # a viewpoint serving two blobs saw one of them from 2 m: 171 points, "a juice box,
    # p = 0.72"; the query keeps a (lowered) belief and is found from a later viewpoint
    class Far(FakePorts):
        def recognize(self, oid, xy, queries):
            if oid == 1 and self.recognized.count(1) == 0:
                self.recognized.append(oid)
                return Recognition("soda_can", 0.72, {"soda_can": 0.72}, 171, 1, xy)
            return super().recognize(oid, xy, queries)
    objects = {1: ("shampoo_bottle", 3.0, 0.0)}
    ports = Far(objects, {1: {"shampoo_bottle": 0.9}})
    m, res = run(ports, ["shampoo_bottle"], "full")
    assert res.recovered_all and ports.recognized == [1, 1]
    assert "shampoo_bottle" not in m.beliefs.of(1).ruled_out


def test_sure_sparse_look_still_rules_a_query_out():
    # as few points, but "a glue stick, p = 0.98": ruled out, not visited again
    class Sure(FakePorts):
        def recognize(self, oid, xy, queries):
            self.recognized.append(oid)
            if oid == 1:
                return Recognition("soda_can", 0.98, {"soda_can": 0.98}, 171, 1, xy)
            return Recognition(self.objects[oid][0], 0.9, {self.objects[oid][0]: 0.9}, 500, 1, xy)
    objects = {1: ("soda_can", 3.0, 0.0), 2: ("shampoo_bottle", 5.0, 2.0)}
    ports = Sure(objects, {1: {"shampoo_bottle": 0.95}, 2: {"shampoo_bottle": 0.5}})
    m, res = run(ports, ["shampoo_bottle"], "full")
    assert res.recovered_all and ports.recognized.count(1) == 1
    assert "shampoo_bottle" in m.beliefs.of(1).ruled_out


class FirstThenLater(FakePorts):
    """A clear cloud (C_s 2000) only after the first look; the first look answers ``first``,
    every later one ``later`` (label, probability, points); approaches stop where they start
    (beyond direct_min_m)."""

    def __init__(self, objects, eps, first, later):
        super().__init__(objects, eps)
        self.first, self.later = first, later

    def blobs(self):
        out = super().blobs()
        for b in out:
            b.n_depth_points = 2000 if self.recognized else 0
        return out

    def recognize(self, oid, xy, queries):
        self.recognized.append(oid)
        label, p, n = self.first if len(self.recognized) == 1 else self.later
        return Recognition(label, p, {label: p}, n, 1, xy)

    def approach(self, poses, frames, stop):
        return self.navigate_to(poses[0], stop)


def test_clearer_direct_look_lifts_a_sparse_rule_out():
    # a joint viewpoint read 250 points of the tool pack as a soap bar at p = 0.95 (ruled out);
    # the next stop's cloud had 1033 points of it and read the tool pack at p = 0.82
    ports = FirstThenLater({1: ("shampoo_bottle", 3.0, 0.0)}, {1: {"shampoo_bottle": 0.9}},
                           ("soda_can", 0.95, 250), ("shampoo_bottle", 0.82, 1033))
    m, res = run(ports, ["shampoo_bottle"], "full", look_around=False)
    # the failed look lowered its belief: the blob is a candidate again, confirmed from a viewpoint
    assert res.recovered_all and ports.recognized == [1, 1, 1]
    assert any("against 250 at p=0.95 that ruled it out" in e.message for e in res.events)
    # a clearer look that names no query leaves the rule-out as it was
    ports = FirstThenLater({1: ("shampoo_bottle", 3.0, 0.0)}, {1: {"shampoo_bottle": 0.9}},
                           ("soda_can", 0.95, 250), ("soda_can", 0.95, 1033))
    m, res = run(ports, ["shampoo_bottle"], "full", look_around=False, budget_m=20.0)
    assert not res.recovered_all and "shampoo_bottle" in m.beliefs.of(1).ruled_out


def test_clear_direct_look_after_a_failed_viewpoint_makes_the_blob_a_candidate_again():
    # a cookie pack read as a shampoo bottle at p = 0.61 from a viewpoint (the VOP said 0.999,
    # so its EP fell from 0.99 to 0.09), then as the cookie pack at p = 0.97 from 814 points
    ports = FirstThenLater({1: ("shampoo_bottle", 3.0, 0.0)}, {1: {"shampoo_bottle": 0.99}},
                           ("soda_can", 0.61, 1175), ("shampoo_bottle", 0.97, 814))
    sure = {q: uniform_vop(q, 0.999, edges_m=(0.75, 1.0, 1.25)) for q in KNOWN}
    p = MissionParams(strategy="full", budget_m=20.0, min_blob_views=1, look_around=False,
                      fallback_ep_threshold=0.0)
    m = Mission(ports, ["shampoo_bottle"], p, sure)
    res = m.run()
    assert any("against 1175 at p=0.61 that ruled it out" in e.message for e in res.events)
    assert any("against the far guess" in e.message for e in res.events)
    assert res.recovered_all and res.found[0].how == "viewpoint" and ports.recognized == [1, 1, 1]
    assert m.beliefs.of(1).fail_factor.get("shampoo_bottle", 1.0) == 1.0


@pytest.mark.parametrize("n_points, probability, why", [
    (18, 0.95, "only 18 points)"),                 # < claim_min_points: a phantom once did
    (238, 0.90, "only 238 points at p < 0.95)"),   # a soda can seen from a joint viewpoint
])
def test_sparse_look_naming_a_query_is_no_claim_until_confirmed(n_points, probability, why):
    # no claim: the blob stays a candidate, and a look with a full cloud makes the claim
    class Sparse(FakePorts):
        def recognize(self, oid, xy, queries):
            rec = super().recognize(oid, xy, queries)
            if len(self.recognized) == 1:
                rec.n_points, rec.probability = n_points, probability
            return rec
    ports = Sparse({1: ("shampoo_bottle", 3.0, 0.0)}, {1: {"shampoo_bottle": 0.9}})
    m, res = run(ports, ["shampoo_bottle"], "full")
    assert res.recovered_all and ports.recognized == [1, 1]
    assert any(why + ": not a claim" in e.message for e in res.events)
    assert "shampoo_bottle" not in m.beliefs.of(1).ruled_out


def test_sure_sparse_look_claims():
    class Sure(FakePorts):
        def recognize(self, oid, xy, queries):
            rec = super().recognize(oid, xy, queries)
            rec.n_points, rec.probability = 238, 0.97
            return rec
    ports = Sure({1: ("shampoo_bottle", 3.0, 0.0)}, {1: {"shampoo_bottle": 0.9}})
    m, res = run(ports, ["shampoo_bottle"], "full")
    assert res.recovered_all and ports.recognized == [1]
    assert [(f.query, f.object_id) for f in res.found] == [("shampoo_bottle", 1)]


def test_direct_look_with_fewer_than_ct_points_does_not_rule_a_query_out():
    # the blob's detection had C_s >= C_t, but from where the robot stopped the cloud had 160
    # points, "a shampoo bottle, p = 0.93": the cookie pack keeps a (lowered) belief and is
    # found from a viewpoint, even by a strategy that looks only once
    class Short(FakePorts):
        def recognize(self, oid, xy, queries):
            if not self.recognized:
                self.recognized.append(oid)
                return Recognition("shampoo_bottle", 0.93, {"shampoo_bottle": 0.93}, 160, 1, xy)
            return super().recognize(oid, xy, queries)
    ports = Short({1: ("cookie_pack", 3.0, 0.0)}, {1: {"cookie_pack": 0.9}}, n_points=2000)
    m, res = run(ports, ["cookie_pack"], "gmm_vop", budget_m=30.0)
    assert ports.recognized == [1, 1] and res.recovered_all, res.message
    assert [v["how"] for v in res.visits] == ["direct", "viewpoint"]


def test_finite_steps_keep_to_one_unresolved_target():
    # two unresolved blobs ahead (EP above 0.05, below the candidate threshold): after a step
    # towards A, B's estimate is the closer one, but the next step still goes for A, not back
    objects = {1: ("cup", 6.0, 1.0), 2: ("cup", 6.2, -1.2)}
    ports = FakePorts(objects, {1: {"shampoo_bottle": 0.1}, 2: {"shampoo_bottle": 0.1}})
    m = Mission(ports, ["shampoo_bottle"], MissionParams(strategy="full", min_blob_views=1), vops())
    assert m.exploration.step(ports.blobs())
    first = ports.goals[-1]
    assert first[1] > 0                                   # towards A (the closer at the start)
    ports.objects[2] = ("cup", 4.8, -2.0)                 # B's estimate now nearer (4.0 m) than A (4.6 m)
    assert all(b.distance_m >= 3.5 for b in ports.blobs())    # both still unresolved
    assert m.exploration.step(ports.blobs())
    second = ports.goals[-1]
    ax, ay = 6.0 - first[0], 1.0 - first[1]
    assert (second[0] - first[0]) * ax + (second[1] - first[1]) * ay > 0.9 * 1.5 * math.hypot(ax, ay)


def test_the_ports_notices_are_events_and_in_the_result():
    objects, eps = scene()
    ports = FakePorts(objects, eps)
    ports.pending_notices = ["floor_segmenter restarted (pid 11 -> 42; restart 1)"]
    m, res = run(ports, ["shampoo_bottle", "cookie_pack"], "full")
    assert res.status == "succeeded"
    assert [n for _, n in res.notices] == ["floor_segmenter restarted (pid 11 -> 42; restart 1)"]
    assert any(e.message.startswith("floor_segmenter restarted") and e.data.get("notice") for e in res.events)
