"""Package files are found through the package path, so an install space (no source tree) works."""
import importlib.util
import shutil
from pathlib import Path

import pytest

import sos_py.common.config as config

SRC_CONFIG = Path(config.__file__).resolve()


def _fake_package(root: Path, name: str) -> Path:
    d = root / name
    d.mkdir(parents=True)
    (d / "package.xml").write_text(f'<package format="3"><name>{name}</name><version>0.0.0</version>'
                                   f'<description>x</description><maintainer email="a@b.c">a</maintainer>'
                                   f'<license>BSD</license></package>\n')
    return d


@pytest.mark.parametrize("rel, pkg, inside", [
    ("py_nodes/sos_py/models/far_library.npz", "sos_py", "models/far_library.npz"),
    ("src/sos_py/config/far.yaml", "sos_py", "config/far.yaml"),
    ("cpp_nodes/sos_cpp/models/near_library", "sos_cpp", "models/near_library"),
    ("src/sos_bringup/urdf/turtlebot2_kinect.urdf", "sos_bringup", "urdf/turtlebot2_kinect.urdf"),
    ("catkin_ws_config/robot.yaml", "sos_bringup", "config/robot.yaml"),
])
def test_data_path_finds_files_in_their_installed_package(tmp_path, monkeypatch, rel, pkg, inside):
    share = tmp_path / "install" / "share"
    for p in ("sos_py", "sos_cpp", "sos_bringup"):
        _fake_package(share, p)
    monkeypatch.setenv("ROS_PACKAGE_PATH", str(share))
    monkeypatch.setenv("SOS_ROOT", str(tmp_path / "no_source_tree"))
    assert config.data_path(rel) == share / pkg / inside
    assert config.data_path("/abs/file.yaml") == Path("/abs/file.yaml")


def test_the_source_tree_files_exist_where_data_path_names_them():
    for rel in ("catkin_ws_config/robot.yaml", "catkin_ws_config/kinect.yaml",
                "py_nodes/sos_py/models/objects/builtin.json", "src/sos_bringup/urdf/turtlebot2_kinect.urdf"):
        assert config.data_path(rel).is_file(), rel
    assert config.package_config("mission.yaml").is_file()


def _copy_of_config(at: Path):
    at.parent.mkdir(parents=True)
    shutil.copy(SRC_CONFIG, at)
    spec = importlib.util.spec_from_file_location("config_copy", at)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


@pytest.mark.parametrize("layout, is_source", [
    ("ws/py_nodes/sos_py/src/sos_py/common/config.py", True),
    # an install space inside the workspace (catkin_make install's default) is not a source tree
    ("ws/install/lib/python3/dist-packages/sos_py/common/config.py", False),
])
def test_workspace_root_only_from_a_source_tree(tmp_path, monkeypatch, layout, is_source):
    (tmp_path / "ws" / "catkin_ws_config").mkdir(parents=True)
    (tmp_path / "ws" / "sos").touch()
    mod = _copy_of_config(tmp_path / layout)
    monkeypatch.delenv("SOS_ROOT", raising=False)
    if is_source:
        assert mod.workspace_root() == (tmp_path / "ws").resolve()
    else:
        with pytest.raises(RuntimeError, match="not in a source tree"):
            mod.workspace_root()
