"""Tier 1: every parameter is declared once; the package's YAML files and the README's parameter
lists are what the declarations give (./sos params --write makes them)."""
import dataclasses
import importlib.util

import pytest
import yaml

from sos_py.common.config import workspace_root
from sos_py.common.params import Param, ParamError, describe, params_dataclass
from sos_py.common.paramfiles import FILES, NODES, ParamFile, render, render_readme, stale, values


NO_NODES = importlib.util.find_spec("rospy") is None or importlib.util.find_spec("sos_msgs") is None


@pytest.mark.parametrize("pf", FILES, ids=lambda pf: pf.name)
def test_committed_yaml_is_what_the_spec_gives(pf):
    if pf.node and NO_NODES:
        pytest.skip("the node scripts need rospy and sos_msgs (source devel/setup.bash)")
    path = workspace_root() / "py_nodes" / "sos_py" / "config" / pf.name
    assert path.read_text() == render(pf), f"{pf.name} differs from its spec: run ./sos params --write"
    assert yaml.safe_load(path.read_text()) == values(pf)


@pytest.mark.skipif(NO_NODES, reason="the node scripts need rospy and sos_msgs (source devel/setup.bash)")
def test_readme_parameter_lists_are_what_the_nodes_declare():
    text = (workspace_root() / "README.md").read_text()
    for node in NODES:
        assert f"<!-- params {node} -->" in text, f"README has no parameter list of {node}"
    assert stale(workspace_root(), readme=True) == [], "run ./sos params --write"


def test_yaml_holds_the_dataclass_defaults():
    from sos_py.floor.params import FloorParams
    from sos_py.mission.model import MissionParams
    from sos_py.plan.model import PlannerConfig
    for cls, name, root in [(MissionParams, "mission.yaml", "mission"), (PlannerConfig, "plan.yaml", "planner"),
                            (FloorParams, "floor.yaml", "floor")]:
        data = yaml.safe_load((workspace_root() / "py_nodes/sos_py/config" / name).read_text())[root]
        assert cls.from_dict(data) == cls(), name


SPEC = [Param("a/b", 1.5, "a length", 0.0, 2.0, unit="m"), Param("a/c", True, "a switch"),
        Param("d", "x", "a name"), Param("e", [1, 2], "a pair"), Param("f", 3, "a count", 1, 9)]


def test_rendered_file_nests_by_slash_and_comments_unit_doc_and_range():
    pf = ParamFile("t.yaml", "head", lambda: SPEC, root="top", groups=lambda: {"a": "group a"})
    text = render(pf)
    assert text.splitlines() == [
        "# head", "top:",
        "  a:                        # group a",
        "    b: 1.5                  # m, a length [0, 2]",
        "    c: true                 # a switch",
        "  d: x                      # a name",
        "  e: [1, 2]                 # a pair",
        "  f: 3                      # a count [1, 9]"]
    assert yaml.safe_load(text) == values(pf) == {"top": {"a": {"b": 1.5, "c": True}, "d": "x", "e": [1, 2], "f": 3}}


def test_readme_block_is_rewritten_between_its_markers_only():
    text = "before\n<!-- params n -->\n- stale line\n<!-- /params -->\nafter\n"
    out = render_readme(text, lambda name: SPEC[:1])
    assert out == "before\n<!-- params n -->\n- `~a/b` (float, `1.5`, m) [0, 2]: a length\n<!-- /params -->\nafter\n"
    assert describe(SPEC[2:3]) == "- `~d` (str, `x`): a name"


@params_dataclass(SPEC, error=ValueError, what="test parameter")
class _P:
    def __post_init__(self):
        if self.d == "bad":
            raise ValueError("d is bad")


@pytest.mark.parametrize("kw, message", [
    ({"a_b": 2.5}, r"test parameter a/b = 2.5 is outside \[0, 2\] \(m, a length\)"),
    ({"f": 0}, r"test parameter f = 0 is outside \[1, 9\]"),
    ({"f": 1.5}, "test parameter f must be a whole number"),
    ({"a_c": 1}, "test parameter a/c must be true or false"),
    ({"d": 3}, "test parameter d must be a string"),
    ({"d": "bad"}, "d is bad"),                      # the class's own check runs after the spec's
    ({"e": "12"}, "test parameter e must be a list"),
])
def test_dataclass_from_spec_checks_types_and_ranges(kw, message):
    with pytest.raises(ValueError, match=message):
        _P(**kw)


def test_dataclass_from_spec_fields_defaults_and_from_dict():
    assert [f.name for f in dataclasses.fields(_P)] == ["a_b", "a_c", "d", "e", "f"]
    p = _P.from_dict({"a/b": 1, "f": 4})
    assert (p.a_b, type(p.a_b), p.f, p.e) == (1.0, float, 4, [1, 2])
    assert _P().e is not _P().e                     # mutable defaults are not shared
    with pytest.raises(ValueError, match=r"unknown test parameter\(s\): a_bb \(did you mean 'a_b'\?\)"):
        _P.from_dict({"a_bb": 1})
    with pytest.raises(ParamError):
        SPEC[0].convert("1")
