"""The one model resolver (sos_py.mission.models.resolve_far / resolve_near, and
``python -m sos_py.catalogue --path``): explicit wins, else the catalogue's models when objects
were enrolled, else the built-in ones; a catalogue model that is missing, corrupt or does not
know an enrolled object is an error naming the file, never a silent fall back."""
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "src"))
sys.path.insert(0, os.path.dirname(__file__))

import enrolled_catalogue  # noqa: E402
from sos_py.catalogue import Catalogue, print_path  # noqa: E402
from sos_py.common.config import workspace_root  # noqa: E402
from sos_py.mission.models import ModelMissing, near_classes, resolve_far, resolve_near  # noqa: E402


@pytest.fixture(autouse=True)
def _no_env(monkeypatch):
    monkeypatch.delenv("SOS_NEAR_MODEL", raising=False)


@pytest.fixture
def enrolled(tmp_path):
    return enrolled_catalogue.make(tmp_path / "objects")


def test_builtin_without_enrolled_objects(tmp_path):
    cat = Catalogue(enrolled_root=tmp_path / "none")
    far, near = resolve_far(None, cat), resolve_near(None, cat)
    assert (far.source, near.source) == ("built-in", "built-in")
    assert far.path == workspace_root() / "py_nodes/sos_py/models/far_library.npz"
    assert near.path == workspace_root() / "cpp_nodes/sos_cpp/models/near_library"
    assert "mug" in near_classes(near.path) and "my_mug" not in near_classes(near.path)


def test_enrolled_models_when_objects_were_enrolled(enrolled):
    far, near = resolve_far(None, enrolled), resolve_near(None, enrolled)
    assert (far.source, far.path) == ("enrolled", enrolled.root / "_models" / "far.npz")
    assert (near.source, near.path) == ("enrolled", enrolled.root / "_models" / "near")
    assert "my_mug" in near_classes(near.path)


def test_explicit_wins(enrolled, tmp_path, monkeypatch):
    assert resolve_far("x.npz", enrolled) == resolve_far("x.npz")
    assert resolve_far("x.npz", enrolled).source == "explicit"
    assert resolve_near(str(tmp_path), enrolled).path == tmp_path
    monkeypatch.setenv("SOS_NEAR_MODEL", str(tmp_path / "m"))
    assert resolve_near(None, enrolled).path == tmp_path / "m"


def _break_far(cat):
    (cat.models_dir() / "far.npz").write_bytes(b"not a zip")


def _break_near(cat):
    f = cat.models_dir() / "near" / "classifier.yaml"
    f.write_text(f.read_text()[:2000].replace("format: sos_near_classifier", "format: other"))


def _drop_far(cat):
    (cat.models_dir() / "far.npz").unlink()


def _far_without_object(cat):
    import dataclasses

    from sos_py.far.model import load
    f = cat.models_dir() / "far.npz"
    m = load(f)
    dataclasses.replace(m, objects=[o if o != "my_mug" else "mug" for o in m.objects]).save(f)


@pytest.mark.parametrize("damage, kind, words", [
    (_break_far, "far", "_models/far.npz is corrupt"),
    (_break_near, "near", "_models/near/classifier.yaml is corrupt"),
    (_drop_far, "far", "but no far model"),
    (_far_without_object, "far", "does not know the enrolled object(s) my_mug"),
])
def test_broken_catalogue_model_is_an_error_naming_it(enrolled, damage, kind, words, capsys):
    damage(enrolled)
    with pytest.raises(ModelMissing, match=None) as e:
        (resolve_far if kind == "far" else resolve_near)(None, enrolled)
    assert words in str(e.value) and str(enrolled.root) in str(e.value)
    assert print_path(kind, str(enrolled.root)) == 1        # what the launch file runs
    out = capsys.readouterr()
    assert out.out == "" and words in out.err


def test_print_path_is_the_bare_path(enrolled, capsys):
    assert print_path("near", str(enrolled.root)) == 0
    assert capsys.readouterr().out == str(enrolled.root / "_models" / "near")


def _dump_params(*args):
    """search.launch's parameters as roslaunch resolves them (runs its <param command=...>)."""
    import shutil
    import subprocess

    import yaml
    if shutil.which("roslaunch") is None:
        pytest.skip("roslaunch is not on PATH (source devel/setup.bash)")
    r = subprocess.run(["roslaunch", "--dump-params", "sos_bringup", "search.launch", "sim:=false", *args],
                       capture_output=True, text=True, timeout=120)
    if "sos_bringup" in r.stderr and "not found" in r.stderr:
        pytest.skip("sos_bringup is not on ROS_PACKAGE_PATH")
    # a launch file that does not load: stderr says why (--dump-params still exits 0, prints nothing)
    ok = r.returncode == 0 and r.stdout.strip()
    return (0 if ok else 1), (yaml.safe_load(r.stdout) if ok else None), r.stderr


def test_search_launch_resolves_the_models_as_the_demo(enrolled, tmp_path):
    code, p, err = _dump_params(f"catalogue:={enrolled.root}")
    assert code == 0, err
    assert p["/near_recognizer/model_dir"] == str(enrolled.root / "_models" / "near")
    assert p["/far_guess/model"] == ""                      # far_guess resolves it: resolve_far
    code, p, err = _dump_params(f"catalogue:={tmp_path / 'empty'}")
    assert code == 0, err
    assert p["/near_recognizer/model_dir"] == str(workspace_root() / "cpp_nodes/sos_cpp/models/near_library")
    code, p, err = _dump_params(f"catalogue:={enrolled.root}", "near_model:=/x/near", "far_model:=/x/far.npz")
    assert code == 0, err
    assert (p["/near_recognizer/model_dir"], p["/far_guess/model"]) == ("/x/near", "/x/far.npz")
    _break_near(enrolled)                                    # the launch stops, naming the file
    code, p, err = _dump_params(f"catalogue:={enrolled.root}")
    assert code != 0 and "_models/near/classifier.yaml is corrupt" in err


def test_enrolled_vop_is_no_fallback(enrolled, monkeypatch, tmp_path):
    """An enrolled object's own VOP is what load_vops plans with: no 'interim VOP' note."""
    import shutil

    from sos_py import catalogue as C
    from sos_py.mission.models import fallbacks, load_vops
    from sos_py.vop.vop import Vop
    monkeypatch.setenv("SOS_CATALOGUE", str(enrolled.root))
    C.reload()
    try:
        empty = tmp_path / "no_vops"
        empty.mkdir()
        assert any("my_mug" in n for n in fallbacks(["my_mug"], "x.npz", empty))
        mug = Vop.load(workspace_root() / "py_nodes/sos_py/models/vop/mug.json")
        shutil.copy(workspace_root() / "py_nodes/sos_py/models/vop/mug.json", enrolled.object_dir("my_mug") / "vop.json")
        assert fallbacks(["my_mug"], "x.npz", empty) == []
        vops, src = load_vops(["my_mug"], empty)
        assert src["my_mug"] == f"trained {enrolled.object_dir('my_mug') / 'vop.json'}"
        assert vops["my_mug"].object_class == mug.object_class
    finally:
        monkeypatch.delenv("SOS_CATALOGUE")
        C.reload()
