"""The object catalogue: built-in objects agree with the simulator, enrolled ones are added,
refused on a name clash unless replaced, and seen by the mission's model loaders."""
import json
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "src"))

from sos_py import catalogue as C  # noqa: E402


@pytest.fixture
def enrolled_root(tmp_path, monkeypatch):
    monkeypatch.setenv("SOS_CATALOGUE", str(tmp_path / "objects"))
    C.reload()
    yield tmp_path / "objects"
    monkeypatch.delenv("SOS_CATALOGUE")
    C.reload()


def test_builtin_file_matches_the_simulator_library():
    d = json.loads((C.workspace() / C.BUILTIN_FILE).read_text())
    want = C.builtin_from_simulator()
    assert d["objects"] == want["objects"], "rerun python -m sos_py.catalogue --write-builtin"
    cat = C.Catalogue(enrolled_root=C.workspace() / "no_such_dir")
    assert len(cat.names()) == 23 and cat.enrolled() == []
    assert "cup" in cat.look_alikes("mug")


def _entry(name, sim_class="mug"):
    return C.CatalogueObject(name=name, size=(0.1, 0.08, 0.1), symmetry="none", group="white",
                             source="enrolled", sim_class=sim_class)


def test_enrolled_object_is_added_and_clashes_are_refused(enrolled_root):
    cat = C.default()
    cat.add(_entry("my_mug"))
    again = C.reload()
    assert "my_mug" in again.enrolled() and "my_mug" in again.look_alikes("cup")
    with pytest.raises(C.CatalogueError, match="already in the catalogue.*--replace"):
        again.add(_entry("my_mug"))
    with pytest.raises(C.CatalogueError, match="already in the catalogue"):
        again.check_new("mug")
    again.add(_entry("my_mug", sim_class="cup"), replace=True)
    assert C.reload().get("my_mug").sim_class == "cup"


@pytest.mark.parametrize("name", ["", "A", "Mug", "my mug", "_models", "x" * 41, "9lives", "mug/../x"])
def test_bad_names_are_refused(name):
    with pytest.raises(C.CatalogueError, match="object name"):
        C.check_name(name)


def test_unknown_object_lists_the_known_ones():
    with pytest.raises(C.UnknownObject, match="catalogue knows:.*mug"):
        C.Catalogue(enrolled_root=C.workspace() / "no_such_dir").get("flux_capacitor")


def test_models_and_simulator_see_enrolled_objects(enrolled_root):
    from sos_py.mission.models import interim_vop
    from sos_py.sim.objects import get_class
    C.default().add(_entry("my_mug"))
    cls = get_class("my_mug")
    assert cls.name == "my_mug" and cls.drawn_as == "mug" and cls.parts == get_class("mug").parts
    assert interim_vop("my_mug").object_class == "my_mug"
    assert C.default().far_model() is None          # nothing trained yet: the built-in models serve
