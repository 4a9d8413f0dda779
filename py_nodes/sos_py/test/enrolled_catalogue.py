"""A small enrolled catalogue for tests of what reads one (the model resolver, the nodes): one
enrolled object whose models are the built-in ones with a built-in object relabelled, written by
the project's own code (Catalogue.add, FarModel.save). A real enrollment (test_enroll.py) takes
20-150 s; this takes a second and knows the object under its new name in every model."""
import dataclasses
import shutil
from pathlib import Path

from sos_py.catalogue import Catalogue
from sos_py.common.config import workspace_root
from sos_py.far.model import load
from sos_py.mission import models


def make(root, name: str = "my_mug", builtin: str = "mug") -> Catalogue:
    root = Path(root)
    cat = Catalogue(enrolled_root=root)
    src = cat.get(builtin)
    cat.add(dataclasses.replace(src, name=name, source="enrolled", group=f"enrolled_{name}",
                                models={"far": True, "near": True},
                                provenance={"fixture": f"the built-in {builtin}'s models, relabelled"}))
    far = load(models._builtin_far())
    far = dataclasses.replace(far, objects=[name if o == builtin else o for o in far.objects])
    far.save(cat.models_dir() / "far.npz")
    near = cat.models_dir() / "near"
    shutil.copytree(workspace_root().joinpath(*models.BUILTIN_NEAR), near)
    f = near / "classifier.yaml"
    text = f.read_text()
    assert f"\n   - {builtin}\n" in text
    f.write_text(text.replace(f"\n   - {builtin}\n", f"\n   - {name}\n"))
    return cat
