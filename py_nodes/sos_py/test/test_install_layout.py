"""The repository installs the ROS way: cloned into another workspace's src/, catkin finds each
package once; every Python dependency has a rosdep key, the PyPI ones a pip key that resolves
(rosdistro's or catkin_ws_config/rosdep.yaml's) to the package pypi-requirements.txt pins.
``./sos check-install`` builds such a clone for real."""
import re
import xml.etree.ElementTree as ET
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[3]
PACKAGES = {"sos_msgs", "sos_bringup", "sos_cpp", "sos_py"}
# pip keys rosdistro's rosdep/python.yaml defines itself (key: the PyPI package)
UPSTREAM_PIP_KEYS = {"python3-pybullet-pip": "pybullet"}
DEV_ONLY = {"ruff"}         # lint, run by ./sos test, not a dependency of the packages


def _package_xmls():
    return {p: ET.parse(ROOT / "src" / p / "package.xml").getroot() for p in sorted(PACKAGES)}


def test_a_clone_in_a_workspace_src_finds_each_package_once():
    catkin_pkg = pytest.importorskip("catkin_pkg.packages")
    # as catkin_make in WS crawls WS/src/sos; duplicates raise "Multiple packages found"
    # the workspace's own spaces (install/: ./sos test's install-space check) are never in a clone
    found = catkin_pkg.find_packages(str(ROOT), exclude_paths=[str(ROOT / d) for d in ("build", "devel", "install")])
    assert sorted(pkg.name for pkg in found.values()) == sorted(PACKAGES)
    assert all(path.startswith("src/") for path in found), found


def _pip_requirements() -> set[str]:
    lines = (ROOT / "catkin_ws_config" / "pypi-requirements.txt").read_text().splitlines()
    names = {re.split(r"[=<>~ ]", ln.split("#")[0].strip())[0] for ln in lines}
    return {n.lower() for n in names if n} - DEV_ONLY


def test_every_pypi_requirement_is_a_pip_key_of_sos_py_that_resolves_to_it():
    ours = yaml.safe_load((ROOT / "catkin_ws_config" / "rosdep.yaml").read_text())
    keys = {d.text for d in _package_xmls()["sos_py"] if d.tag.endswith("depend") and d.text.endswith("-pip")}
    resolved = {}
    for k in keys:
        if k in UPSTREAM_PIP_KEYS:
            resolved[k] = UPSTREAM_PIP_KEYS[k]
        else:
            assert k in ours, f"pip key {k} is in no rosdep source (add it to catkin_ws_config/rosdep.yaml)"
            resolved[k] = ours[k]["debian"]["pip"]["packages"][0]
    assert {v.lower() for v in resolved.values()} == _pip_requirements()


def test_rosdep_yaml_keys_are_used_and_cover_debian_and_ubuntu():
    ours = yaml.safe_load((ROOT / "catkin_ws_config" / "rosdep.yaml").read_text())
    used = {d.text for root in _package_xmls().values() for d in root if d.tag.endswith("depend")}
    assert set(ours) <= used, f"keys no package.xml uses: {sorted(set(ours) - used)}"
    assert all({"debian", "ubuntu"} <= set(rule) for rule in ours.values())
