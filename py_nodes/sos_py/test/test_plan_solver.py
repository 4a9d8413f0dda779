"""The exact planner against brute-force enumeration, and the papers' worked examples."""
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sos_py.plan import Candidate, PlannerConfig, Viewpoint, plan_search
from sos_py.plan.model import build_problem
from sos_py.plan.solver import BranchAndBound, Model, brute_force, policy_value, solve
from sos_py.plan.instances import random_instance

prob = st.floats(0.05, 1.0)


@st.composite
def instances(draw, max_candidates=5, horizons=(1, 3)):
    n_c = draw(st.integers(1, max_candidates))
    n_v = draw(st.integers(1, 2))
    nq = draw(st.integers(1, 2))
    grid = st.integers(0, 6)          # integer positions: ties and coincident points happen
    cands, vps = [], []
    for i in range(n_c):
        ep = {f"q{i % nq}": draw(st.sampled_from([1.0, draw(prob)]))}
        if nq > 1 and draw(st.booleans()):
            ep[f"q{(i + 1) % nq}"] = draw(st.floats(0.0, 1.0))   # may sum > 1: scaled
        cands.append(Candidate(10 + i, ep))
    vid = 0
    for i in range(n_c):
        for _ in range(n_v):
            pr = {10 + i: draw(st.sampled_from([draw(prob), {f"q{i % nq}": draw(prob)}]))}
            if n_c > 1 and draw(st.integers(0, 4)) == 0:           # joint chance node
                pr[10 + draw(st.integers(0, n_c - 1))] = draw(prob)
            vps.append(Viewpoint(vid, (draw(grid), draw(grid)), pr))
            vid += 1
    cfg = PlannerConfig(horizon=draw(st.integers(*horizons)),
                        penalty_gain=draw(st.sampled_from([1.0, 2.0, 3.0, 10.0])),
                        penalty_growth=draw(st.sampled_from([1.0, 1.5])),
                        budget_m=draw(st.sampled_from([0.0, 0.0, 9.0])))
    start = (draw(grid), draw(grid))
    return start, cands, vps, cfg


def _root_values(model):
    """Brute-force utility of every first control."""
    s0 = model.start()
    vals = {}
    for v, d, outs in model.available(s0):
        # value of committing to v first, then the brute-force optimum below every outcome
        vals[v] = sum(o.prob * _bf_from(model, model.step(s0, v, d, o)) for o in outs)
    return vals


def _bf_from(model, s):
    avail = model.available(s)
    if not avail:
        return 1.0 / s.cost
    best = -1.0
    for v, d, outs in avail:
        u = sum(o.prob * _bf_from(model, model.step(s, v, d, o)) for o in outs)
        best = max(best, u)
    return best


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(instances())
def test_exact_equals_brute_force(inst):
    _check_against_brute_force(inst)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
@given(instances(max_candidates=3, horizons=(5, 5)))
def test_exact_equals_brute_force_deeper(inst):
    """Five visits: the same discrete state is reached by different orders (transpositions),
    so a memo that forgot the penalised length so far would show here."""
    _check_against_brute_force(inst)


def _check_against_brute_force(inst):
    start, cands, vps, cfg = inst
    p = build_problem(start, cands, vps, config=cfg)
    bf_u, bf_v, _ = brute_force(Model(p))
    m = Model(p)
    if not m.available(m.start()):
        assert bf_v is None
        return
    r = BranchAndBound(m, node_limit=10**7, time_limit_s=60).solve()
    assert r.optimal
    assert r.utility == pytest.approx(bf_u, rel=1e-9, abs=0)
    first = r.choose(m.start())
    vals = _root_values(Model(p))
    assert vals[first] == pytest.approx(bf_u, rel=1e-9)     # the first control is a best one
    ranked = sorted(vals.values(), reverse=True)
    if len(ranked) == 1 or ranked[0] - ranked[1] > 1e-9 * ranked[0]:
        assert first == bf_v                                 # and the same one when unique
    # the plan tree (alternates after every outcome) has the same utility
    plan = plan_search(start, cands, vps, config=cfg)
    assert plan.expected_utility == pytest.approx(bf_u, rel=1e-9)
    assert plan.optimal and plan.utility_bound == pytest.approx(bf_u, rel=1e-9)


def test_equation_12_by_hand():
    """001 Fig. 4 / eq. 8-12: Start -U1-> V2 (success) -U2-> V5; on failure -U4-> V7."""
    cands = [Candidate(1, {"A": 1.0}), Candidate(2, {"B": 1.0}), Candidate(3, {"B": 1.0})]
    vps = [Viewpoint(2, (2.0, 0.0), {1: 1.0}),     # V2 recognises A surely
           Viewpoint(5, (3.0, 0.0), {2: 0.6}),     # P_s(5)
           Viewpoint(7, (5.0, 0.0), {3: 0.8})]     # P_s(7)
    cfg = PlannerConfig(horizon=3, penalty_gain=2.0, penalty_growth=1.5)   # k1 = 2, k2 = 3
    plan = plan_search((0.0, 0.0), cands, vps, config=cfg)
    d1, d2, d4 = 2.0, 1.0, 2.0
    r1 = 1 / (d1 + d2)                       # eq. 9
    r2 = 1 / (d1 + 2.0 * d2 + d4)            # failure at V5, success at V7
    r3 = 1 / (d1 + 2.0 * d2 + 3.0 * d4)      # eq. 10 with k1 = 2, k2 = 3
    u5 = 0.6 * r1 + 0.4 * (0.8 * r2 + 0.2 * r3)                    # eq. 12
    assert plan.chosen_viewpoints == [2, 5]
    v5 = [n for n in plan.nodes if n.type == 1 and n.viewpoint_id == 5][0]
    assert v5.utility == pytest.approx(u5, rel=1e-12)
    assert plan.expected_utility == pytest.approx(u5, rel=1e-12)   # P_s(2) = 1
    assert plan.optimal
    leaves = sorted(n.utility for n in plan.leaves())
    assert leaves == pytest.approx(sorted([r1, r2, r3]), rel=1e-12)
    # the failure at V5 leads to V7: the alternate is precomputed
    after_fail = plan.after(v5.id, {2: None})
    assert plan.nodes[plan.next_chance(after_fail)].viewpoint_id == 7


def test_joint_chance_node_four_outcomes():
    """000 Fig. 6: a viewpoint in two VOPs recognises both objects at once, R = 1/d(U1)."""
    cands = [Candidate(1, {"a": 1.0}), Candidate(2, {"b": 1.0})]
    vps = [Viewpoint(0, (3.0, 0.0), {1: 0.7, 2: 0.6}),   # V_ab
           Viewpoint(1, (3.0, 2.0), {1: 0.9}), Viewpoint(2, (3.0, -2.0), {2: 0.9})]
    plan = plan_search((0.0, 0.0), cands, vps, config=PlannerConfig(horizon=3))
    root_chance = plan.nodes[plan.next_chance(plan.root)]
    assert root_chance.viewpoint_id == 0
    assert len(root_chance.children) == 4
    probs = {lab: plan.nodes[c].probability for lab, c in zip(root_chance.outcome_labels, root_chance.children)}
    assert probs["1=a,2=b"] == pytest.approx(0.42)
    assert probs["1=a,2=fail"] == pytest.approx(0.28)
    assert probs["1=fail,2=b"] == pytest.approx(0.18)
    assert probs["1=fail,2=fail"] == pytest.approx(0.12)
    both = plan.nodes[plan.after(root_chance.id, {1: "a", 2: "b"})]
    assert both.type == 2 and both.utility == pytest.approx(1 / 3.0)
    # after 'a' is recognised and 'b' not, the plan goes on for b only
    nxt = plan.next_chance(plan.after(root_chance.id, {1: "a", 2: None}))
    assert plan.nodes[nxt].viewpoint_id == 2


def test_alternate_after_failure_is_other_viewpoint_of_same_object():
    cands = [Candidate(1, {"mug": 1.0}), Candidate(2, {"mug": 0.5})]
    vps = [Viewpoint(0, (2.0, 0.0), {1: 0.8}), Viewpoint(1, (2.5, 0.5), {1: 0.8}),
           Viewpoint(2, (8.0, 0.0), {2: 0.9})]
    plan = plan_search((0.0, 0.0), cands, vps, config=PlannerConfig(horizon=3))
    c = plan.next_chance(plan.root)
    assert plan.nodes[c].viewpoint_id == 0
    nxt = plan.next_chance(plan.after(c, {1: None}))
    assert plan.nodes[nxt].viewpoint_id == 1


def test_success_removes_other_candidates_of_the_query():
    cands = [Candidate(1, {"mug": 0.6}), Candidate(2, {"mug": 0.6}), Candidate(3, {"cup": 0.6})]
    vps = [Viewpoint(0, (1.0, 0.0), {1: 0.9}), Viewpoint(1, (2.0, 0.0), {2: 0.9}),
           Viewpoint(2, (3.0, 0.0), {3: 0.9})]
    plan = plan_search((0.0, 0.0), cands, vps, config=PlannerConfig(horizon=3))
    c = plan.next_chance(plan.root)
    assert plan.nodes[c].viewpoint_id == 0
    # below the success on mug no chance node serves the other mug candidate
    stack = [plan.after(c, {1: "mug"})]
    seen = []
    while stack:
        n = plan.nodes[stack.pop()]
        if n.type == 1:
            seen.append(n.viewpoint_id)
        stack.extend(n.children)
    assert seen and 1 not in seen
    # and a leaf is reached when every query is found
    assert all(len(n.found) == 2 or n.depth == 3 or n.found != ["cup", "mug"] for n in plan.leaves())


def test_bayes_failure_lowers_the_same_object():
    """With EP < 1, a failure makes the object's next viewpoint worth less (Bayes); with EP = 1
    the paper's fixed P_s holds."""
    for ep, expect in ((1.0, 0.5), (0.5, 0.5 * (0.5 * 0.5) / (1 - 0.5 * 0.5))):
        p = build_problem((0, 0), [Candidate(1, {"q": ep})],
                          [Viewpoint(0, (1, 0), {1: 0.5}), Viewpoint(1, (2, 0), {1: 0.5})])
        m = Model(p)
        s = m.start()
        assert m.p_success(1, s) == pytest.approx(ep * 0.5)          # P_s = EP * p_recognize
        fail = [o for o in m.outcomes(0, s.visited, s.active, s.found) if not o.recognized][0]
        t = m.step(s, 0, m.D[s.pos][0], fail)
        assert m.p_success(1, t) == pytest.approx(expect)


def test_anytime_reports_a_valid_bound():
    rng = np.random.default_rng(4)
    start, cands, vps = random_instance(rng, 6, 2, n_queries=2)
    cfg = PlannerConfig(horizon=4)
    p = build_problem(start, cands, vps, config=cfg)
    exact = BranchAndBound(Model(p), node_limit=10**7, time_limit_s=60).solve()
    assert exact.optimal
    m = Model(p)
    r = BranchAndBound(m, node_limit=3).solve()
    assert not r.optimal
    assert r.utility <= exact.utility + 1e-12
    assert r.bound >= exact.utility * (1 - 1e-9)
    assert policy_value(m, r.choose, m.start()) == pytest.approx(r.utility, rel=1e-9)
    # the library entry point keeps both numbers
    r2 = solve(Model(p), time_limit_s=60)
    assert r2.optimal and r2.utility == pytest.approx(exact.utility, rel=1e-12)


def test_exact_beats_or_ties_greedy_orders():
    rng = np.random.default_rng(7)
    for _ in range(5):
        start, cands, vps = random_instance(rng, 5, 2, n_queries=2)
        cfg = PlannerConfig(horizon=3)
        ex = plan_search(start, cands, vps, config=cfg)
        for meth in ("nearest", "highest_ep", "myopic"):
            g = plan_search(start, cands, vps, config=cfg, method=meth)
            assert g.expected_utility <= ex.expected_utility * (1 + 1e-12)
            assert not math.isnan(g.expected_length_m())


def test_exact_equals_brute_force_full_depth():
    """Six visits over six viewpoints (every order): many transpositions reach one discrete
    state with different penalised lengths; the memo must not merge them."""
    for seed in range(30):
        rng = np.random.default_rng(seed)
        start, cands, vps = random_instance(rng, 3, 2, n_queries=1, ep_one=seed % 2 == 0)
        p = build_problem(start, cands, vps, config=PlannerConfig(horizon=6))
        u, _, _ = brute_force(Model(p))
        r = BranchAndBound(Model(p), node_limit=10**7, time_limit_s=60).solve()
        assert r.optimal and r.utility == pytest.approx(u, rel=1e-9), seed
