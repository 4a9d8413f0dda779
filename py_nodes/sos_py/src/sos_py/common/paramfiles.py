"""The package's parameter files and the README's parameter lists, made from the ``Param`` specs.

Each parameter is declared once (``sos_py.common.params.Param``: name, default and so type, unit,
range, doc). ``config/<file>.yaml`` (what the launch files load and ``--params`` overrides) and
the lists between ``<!-- params NODE -->`` and ``<!-- /params -->`` in the READMEs (the
workspace's and the modules') are written
from the specs by ``./sos params --write``; ``./sos params`` (and a pytest) fails when a
committed file differs from what the specs give, so a value is changed in one place.
"""
from __future__ import annotations

import argparse
import dataclasses
import re
import sys
import textwrap
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

from sos_py.common.params import Param, _yaml_scalar

COMMENT_COLUMN = 28
WIDTH = 110


@dataclass
class ParamFile:
    """One YAML file of the package's config/: ``header`` comment lines, then the specs' values
    under ``root`` (None = at top level), nested by the ``/`` in the names."""
    name: str
    header: str
    specs: Callable[[], list[Param]]           # lazy: imports the module that declares them
    root: str | None = None
    groups: Callable[[], dict[str, str]] = dict    # lazy: "group/sub" -> comment on its line
    node: bool = False                             # the specs are a node script's (need rospy)


def _comment(head: str, doc: str) -> list[str]:
    """``head`` then ``# doc`` from COMMENT_COLUMN, wrapped to WIDTH with ``#   `` continuations."""
    if not doc:
        return [head]
    col = max(COMMENT_COLUMN, len(head) + 1)
    i = doc.rfind(" [") if doc.endswith("]") else doc.rfind(" (") if doc.endswith(")") else -1
    if i >= 0:      # a range stays on one line
        doc = doc[:i + 1] + doc[i + 1:].replace(" ", "\0")
    parts = [p.replace("\0", " ") for p in textwrap.wrap(doc, max(30, WIDTH - col - 2))]
    lines = [head.ljust(col) + "# " + parts[0]]
    lines += [" " * col + "#   " + p for p in parts[1:]]
    return lines


def render(pf: ParamFile) -> str:
    out = ["# " + line if line else "#" for line in pf.header.strip("\n").split("\n")]
    base = 0
    if pf.root is not None:
        out.append(f"{pf.root}:")
        base = 1
    opened: list[str] = []
    comments = pf.groups()
    for p in pf.specs():
        *groups, leaf = p.name.split("/")
        common = 0
        while common < min(len(groups), len(opened)) and groups[common] == opened[common]:
            common += 1
        for depth in range(common, len(groups)):
            key = "/".join(groups[:depth + 1])
            out += _comment("  " * (base + depth) + f"{groups[depth]}:", comments.get(key, ""))
        opened = groups
        head = "  " * (base + len(groups)) + f"{leaf}: {_yaml_scalar(p.default)}"
        out += _comment(head, p.doc())
    return "\n".join(out) + "\n"


def values(pf: ParamFile) -> dict:
    """The nested mapping ``render(pf)`` holds (what yaml.safe_load gives back)."""
    tree: dict = {}
    for p in pf.specs():
        *groups, leaf = p.name.split("/")
        node = tree
        for g in groups:
            node = node.setdefault(g, {})
        node[leaf] = list(p.default) if isinstance(p.default, tuple) else p.default
    return {pf.root: tree} if pf.root is not None else tree


# ----------------------------------------------------------------------------- the files
def _mission():
    from sos_py.mission.model import SPEC
    return SPEC


def _plan():
    from sos_py.plan.model import CONFIG_SPEC
    return CONFIG_SPEC


def _floor():
    from sos_py.floor.params import FLOOR_SPEC
    return FLOOR_SPEC


def _floor_groups():
    from sos_py.floor.params import FLOOR_GROUPS
    return FLOOR_GROUPS


def _nav():
    from sos_py.nav.explore import VIEW_DISTANCE
    from sos_py.nav.follower import FOLLOW_SPEC
    from sos_py.nav.frontier import FRONTIER_SPEC
    from sos_py.nav.navigator import IN_NAV_YAML, NAV_SPEC
    from sos_py.nav.planner import PLAN_SPEC

    def under(prefix, spec, skip=()):
        return [dataclasses.replace(p, name=prefix + p.name) for p in spec if p.name not in skip]
    return (under("navigation/", [p for p in NAV_SPEC if p.name in IN_NAV_YAML])
            + under("navigation/plan/", PLAN_SPEC, ("robot_radius",))
            + under("navigation/follow/", FOLLOW_SPEC)
            + under("exploration/", FRONTIER_SPEC + [VIEW_DISTANCE], ("robot_radius",)))


def _vop():
    from sos_py.vop.config import VOP_DIR
    from sos_py.vop.train import TRAIN_SPEC
    from sos_py.vop.viewpoints import CAMERA_FIELDS, VIEWPOINT_SPEC
    return ([VOP_DIR] + [dataclasses.replace(p, name="train/" + p.name) for p in TRAIN_SPEC]
            + [dataclasses.replace(p, name="viewpoints/" + p.name) for p in VIEWPOINT_SPEC
               if p.name not in CAMERA_FIELDS])


SIM_FILE = ("rate", "lockstep", "real_time_factor", "lockstep_wait_for", "lockstep_timeout", "cmd_vel_timeout",
            "publish_points", "ground_truth_segmentation", "noise_seed", "odom/", "frames/")
SIM_GROUPS = {"odom": "odometry error (fixed biases and random walks); the Kobuki's heading is the gyro's",
              "room": "rooms lit like rooms, with kinect.yaml realism on (sos_py/sim/lighting.py)",
              "room/gloss": "lamps' highlights on the floor, by floor type: [strength, Blinn-Phong shininess]"}


def _sim():
    from sos_py.sim.lighting import ROOM_SPEC
    node = [p for p in node_spec("simulator") if p.name in SIM_FILE or p.name.startswith(SIM_FILE[-2:])]
    return node + [dataclasses.replace(p, name="room/" + p.name) for p in ROOM_SPEC]


FILES = [
    ParamFile("mission.yaml", """\
The search mission (sos_py.mission): executive node (private ~mission/ parameters), ./sos demo and
./sos bench mission read the same values. Papers: 002 sec. III, 000 sec. 3.2 / 4.4, 001 sec. III-A.
Made from sos_py/mission/model.py SPEC by ./sos params --write: edit the SPEC, not this file.""",
              _mission, root="mission"),
    ParamFile("plan.yaml", """\
Decision-analysis graph planner (sos_py.plan; papers 001 III-F eq. 7-12, 000 3.7).
Loaded by the planner node (private parameters ~planner/...) and ./sos bench planner.
Made from sos_py/plan/model.py CONFIG_SPEC by ./sos params --write: edit the spec, not this file.""",
              _plan, root="planner"),
    ParamFile("floor.yaml", """\
Floor segmenter (sos_py.floor, node floor_segmenter): find small objects on the floor from far
(papers 002 III-A, 000 3.3). Loaded by the launch file under ~ and by ./sos segment / bench.
Made from sos_py/floor/params.py FLOOR_SPEC by ./sos params --write: edit the spec, not this file.""",
              _floor, root="floor", groups=_floor_groups),
    ParamFile("nav.yaml", """\
Navigation and exploration parameters (sos_py.nav). Loaded by launch/navigation.launch into
the navigator's private namespace and read by ./sos bench mapping. The robot radius and speed
limits come from catkin_ws_config/robot.yaml unless set here.
Made from sos_py/nav/{navigator,planner,follower,frontier,explore}.py specs by ./sos params --write.""",
              _nav),
    ParamFile("vop.yaml", """\
Viewpoint planning (sos_py.vop): VOP training, CVOPs, viewpoints and approach trajectories.
Papers: 000 sec. 3.5.2 / 3.6, 001 sec. III-D / III-F. Loaded by the viewpoint_planner node
(private parameters ~vop/...) and by ./sos train vop / ./sos bench vop; the camera mount comes from
catkin_ws_config/robot.yaml. Made from sos_py/vop/{config,train,viewpoints}.py specs by ./sos params --write.""",
              _vop, root="vop"),
    ParamFile("sim.yaml", """\
simulator: PyBullet TurtleBot 2 + Kinect (sos_py/sim). Robot size, speed limits and the camera
pose come from catkin_ws_config/robot.yaml, the Kinect model from kinect.yaml; these are the
simulator's own values. Loaded into the node's private namespace by launch/sim.launch; room is
read by sos_py/sim/lighting.py. Made from nodes/simulator's PARAMS and sim/lighting.py ROOM_SPEC
by ./sos params --write.""",
              _sim, node=True, groups=lambda: SIM_GROUPS),
    ParamFile("pixel_to_ground.yaml", """\
pixel_to_ground: where a clicked image pixel lies on the floor (pinhole model).
Camera pose comes from catkin_ws_config/robot.yaml (camera/mast_height, camera/tilt_deg)
unless tf gives it; these are the node's own values. Made from nodes/pixel_to_ground's PARAMS
by ./sos params --write.""",
              lambda: [p for p in node_spec("pixel_to_ground") if p.name == "frame_id"], node=True),
]


# ----------------------------------------------------------------------------- README lists
# Nodes whose private parameters the README lists between <!-- params NAME --> markers; their
# specs are the PARAMS (or NODE_PARAMS) lists of the node scripts in nodes/.
NODES = ["simulator", "floor_segmenter", "far_guess", "navigator", "viewpoint_planner", "planner",
         "executive", "pixel_to_ground"]
# A marker may also name a file of FILES (<!-- params nav.yaml -->): its parameters as a node
# that loads it into its private namespace sees them.
_MARKER = re.compile(r"(<!-- params ([\w.]+) -->\n)(.*?)(<!-- /params -->)", re.S)


def node_spec(name: str) -> list[Param]:
    """The parameter list a node script declares (imports the script: it needs rospy)."""
    import importlib.machinery
    import importlib.util

    from sos_py.common.config import package_dir
    path = package_dir("sos_py") / "nodes" / name
    loader = importlib.machinery.SourceFileLoader(f"_sos_node_{name}", str(path))
    spec = importlib.util.spec_from_loader(loader.name, loader)
    module = importlib.util.module_from_spec(spec)
    loader.exec_module(module)
    return getattr(module, "NODE_PARAMS", None) or module.PARAMS


def render_readme(text: str, spec_of: Callable[[str], list[Param]] = node_spec) -> str:
    """``text`` with every marked parameter list rewritten from its node's spec."""
    from sos_py.common.params import describe

    files = {pf.name: pf for pf in FILES}

    def block(m):
        name = m.group(2)
        if name in files:
            pf = files[name]
            spec = [dataclasses.replace(p, name=f"{pf.root}/{p.name}") for p in pf.specs()] if pf.root else pf.specs()
        else:
            spec = spec_of(name)
        return m.group(1) + describe(spec) + "\n" + m.group(4)
    return _MARKER.sub(block, text)


# ----------------------------------------------------------------------------- check / write
def targets(root: Path, readme: bool = True) -> list[tuple[Path, str]]:
    """(path, the text the specs give) for every generated file under the workspace ``root``."""
    cfg = root / "py_nodes" / "sos_py" / "config"
    out = [(cfg / pf.name, render(pf)) for pf in FILES]
    if readme:
        for path in [root / "README.md"] + sorted((root / "py_nodes" / "sos_py" / "src" / "sos_py").glob("*/README.md")):
            text = path.read_text()
            if _MARKER.search(text):
                out.append((path, render_readme(text)))
    return out


def stale(root: Path, readme: bool = True) -> list[Path]:
    return [p for p, text in targets(root, readme) if not p.exists() or p.read_text() != text]


def main(argv: list[str]) -> int:
    from sos_py.common.config import workspace_root
    ap = argparse.ArgumentParser(prog="sos params", description=__doc__.split("\n")[0])
    ap.add_argument("--write", action="store_true", help="rewrite the files that differ")
    a = ap.parse_args(argv)
    root = workspace_root()
    bad = stale(root)
    if a.write:
        for path, text in targets(root):
            if path in bad:
                path.write_text(text)
                print(f"sos params: wrote {path.relative_to(root)}")
        return 0
    for path in bad:
        print(f"sos params: {path.relative_to(root)} differs from the specs (./sos params --write)",
              file=sys.stderr)
    return 1 if bad else 0

