"""The trained models a mission needs, found where their modules put them, with clear errors.

* far GMMs: ``--far-model``, else the catalogue's model when objects were enrolled
  (``./sos enroll``), else ``config/far.yaml`` ``model`` (``./sos train far --library``);
* near BoW + SVM: ``$SOS_NEAR_MODEL``, else the catalogue's model when objects were enrolled,
  else the committed ``cpp_nodes/sos_cpp/models/near_library``;
* ``resolve_far`` / ``resolve_near`` are the one resolver: ``./sos demo``, the far_guess node and
  the launch files (``python -m sos_py.catalogue --path near``) use it. When the catalogue has
  enrolled objects, its model must exist, load and know them: else ModelMissing naming the
  file, never a silent fall back to the built-in model (which does not know them);
* VOPs: an enrolled object's own (``ROOT/<name>/vop.json``), else ``config/vop.yaml`` ``dir``
  (``./sos train vop``). A class without a trained VOP gets an **interim** VOP from the
  catalogue's shape metadata (``interim_vop``), said in the report.
"""
from __future__ import annotations

import math
import os
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from sos_py.common.config import data_path, package_config, workspace_root


class ModelMissing(RuntimeError):
    pass


FAR_FALLBACK = ("out", "mission", "far_library.npz")    # where ./sos train far --library wrote it before


BUILTIN_NEAR = ("cpp_nodes", "sos_cpp", "models", "near_library")


@dataclass(frozen=True)
class Resolved:
    path: Path
    source: str          # 'explicit', 'enrolled' (the catalogue's) or 'built-in'


def _builtin_far() -> Path:
    import yaml
    cands = []
    try:
        cfg = yaml.safe_load(open(package_config("far.yaml")))
        cands.append(data_path(cfg["model"]))
    except (OSError, KeyError, TypeError):
        pass
    try:                        # an install space has no out/
        cands.append(workspace_root().joinpath(*FAR_FALLBACK))
    except RuntimeError:
        pass
    for c in cands:
        if c.is_file():
            return c
    raise ModelMissing(f"no far model for the object library (looked in {', '.join(map(str, cands))}); "
                       "make one with ./sos train far --library --out "
                       "py_nodes/sos_py/models/far_library.npz")


def _unknown_enrolled(cat, known, path: Path, what: str) -> None:
    missing = [n for n in cat.enrolled() if n not in known]
    if missing:
        raise ModelMissing(f"the catalogue's {what} {path} does not know the enrolled object(s) "
                           f"{', '.join(missing)}: enroll them again (./sos enroll NAME --replace)")


def _enrolled_file(cat, path: Path, what: str) -> Path:
    if not path.exists():
        raise ModelMissing(f"the catalogue {cat.root} has enrolled objects ({', '.join(cat.enrolled())}) "
                           f"but no {what} {path}: enroll them again (./sos enroll NAME --replace)")
    return path


def resolve_far(explicit: str | None = None, cat=None) -> Resolved:
    """The far model: ``explicit``, else the catalogue's (checked: it loads and knows every
    enrolled object), else the built-in one."""
    from sos_py.catalogue import default as catalogue
    from sos_py.far.model import ModelError, load
    if explicit:
        return Resolved(Path(explicit), "explicit")
    cat = cat or catalogue()
    if not cat.enrolled():
        return Resolved(_builtin_far(), "built-in")
    f = _enrolled_file(cat, cat.models_dir() / "far.npz", "far model")
    try:
        model = load(f)
    except ModelError as e:
        raise ModelMissing(f"the catalogue's far model: {e}") from None
    _unknown_enrolled(cat, model.objects, f, "far model")
    return Resolved(f, "enrolled")


def near_classes(model_dir: Path) -> list[str]:
    """The classes of a near model folder (``classifier.yaml``'s list, as sos::near reads it);
    ModelMissing naming the file when it is not a near model."""
    text = ""
    for name, fmt in (("vocabulary.yaml", "sos_near_vocabulary"), ("classifier.yaml", "sos_near_classifier")):
        f = Path(model_dir) / name
        try:
            text = f.read_text(errors="replace")
        except OSError as e:
            raise ModelMissing(f"near model {model_dir}: cannot read {f}: {e.strerror}") from None
        if not text.startswith("%YAML") or f"format: {fmt}" not in text[:4096]:
            raise ModelMissing(f"near model file {f} is corrupt or not a sos near model (no 'format: {fmt}')")
    lines = text.splitlines()          # classifier.yaml's
    if "classes:" not in lines:
        raise ModelMissing(f"near model file {f} has no class list: corrupt")
    classes = []
    for ln in lines[lines.index("classes:") + 1:]:
        if not ln.startswith("   - "):
            break
        classes.append(ln[5:].strip().strip('"'))
    if not classes:
        raise ModelMissing(f"near model file {f} has an empty class list: corrupt")
    return classes


def resolve_near(explicit: str | None = None, cat=None) -> Resolved:
    """The near model folder: ``explicit``, else $SOS_NEAR_MODEL, else the catalogue's (checked:
    a near model that knows every enrolled object), else the committed one."""
    from sos_py.catalogue import default as catalogue
    explicit = explicit or os.environ.get("SOS_NEAR_MODEL")
    if explicit:
        return Resolved(Path(explicit), "explicit")
    cat = cat or catalogue()
    if not cat.enrolled():
        return Resolved(data_path("/".join(BUILTIN_NEAR)), "built-in")   # also from an install space
    d = _enrolled_file(cat, cat.models_dir() / "near", "near model")
    _unknown_enrolled(cat, near_classes(d), d / "classifier.yaml", "near model")
    return Resolved(d, "enrolled")


def far_model_path(explicit: str | None = None) -> Path:
    return resolve_far(explicit).path


def far_params(overrides: dict | None = None) -> dict:
    """The far guess's fusion settings from ``config/far.yaml`` (what the far_guess node reads),
    with a --params file's ``far`` section on top, so lockstep missions fuse views as the ROS
    stack does."""
    from sos_py.common.config import section
    cfg = section("far", overrides)
    return {k: cfg[k] for k in ("ep_threshold", "p_clip", "use_chamfer", "pose_min_score") if k in cfg}


def load_far_model(explicit: str | None = None):
    from sos_py.far.model import ModelError, load
    path = far_model_path(explicit)
    try:
        return load(path), path
    except ModelError as e:
        raise ModelMissing(str(e)) from None


def interim_vop(class_name: str):
    """A VOP from the object's shape until ``./sos train vop`` made one: uniform for symmetric
    objects; for slim objects with a wide body, best facing the wide side (002 Fig. 4a)."""
    from sos_py.catalogue import default as catalogue
    from sos_py.vop.vop import Vop
    cls = catalogue().get(class_name)
    edges = np.array([0.75, 1.0, 1.25, 1.5, 1.75, 2.0])
    ang = (np.arange(36) + 0.5) * 10.0
    ring = np.array([0.92, 0.9, 0.85, 0.7, 0.5])
    sx, sy, _ = cls.size
    if cls.slim_wide:
        # azimuth 0 faces the object's +x face; the wide face is the one with the larger extent
        wide_x = sy >= sx
        c = np.abs(np.cos(np.radians(ang))) if wide_x else np.abs(np.sin(np.radians(ang)))
        prof = 0.45 + 0.5 * c
    else:
        prof = np.full(len(ang), 0.95)
    p = np.clip(prof[:, None] * ring[None, :], 0, 1)
    return Vop(class_name, 10.0, edges, p, provenance={"kind": "interim", "from": "the object catalogue's "
                                                       "symmetry/size metadata", "slim_wide": cls.slim_wide})


def load_vops(classes, directory: Path | None = None) -> tuple[dict, dict]:
    """(VOP per class, where each came from: 'trained <file>' or 'interim'); from ``directory``,
    else vop.yaml's ``dir``."""
    from sos_py.vop.config import vop_dir
    from sos_py.vop.vop import Vop, VopError
    from sos_py.catalogue import default as catalogue
    out, src = {}, {}
    d = directory or vop_dir()
    for c in classes:
        own = catalogue().vop_file(c)
        for f in ([own] if own else []) + [d / f"{c}{ext}" for ext in (".json", ".npz")]:
            if f.is_file():
                try:
                    out[c] = Vop.load(f)
                except VopError as e:    # a broken file is no reason to plan with a stand-in
                    raise ModelMissing(f"VOP of {c}: cannot load {f}: {e}") from None
                src[c] = f"trained {f}"
                break
        if c not in out:
            out[c] = interim_vop(c)
            src[c] = "interim (shape metadata)"
    return out, src


def fallbacks(queries, far_explicit: str | None = None, vop_directory: Path | None = None) -> list[str]:
    """What a mission for ``queries`` would run on instead of the configured models (printed at
    start, listed under ``interim`` in the report): interim VOPs, a far model found elsewhere."""
    from sos_py.catalogue import default as catalogue
    from sos_py.vop.config import vop_dir
    d = vop_directory or vop_dir()
    # an enrolled object's own VOP counts, as in load_vops
    out = [f"no trained VOP of {c} in {d}: planning with an interim VOP from its shape (./sos train vop)"
           for c in queries if catalogue().vop_file(c) is None
           and not any((d / f"{c}{ext}").is_file() for ext in (".json", ".npz"))]
    if not far_explicit:
        try:
            p = far_model_path()
        except ModelMissing:
            return out
        if p.parts[-len(FAR_FALLBACK):] == FAR_FALLBACK:
            out.append(f"the far model of config/far.yaml is missing: using {p}")
    return out


def angle_deg(a: float) -> float:
    return math.degrees(a) % 360.0
