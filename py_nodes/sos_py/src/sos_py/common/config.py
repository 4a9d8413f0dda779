"""Load the workspace's YAML parameter files so benchmarks see the same values as launch files."""
from __future__ import annotations

import os
from pathlib import Path

import yaml


def workspace_root() -> Path:
    """The catkin workspace root (the repository): $SOS_ROOT, else found from this file."""
    env = os.environ.get("SOS_ROOT")
    if env:
        return Path(env)
    here = Path(__file__).resolve()
    for parent in here.parents:
        if (parent / "catkin_ws_config").is_dir() and (parent / "sos").exists():
            return parent
    raise RuntimeError("cannot find the sos workspace root; set SOS_ROOT")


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
    """Load ``catkin_ws_config/<name>`` (e.g. ``robot.yaml``) as a dict."""
    return read_yaml(workspace_root() / "catkin_ws_config" / name)
