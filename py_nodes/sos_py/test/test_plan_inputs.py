"""Bad input, path lengths on the occupancy grid, parameters."""
import math

import numpy as np
import pytest

from sos_py.plan import (Candidate, GridPathLengths, PlanInputError, PlannerConfig, Viewpoint,
                         load_config, plan_search)
from sos_py.plan.model import build_problem


def _simple():
    return [Candidate(1, {"mug": 0.8})], [Viewpoint(0, (2.0, 0.0), {1: 0.9})]


def test_no_candidates_means_explore():
    plan = plan_search((0, 0), [], [])
    assert plan.status == "explore" and "no candidates" in plan.reason
    assert plan.first_viewpoint is None and plan.to_msg_dict()["root"] == -1
    assert plan_search((0, 0), [], [], queries=[]).status == "done"


@pytest.mark.parametrize("bad", [1.5, -0.1, math.nan, "high"])
def test_bad_probabilities_are_rejected(bad):
    with pytest.raises(PlanInputError, match="probability"):
        plan_search((0, 0), [Candidate(1, {"mug": bad})], [Viewpoint(0, (1, 0), {1: 0.5})])
    with pytest.raises(PlanInputError, match="probability"):
        plan_search((0, 0), [Candidate(1, {"mug": 0.5})], [Viewpoint(0, (1, 0), {1: bad})])
    with pytest.raises(PlanInputError, match="probability"):
        plan_search((0, 0), [Candidate(1, {"mug": 0.5})], [Viewpoint(0, (1, 0), {1: {"mug": bad}})])


def test_malformed_inputs_get_clear_errors():
    cands, vps = _simple()
    with pytest.raises(PlanInputError, match="not a candidate"):
        plan_search((0, 0), cands, [Viewpoint(0, (1, 0), {7: 0.5})])
    with pytest.raises(PlanInputError, match="appears twice"):
        plan_search((0, 0), cands + cands, vps)
    with pytest.raises(PlanInputError, match="appears twice"):
        plan_search((0, 0), cands, vps + vps)
    with pytest.raises(PlanInputError, match="robot position"):
        plan_search((math.nan, 0), cands, vps)
    with pytest.raises(PlanInputError, match="NaN"):
        plan_search((0, 0), cands, vps, path_lengths=np.array([[0, np.nan], [np.nan, 0]]))
    with pytest.raises(PlanInputError, match="shape"):
        plan_search((0, 0), cands, vps, path_lengths=np.zeros((3, 3)))
    with pytest.raises(PlanInputError, match="horizon"):
        PlannerConfig(horizon=0)
    with pytest.raises(PlanInputError, match="unknown planner parameter"):
        PlannerConfig.from_dict({"penalty": 2})


def test_eps_over_one_are_scaled_with_a_note():
    p = build_problem((0, 0), [Candidate(1, {"a": 0.8, "b": 0.7})], [Viewpoint(0, (1, 0), {1: 0.5})])
    assert sum(p.obj_prior[0]) == pytest.approx(1.0)
    assert any("scaled" in n for n in p.notes)


def _room():
    """10 x 10 m room at 0.1 m; a wall at x = 5 m with a door near y = 9 m; a closed box."""
    g = np.zeros((100, 100), dtype=np.int8)
    g[:, 50] = 100
    g[88:95, 50] = 0                       # door
    g[10:20, 70] = g[10:20, 80] = 100      # box around (7.5, 1.5) m
    g[10, 70:81] = g[19, 70:81] = 100
    return g


def test_grid_path_goes_around_the_wall():
    f = GridPathLengths(_room(), 0.1)
    pts = np.array([[2.0, 2.0], [8.0, 2.0], [2.5, 2.0]])
    M = f(pts)
    straight = 6.0
    around = math.hypot(3.0, 7.1) + math.hypot(3.0, 7.1)   # via the door
    assert M[0, 1] > straight * 1.5
    assert M[0, 1] == pytest.approx(around, rel=0.08)
    assert M[0, 2] == pytest.approx(0.5, abs=0.1)
    assert M[0, 1] == pytest.approx(M[1, 0], rel=1e-6)


def test_unreachable_viewpoints_are_dropped_with_a_reason():
    f = GridPathLengths(_room(), 0.1)
    cands = [Candidate(1, {"mug": 0.8}), Candidate(2, {"mug": 0.8})]
    vps = [Viewpoint(0, (7.5, 1.5), {1: 0.9}),      # inside the closed box
           Viewpoint(1, (3.0, 3.0), {2: 0.9})]
    plan = plan_search((2.0, 2.0), cands, vps, path_lengths=f)
    assert plan.status == "plan"
    assert [d[0] for d in plan.dropped] == [0] and "unreachable" in plan.dropped[0][1]
    assert plan.first_viewpoint == 1
    only_box = plan_search((2.0, 2.0), cands[:1], vps[:1], path_lengths=f)
    assert only_box.status == "explore" and only_box.dropped


def test_inflation_closes_a_narrow_door():
    g = _room()
    open_ = GridPathLengths(g, 0.1)(np.array([[2.0, 2.0], [8.0, 2.0]]))
    shut = GridPathLengths(g, 0.1, inflation_radius_m=0.5)(np.array([[2.0, 2.0], [8.0, 2.0]]))
    assert math.isfinite(open_[0, 1]) and not math.isfinite(shut[0, 1])


def test_plan_yaml_loads_and_matches_the_defaults():
    cfg = load_config()
    assert cfg == PlannerConfig()
