"""One place that reads the viewpoint-planning parameters (config/vop.yaml + robot.yaml)."""
from __future__ import annotations

from pathlib import Path

import yaml

from ..common.config import data_path, load_yaml, package_config
from ..common.params import Param
from .viewpoints import ViewpointParams
from .vop import VopError

VOP_DIR = Param("dir", "py_nodes/sos_py/models/vop", "VOP files (<class>.json), workspace-relative or absolute")


def vop_yaml(path: str | Path | None = None) -> dict:
    """The ``vop`` mapping of ``py_nodes/sos_py/config/vop.yaml`` (or ``path``)."""
    p = Path(path) if path else package_config("vop.yaml")
    try:
        data = yaml.safe_load(p.read_text()) or {}
    except OSError as e:
        raise VopError(f"cannot read parameter file {p}: {e.strerror}") from None
    except yaml.YAMLError as e:
        raise VopError(f"parameter file {p} is not valid YAML: {e}") from None
    if not isinstance(data, dict) or not isinstance(data.get("vop"), dict):
        raise VopError(f"parameter file {p} must hold a 'vop' mapping")
    return data["vop"]


def viewpoint_params(overrides: dict | None = None, path=None) -> ViewpointParams:
    """ViewpointParams from vop.yaml, with the camera mount from robot.yaml."""
    d = dict(vop_yaml(path).get("viewpoints", {}))
    cam = load_yaml("robot.yaml").get("camera", {})
    d.setdefault("camera_height_m", float(cam.get("mast_height", 0.45)))
    d.setdefault("camera_tilt_deg", float(cam.get("tilt_deg", 10.0)))
    d.setdefault("camera_x_offset_m", float(cam.get("x_offset", 0.05)))
    d.update(overrides or {})
    return ViewpointParams.from_dict(d)


def vop_dir(path=None) -> Path:
    return data_path(vop_yaml(path).get("dir", VOP_DIR.default))
