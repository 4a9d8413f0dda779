"""Load the workspace's YAML parameter files so benchmarks see the same values as launch files."""
from __future__ import annotations

import os
from pathlib import Path

import yaml


def workspace_root() -> Path:
    """The catkin workspace root (the repository): $SOS_ROOT, else found from this file when it
    runs from the source tree. An install space has no workspace: find package files with
    ``package_dir``/``data_path`` instead."""
    env = os.environ.get("SOS_ROOT")
    if env:
        return Path(env)
    here = Path(__file__).resolve()
    root = here.parents[5]              # ROOT/py_nodes/sos_py/src/sos_py/common/config.py
    if root.joinpath(*_SOURCE_LAYOUT["sos_py"], "src", "sos_py") == here.parents[1] and \
            (root / "catkin_ws_config").is_dir():
        return root
    raise RuntimeError("cannot find the sos workspace root (this sos_py is not in a source tree); "
                       "set SOS_ROOT")


# Where each package lives in the source tree; from a sourced workspace (devel or install
# space) the package path is what `rospack find` gives.
_SOURCE_LAYOUT = {"sos_py": ("py_nodes", "sos_py"), "sos_cpp": ("cpp_nodes", "sos_cpp"),
                  "sos_bringup": ("src", "sos_bringup")}
_ALIASES = {("src", "sos_py"): "sos_py", ("src", "sos_cpp"): "sos_cpp"}
_rospack: dict = {}


def package_dir(pkg: str) -> Path:
    """The folder of package ``pkg`` (its config/, models/, launch/): in the source tree $SOS_ROOT
    names (./sos sets it; tests point it at a copy), else ``rospack find`` on the sourced
    workspace's ROS_PACKAGE_PATH (source tree or install space's share/), else the source
    layout under this file's source tree (pytest without a sourced workspace)."""
    env = os.environ.get("SOS_ROOT")
    if env and pkg in _SOURCE_LAYOUT and Path(env).joinpath(*_SOURCE_LAYOUT[pkg]).is_dir():
        return Path(env).joinpath(*_SOURCE_LAYOUT[pkg])
    try:
        import rospkg
    except ImportError:
        rospkg = None
    if rospkg is not None and os.environ.get("ROS_PACKAGE_PATH"):
        key = os.environ["ROS_PACKAGE_PATH"]
        if key not in _rospack:         # one crawl of the package path per value of it
            _rospack.clear()
            _rospack[key] = rospkg.RosPack()
        try:
            return Path(_rospack[key].get_path(pkg))
        except rospkg.ResourceNotFound:
            pass
    if pkg not in _SOURCE_LAYOUT:
        raise ConfigError(f"package {pkg} not found (source the workspace: devel/ or install/setup.bash)")
    return workspace_root().joinpath(*_SOURCE_LAYOUT[pkg])


def data_path(rel) -> Path:
    """A file as the config files name it, relative to the workspace
    (``py_nodes/sos_py/models/far_library.npz``, ``catkin_ws_config/robot.yaml``), found in
    its package, so the same name works from the source tree and from an install space.
    Absolute paths are returned as they are; other relative ones are under the workspace."""
    p = Path(rel).expanduser()
    if p.is_absolute():
        return p
    parts = p.parts
    if parts[:1] == ("catkin_ws_config",):      # installed as sos_bringup's config/
        return package_dir("sos_bringup").joinpath("config", *parts[1:])
    for prefix, pkg in [(v, k) for k, v in _SOURCE_LAYOUT.items()] + list(_ALIASES.items()):
        if parts[:len(prefix)] == prefix:
            return package_dir(pkg).joinpath(*parts[len(prefix):])
    return workspace_root() / p


class ConfigError(ValueError):
    """A parameter file is missing, unreadable or not a YAML mapping (the message names it)."""


def read_yaml(path, what: str = "parameter file") -> dict:
    """The mapping in the YAML file ``path``; ConfigError naming ``what`` and the path otherwise."""
    try:
        with open(path) as f:
            data = yaml.safe_load(f) or {}
    except OSError as e:
        raise ConfigError(f"cannot read {what} {path}: {e.strerror}") from None
    except yaml.YAMLError as e:
        raise ConfigError(f"{what} {path} is not valid YAML: {e}") from None
    if not isinstance(data, dict):
        raise ConfigError(f"{what} {path} must hold a mapping")
    return data


def load_yaml(name: str) -> dict:
    """Load ``catkin_ws_config/<name>`` (e.g. ``robot.yaml``) as a dict (installed as
    sos_bringup's config/)."""
    return read_yaml(data_path(Path("catkin_ws_config") / name))


# ----------------------------------------------------------------------------- --params FILE
# A --params file has the sections of the package's parameter files (what the launch files
# load), each overriding the package's defaults: section -> (file in config/, key in it; None =
# the whole file).
SECTIONS: dict[str, tuple[str, str | None]] = {
    "mission": ("mission.yaml", "mission"),
    "navigation": ("nav.yaml", "navigation"),
    "exploration": ("nav.yaml", "exploration"),
    "floor": ("floor.yaml", "floor"),
    "far": ("far.yaml", None),
    "vop": ("vop.yaml", "vop"),
    "planner": ("plan.yaml", "planner"),
    "sim": ("sim.yaml", None),
}


def package_config(name: str) -> Path:
    """``config/<name>`` of the sos_py package (source tree or install space)."""
    return package_dir("sos_py") / "config" / name


def package_defaults(section: str) -> dict:
    """The package's own values of a --params section (e.g. ``mission.yaml``'s ``mission``)."""
    fname, key = SECTIONS[section]
    data = read_yaml(package_config(fname))
    return dict(data if key is None else data.get(key) or {})


def deep_merge(base: dict, over: dict) -> dict:
    """``base`` with ``over`` laid on top; nested mappings are merged, not replaced."""
    out = dict(base)
    for k, v in over.items():
        out[k] = deep_merge(out[k], v) if isinstance(v, dict) and isinstance(out.get(k), dict) else v
    return out


def section(name: str, overrides: dict | None = None) -> dict:
    """The values a module should use for a section: package defaults + --params overrides."""
    return deep_merge(package_defaults(name), (overrides or {}).get(name) or {})


def _declared(name: str) -> dict:
    """Allowed keys of a section as a tree ({key: subtree or None}): the keys of the package's
    file plus what the reading class declares (dataclass fields, Param specs)."""
    from dataclasses import fields

    def tree(d):
        return {k: tree(v) if isinstance(v, dict) else None for k, v in d.items()}

    t = tree(package_defaults(name))
    if name == "mission":
        from sos_py.mission.model import SPEC
        t.update({p.name: None for p in SPEC})
    elif name == "navigation":
        from sos_py.nav.navigator import NavigatorParams
        from sos_py.nav.planner import PlanParams
        from sos_py.nav.follower import FollowerParams
        t.update({f.name: None for f in fields(NavigatorParams) if f.name not in ("plan", "follow")})
        t.setdefault("plan", {}).update({f.name: None for f in fields(PlanParams)})
        t.setdefault("follow", {}).update({f.name: None for f in fields(FollowerParams)})
    elif name == "floor":
        from sos_py.floor.params import FloorParams
        for f in fields(FloorParams):
            group = next((g for g in t if f.name.startswith(g + "_")), None)
            if group is not None:
                t[group][f.name[len(group) + 1:]] = None
    elif name == "vop":
        from sos_py.vop.viewpoints import ViewpointParams
        t.setdefault("viewpoints", {}).update({f.name: None for f in fields(ViewpointParams)})
    elif name == "planner":
        from sos_py.plan.model import CONFIG_SPEC
        t.update({p.name: None for p in CONFIG_SPEC})
    elif name == "far":
        from sos_py.far.train import TrainConfig
        t.setdefault("train", {}).update({f.name: None for f in fields(TrainConfig)})
    return t


def _check_values(name: str, merged: dict) -> None:
    """Types and ranges: build the section's parameter objects as the modules do."""
    if name == "mission":
        from sos_py.mission.model import MissionParams
        MissionParams.from_dict(merged)
    elif name == "navigation":
        from sos_py.nav.navigator import NavigatorParams
        NavigatorParams.from_dict(merged, load_yaml("robot.yaml")["robot"])
    elif name == "floor":
        from sos_py.floor.params import FloorParams
        FloorParams.from_dict(merged)
    elif name == "vop":
        from sos_py.vop.viewpoints import ViewpointParams
        ViewpointParams.from_dict(merged.get("viewpoints") or {})
    elif name == "planner":
        from sos_py.plan.model import PlannerConfig
        PlannerConfig.from_dict(merged)
    elif name == "far":
        from sos_py.far.train import TrainConfig
        TrainConfig(**{k: tuple(v) if isinstance(v, list) else v for k, v in (merged.get("train") or {}).items()})
    elif name == "sim":
        from sos_py.sim.kinematics import OdomNoise
        OdomNoise(**(merged.get("odom") or {}))


def check_package(names) -> None:
    """The package's own parameter files of the sections ``names``, checked as a --params file
    is (unknown keys, types, ranges): a typo in config/mission.yaml stops a command at start,
    naming the file and the key, instead of failing every trial."""
    for name in names:
        fname, key = SECTIONS[name]
        path = package_config(fname)
        try:
            _check_values(name, package_defaults(name))
        except ConfigError:
            raise
        except (ValueError, TypeError) as e:
            raise ConfigError(f"{path}" + (f": '{key}'" if key else "") + f": {e}") from None


def _walk(path: str, over: dict, allowed: dict, where: str, defaults: dict) -> None:
    import difflib

    for k, v in over.items():
        dotted = f"{where}.{k}"
        if k not in allowed:
            close = difflib.get_close_matches(str(k), list(allowed), n=1)
            raise ConfigError(f"{path}: unknown key '{dotted}'" + (f" (did you mean '{close[0]}'?)" if close else "")
                              + f"; allowed keys of '{where}': {', '.join(sorted(allowed))}")
        sub, dflt = allowed[k], defaults.get(k)
        if sub is not None:
            if not isinstance(v, dict):
                raise ConfigError(f"{path}: '{dotted}' must be a mapping with keys {', '.join(sorted(sub))}")
            _walk(path, v, sub, dotted, dflt if isinstance(dflt, dict) else {})
        elif dflt is not None and not isinstance(v, type(dflt)) and not (
                isinstance(dflt, float) and isinstance(v, int) and not isinstance(v, bool)):
            raise ConfigError(f"{path}: '{dotted}' must be a {type(dflt).__name__} like the default "
                              f"{dflt!r}, got {v!r}")


def load_params(path, used: tuple[str, ...] | None = None, warn=None) -> dict:
    """Read and validate a --params file: {section: overrides}. Unknown sections or keys, wrong
    types and out-of-range values raise ConfigError naming the file, the key and the allowed
    keys, before any work starts. Sections a command does not read (not in ``used``) are
    reported through ``warn``."""
    data = read_yaml(path, "--params file")
    out = {}
    for name, over in data.items():
        if name not in SECTIONS:
            import difflib
            close = difflib.get_close_matches(str(name), list(SECTIONS), n=1)
            raise ConfigError(f"{path}: unknown section '{name}'" + (f" (did you mean '{close[0]}'?)" if close else "")
                              + f"; allowed sections: {', '.join(SECTIONS)}")
        if over is None:
            continue
        if not isinstance(over, dict):
            raise ConfigError(f"{path}: section '{name}' must be a mapping")
        _walk(str(path), over, _declared(name), name, package_defaults(name))
        try:
            _check_values(name, section(name, {name: over}))
        except (ValueError, TypeError) as e:
            raise ConfigError(f"{path}: section '{name}': {e}") from None
        out[name] = over
        if used is not None and name not in used and warn is not None:
            warn(f"note: {path}: section '{name}' is not read by this command")
    return out


def add_params_argument(parser) -> None:
    parser.add_argument("--params", default=None, metavar="FILE.yaml",
                        help="override the package's parameters: sections " + ", ".join(SECTIONS)
                        + " as in py_nodes/sos_py/config/*.yaml (validated at start)")


def params_from_args(args, prog: str, used: tuple[str, ...]) -> dict:
    """``args.params`` loaded and validated for a command that reads the sections ``used``
    ({} without --params), after the package's own files of those sections; ConfigError as
    from load_params."""
    import sys

    over = load_params(args.params, used, lambda line: print(f"{prog}: {line}", file=sys.stderr)) \
        if getattr(args, "params", None) else {}
    check_package(used)
    return over
