"""The object catalogue: every object the robot knows, built in or enrolled, and its models.

ROS-free. Two sources, one list:

* **built-in** objects: ``py_nodes/sos_py/models/objects/builtin.json`` (names, sizes,
  symmetry, look-alike groups, which models know them), written from the simulator's object
  library by ``python -m sos_py.catalogue --write-builtin`` (the simulator draws them);
* **enrolled** objects: ``ROOT/<name>/object.json`` under the enrolled root (``$SOS_CATALOGUE``,
  else ``<workspace>/out/objects``), written by ``./sos enroll``; the models that know them are
  in ``ROOT/_models/`` (``far.npz``, ``near/``) and each object's VOP in ``ROOT/<name>/vop.json``.

The mission, the executive and the model loaders read this module for "which objects exist",
not ``sos_py.sim.objects``.
"""
from __future__ import annotations

import datetime as _dt
import json
import os
from dataclasses import asdict, dataclass, field
from pathlib import Path

FORMAT = "sos_object"
VERSION = 1
BUILTIN_FILE = Path("py_nodes") / "sos_py" / "models" / "objects" / "builtin.json"
SYMMETRIES = ("none", "mirror", "four_fold", "rotational", "spherical")


class CatalogueError(ValueError):
    """A catalogue file or entry is not usable, or a name clashes; the message says which."""


class UnknownObject(CatalogueError):
    def __init__(self, name: str, known, where: str = ""):
        at = f" in {where}" if where else ""
        super().__init__(f"unknown object '{name}'{at}; the catalogue knows: {', '.join(sorted(known))}")
        self.name = name


@dataclass(frozen=True)
class CatalogueObject:
    name: str
    size: tuple                  # (x depth, y width, z height) m, bounding box
    symmetry: str
    group: str                   # look-alike group
    color: str = ""
    slim_wide: bool = False
    source: str = "builtin"      # 'builtin' or 'enrolled'
    sim_class: str | None = None  # the simulator class that draws it (None: not drawable)
    models: dict = field(default_factory=dict)    # e.g. {"far": true, "near": true, "vop": "file"}
    provenance: dict = field(default_factory=dict)

    def to_dict(self) -> dict:
        d = asdict(self)
        d["size"] = [float(v) for v in self.size]
        return d

    @classmethod
    def from_dict(cls, d: dict, where: str) -> "CatalogueObject":
        try:
            obj = cls(name=str(d["name"]), size=tuple(float(v) for v in d["size"]),
                      symmetry=str(d["symmetry"]), group=str(d["group"]), color=str(d.get("color", "")),
                      slim_wide=bool(d.get("slim_wide", False)), source=str(d.get("source", "builtin")),
                      sim_class=d.get("sim_class"), models=dict(d.get("models", {})),
                      provenance=dict(d.get("provenance", {})))
        except (KeyError, TypeError, ValueError) as e:
            raise CatalogueError(f"{where}: malformed object entry ({type(e).__name__}: {e})") from None
        check_name(obj.name, where)
        if obj.symmetry not in SYMMETRIES:
            raise CatalogueError(f"{where}: object '{obj.name}' has symmetry '{obj.symmetry}' "
                                 f"(one of {', '.join(SYMMETRIES)})")
        if len(obj.size) != 3 or not all(0.0 < v < 1.0 for v in obj.size):
            raise CatalogueError(f"{where}: object '{obj.name}' size {obj.size} must be 3 values in (0, 1) m")
        return obj


def check_name(name: str, where: str = "name") -> str:
    """Object names are what queries, files and model classes use: [a-z0-9_], 2-40 long."""
    ok = isinstance(name, str) and 2 <= len(name) <= 40 and name[0].isalpha() and \
        all(c.islower() or c.isdigit() or c == "_" for c in name)
    if not ok or name.startswith("_"):
        raise CatalogueError(f"{where}: object name {name!r} must be 2-40 characters of a-z, 0-9 "
                             "and _, starting with a letter")
    return name


def data_path(rel) -> Path:
    from sos_py.common.config import data_path
    return data_path(rel)


def workspace() -> Path:
    from sos_py.common.config import workspace_root
    return workspace_root()


def default_enrolled_root() -> Path:
    """$SOS_CATALOGUE, else the workspace's out/objects, else (an install space) $ROS_HOME/sos/objects."""
    env = os.environ.get("SOS_CATALOGUE")
    if env:
        return Path(env)
    try:
        return workspace() / "out" / "objects"
    except RuntimeError:
        return Path(os.environ.get("ROS_HOME", Path.home() / ".ros")) / "sos" / "objects"


def _write_json(path: Path, data: dict) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps(data, indent=1) + "\n")
    tmp.replace(path)


class Catalogue:
    """Built-in plus enrolled objects. ``Catalogue()`` reads the default files."""

    def __init__(self, builtin_file: Path | None = None, enrolled_root: Path | None = None):
        self.builtin_file = Path(builtin_file) if builtin_file else data_path(BUILTIN_FILE)
        self.root = Path(enrolled_root) if enrolled_root else default_enrolled_root()
        self.objects: dict[str, CatalogueObject] = {}
        for o in self._read_builtin():
            self.objects[o.name] = o
        for o in self._read_enrolled():
            self.objects[o.name] = o          # an enrolled --replace of a built-in name wins

    def _read_builtin(self) -> list[CatalogueObject]:
        try:
            d = json.loads(self.builtin_file.read_text())
        except OSError as e:
            raise CatalogueError(f"cannot read the built-in catalogue {self.builtin_file}: {e.strerror}") from None
        except json.JSONDecodeError as e:
            raise CatalogueError(f"{self.builtin_file} is not valid JSON: {e}") from None
        if d.get("format") != FORMAT or d.get("version") != VERSION:
            raise CatalogueError(f"{self.builtin_file}: format {d.get('format')!r} version "
                                 f"{d.get('version')!r}, expected {FORMAT!r} {VERSION}")
        return [CatalogueObject.from_dict(o, str(self.builtin_file)) for o in d.get("objects", [])]

    def _read_enrolled(self) -> list[CatalogueObject]:
        out = []
        if not self.root.is_dir():
            return out
        for f in sorted(self.root.glob("*/object.json")):
            try:
                d = json.loads(f.read_text())
            except (OSError, json.JSONDecodeError) as e:
                raise CatalogueError(f"enrolled object file {f} is unreadable: {e}") from None
            if d.get("format") != FORMAT or d.get("version") != VERSION:
                raise CatalogueError(f"{f}: format {d.get('format')!r} version {d.get('version')!r}, "
                                     f"expected {FORMAT!r} {VERSION}")
            out.append(CatalogueObject.from_dict(d["object"], str(f)))
        return out

    # ---------------------------------------------------------------- queries
    def names(self) -> list[str]:
        return sorted(self.objects)

    def __contains__(self, name) -> bool:
        return name in self.objects

    def get(self, name: str, where: str = "") -> CatalogueObject:
        try:
            return self.objects[name]
        except (KeyError, TypeError):
            raise UnknownObject(str(name), self.objects, where) from None

    def groups(self) -> dict[str, list[str]]:
        out: dict[str, list[str]] = {}
        for n in self.names():
            out.setdefault(self.objects[n].group, []).append(n)
        return out

    def look_alikes(self, name: str) -> list[str]:
        g = self.get(name).group
        return [n for n in self.names() if n != name and self.objects[n].group == g]

    def enrolled(self) -> list[str]:
        return [n for n in self.names() if self.objects[n].source == "enrolled"]

    # ---------------------------------------------------------------- enrolled files
    def object_dir(self, name: str) -> Path:
        return self.root / check_name(name)

    def models_dir(self) -> Path:
        return self.root / "_models"

    def far_model(self) -> Path | None:
        """The far model that knows the enrolled objects, when there is one."""
        f = self.models_dir() / "far.npz"
        return f if self.enrolled() and f.is_file() else None

    def near_model(self) -> Path | None:
        d = self.models_dir() / "near"
        return d if self.enrolled() and (d / "classifier.yaml").is_file() else None

    def vop_file(self, name: str) -> Path | None:
        o = self.objects.get(name)
        if o is None or o.source != "enrolled":
            return None
        f = self.object_dir(name) / "vop.json"
        return f if f.is_file() else None

    def check_new(self, name: str, replace: bool = False) -> None:
        """CatalogueError when ``name`` is taken and not ``replace``."""
        check_name(name)
        if name in self.objects and not replace:
            o = self.objects[name]
            raise CatalogueError(f"object '{name}' is already in the catalogue ({o.source}); "
                                 "pass --replace to enroll it again")

    def add(self, obj: CatalogueObject, replace: bool = False) -> Path:
        """Write an enrolled object's entry (atomically); returns its file."""
        self.check_new(obj.name, replace)
        f = self.object_dir(obj.name) / "object.json"
        _write_json(f, {"format": FORMAT, "version": VERSION, "object": obj.to_dict()})
        self.objects[obj.name] = obj
        return f


_DEFAULT: Catalogue | None = None


def default() -> Catalogue:
    """The catalogue of the default files, read once per process (``reload()`` rereads it)."""
    global _DEFAULT
    if _DEFAULT is None:
        _DEFAULT = Catalogue()
    return _DEFAULT


def reload() -> Catalogue:
    global _DEFAULT
    _DEFAULT = None
    return default()


def known_objects() -> list[str]:
    return default().names()


def builtin_from_simulator() -> dict:
    """The built-in catalogue's content from the simulator's object library (what
    ``builtin.json`` holds; a test checks that the two agree)."""
    from sos_py.sim.objects import LIBRARY
    objs = []
    for name in sorted(LIBRARY):
        c = LIBRARY[name]
        objs.append(CatalogueObject(
            name=name, size=tuple(round(v, 4) for v in c.size), symmetry=c.symmetry, group=c.group,
            color=c.color, slim_wide=c.slim_wide, source="builtin", sim_class=name,
            models={"far": True, "near": True, "vop": f"py_nodes/sos_py/models/vop/{name}.json"}).to_dict())
    return {"format": FORMAT, "version": VERSION,
            "provenance": {"from": "sos_py.sim.objects LIBRARY (procedural meshes)",
                           "command": "python -m sos_py.catalogue --write-builtin",
                           "models": "far: py_nodes/sos_py/models/far_library.npz; near: "
                                     "cpp_nodes/sos_cpp/models/near_library; vop: py_nodes/sos_py/models/vop"},
            "objects": objs}


def print_path(kind: str, root: str = "") -> int:
    """``--path far|near``: the model the stack runs (``mission.models.resolve_far/near``), printed
    without a newline for roslaunch's ``<param command=...>``; 1 and the reason on stderr when the
    catalogue's model is missing or broken (roslaunch then stops, naming the command)."""
    import sys
    from sos_py.mission.models import ModelMissing, resolve_far, resolve_near
    try:
        cat = Catalogue(enrolled_root=Path(root)) if root else default()
        got = (resolve_far if kind == "far" else resolve_near)(None, cat)
    except (ModelMissing, CatalogueError) as e:
        print(f"sos catalogue: {e}", file=sys.stderr)
        return 1
    print(got.path, end="")
    print(f"sos catalogue: {kind} model {got.path} ({got.source})", file=sys.stderr)
    return 0


def main(argv: list[str]) -> int:
    import argparse
    ap = argparse.ArgumentParser(prog="python -m sos_py.catalogue", description="list the object catalogue")
    ap.add_argument("--write-builtin", action="store_true", help=f"rewrite {BUILTIN_FILE} from the simulator")
    ap.add_argument("--path", choices=("far", "near"), help="print the far model file / near model "
                    "folder the stack runs: the catalogue's when objects were enrolled, else the built-in one")
    ap.add_argument("--catalogue", default="", help="enrolled root (default $SOS_CATALOGUE, else out/objects)")
    a = ap.parse_args(argv)
    if a.path:
        return print_path(a.path, a.catalogue)
    if a.write_builtin:
        d = builtin_from_simulator()
        d["provenance"]["date"] = _dt.date.today().isoformat()
        _write_json(workspace() / BUILTIN_FILE, d)
        print(f"wrote {len(d['objects'])} built-in objects to {BUILTIN_FILE}")
        return 0
    cat = default()
    for n in cat.names():
        o = cat.get(n)
        print(f"{n:<18} {o.source:<9} group {o.group:<14} size {' x '.join(f'{v * 100:.1f}' for v in o.size)} cm")
    return 0


