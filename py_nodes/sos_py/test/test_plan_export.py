"""The plan as sos_msgs dicts and as a drawing."""
import re
import shutil
from pathlib import Path

import pytest

from sos_py.common.config import workspace_root
from sos_py.plan import Candidate, PlannerConfig, Viewpoint, plan_search
from sos_py.plan.export import write_dot


def _plan():
    cands = [Candidate(1, {"a": 0.9}), Candidate(2, {"b": 0.7})]
    vps = [Viewpoint(0, (3.0, 0.0), {1: 0.7, 2: 0.6}), Viewpoint(1, (3.0, 2.0), {1: 0.9}),
           Viewpoint(2, (3.0, -2.0), {2: 0.9})]
    return plan_search((0.0, 0.0), cands, vps, config=PlannerConfig(horizon=3))


def _msg_fields(name):
    text = (workspace_root() / "src" / "sos_msgs" / "msg" / name).read_text()
    out = []
    for line in text.splitlines():
        line = line.split("#")[0].strip()
        if not line or "=" in line:
            continue
        typ, field = line.split()[:2]
        if typ != "Header":
            out.append(field)
    return out


def test_msg_dict_has_exactly_the_message_fields():
    d = _plan().to_msg_dict()
    assert set(d) == set(_msg_fields("SearchPlan.msg"))
    for n in d["nodes"]:
        assert set(n) == set(_msg_fields("PlanNode.msg"))


def test_msg_dict_is_a_consistent_tree():
    plan = _plan()
    d = plan.to_msg_dict()
    nodes = {n["id"]: n for n in d["nodes"]}
    assert nodes[d["root"]]["type"] == 0
    assert d["chosen_viewpoints"][0] == plan.first_viewpoint
    for n in d["nodes"]:
        if n["type"] == 1:
            assert len(n["children"]) == len(n["outcome_labels"]) >= 2
            ps = sum(nodes[c]["probability"] for c in n["children"])
            assert ps == pytest.approx(1.0)
            u = sum(nodes[c]["probability"] * nodes[c]["utility"] for c in n["children"])
            assert u == pytest.approx(n["utility"])
        elif n["type"] == 0:
            assert len(n["children"]) == 1 and nodes[n["children"][0]]["type"] == 1
        else:
            assert n["children"] == []
    assert d["optimal"] and d["utility_bound"] == pytest.approx(d["expected_utility"])


def test_dot_drawing(tmp_path: Path):
    plan = _plan()
    dot = plan.to_dot(title="test")
    assert dot.startswith("digraph plan {") and dot.rstrip().endswith("}")
    assert len(re.findall(r"shape=circle, label=", dot)) == sum(n.type == 1 for n in plan.nodes)
    assert "color=\"blue\"" in dot and "style=dashed" in dot
    if shutil.which("dot") is None:
        pytest.skip("graphviz not installed")
    files = write_dot(plan, str(tmp_path / "g.dot"))
    png = Path(files[1])
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_explore_plan_exports():
    plan = plan_search((0, 0), [], [])
    d = plan.to_msg_dict()
    assert d["root"] == -1 and d["nodes"] == [] and d["chosen_viewpoints"] == []
    assert "explore" in plan.to_dot()
