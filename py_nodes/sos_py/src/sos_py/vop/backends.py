"""Where VOP training and the VOP bench get their views and their recognizer.

A backend maps an object class to ``(render, recognize, provenance)``:

- ``synthetic``: ray-cast boxes/cylinders + point-count recognizer (synthetic.py), no deps;
- ``sim-count``: the simulator's object views (sos_py.sim.world.render_object_view: textured
  meshes, Kinect noise) + the point-count recognizer: the real geometry, a stand-in recognizer;
- ``near``: the simulator's views + the near recognizer (BoW + SVM): the VOP the issue asks for.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

from .vop import VopError

BACKENDS = ("near", "sim-count", "synthetic")


def _camera_x_offset() -> float:
    from ..common.config import load_yaml

    return float(load_yaml("robot.yaml").get("camera", {}).get("x_offset", 0.05))


def _import_sim():
    try:
        from ..sim import objects, world
    except ImportError as e:
        raise VopError(f"the simulator is not available ({e}); use --backend synthetic") from None
    return objects, world


class SimObjectView:
    """render(angle, dist, rng) -> the object's points (Nx6: xyz in the optical frame, rgb 0-1).

    ``dist`` is from the object to the robot base centre (the VOP's convention); the simulator
    takes camera-to-object distance, so the camera's forward offset is subtracted.
    """

    def __init__(self, class_name: str):
        objects, world = _import_sim()
        objects.get_class(class_name)  # unknown names fail here, with the list of known ones
        self.cls = class_name
        self._render = world.render_object_view
        self.x_offset = _camera_x_offset()

    def frame(self, angle_deg: float, dist_m: float):
        return self._render(self.cls, max(0.05, dist_m - self.x_offset), float(angle_deg))

    def __call__(self, angle_deg: float, dist_m: float, rng: np.random.Generator) -> np.ndarray:
        f = self.frame(angle_deg, dist_m)
        m = (f.seg == 1) & np.isfinite(f.depth)
        xyz = f.cloud()[m]
        rgb = f.rgb[m].astype(np.float32) / 255.0
        return np.concatenate([xyz, rgb], axis=1)


def sim_classes() -> list[str]:
    objects, _ = _import_sim()
    return sorted(objects.LIBRARY)


def synthetic_backend(cls: str, seed: int):
    from .synthetic import SHAPES, KinectNoise, PointCountRecognizer, ShapeRenderer

    if cls not in SHAPES:
        raise VopError(f"synthetic backend knows classes {', '.join(SHAPES)}, not '{cls}'")
    rec = PointCountRecognizer(seed=seed)
    return (ShapeRenderer(SHAPES[cls], noise=KinectNoise.from_config()), rec,
            {"backend": "synthetic", "shape": SHAPES[cls].__dict__,
             "recognizer": f"PointCountRecognizer(n50={rec.n50}, scale={rec.scale})"})


def sim_count_backend(cls: str, seed: int):
    from .synthetic import PointCountRecognizer

    try:
        render = SimObjectView(cls)
    except ValueError as e:
        raise VopError(str(e)) from None
    # sim objects are smaller than the synthetic shapes: ~1000 points is a front face at 1.5 m
    rec = PointCountRecognizer(n50=1000.0, scale=0.35, seed=seed)
    return render, rec, {"backend": "sim-count", "views": "sos_py.sim.world.render_object_view",
                         "recognizer": f"PointCountRecognizer(n50={rec.n50}, scale={rec.scale})"}


class SimSceneView(SimObjectView):
    """render(angle, dist, rng) -> (xyz, rgb, T_world_optical): the Kinect frame cropped around
    the object with the floor around it (``sos_py.near.views.crop_frame``, what the near
    recognizer is trained on), so its own plane removal and clustering run; None when the
    object has no depth."""

    def __call__(self, angle_deg: float, dist_m: float, rng: np.random.Generator):
        from ..near.views import crop_frame

        f = self.frame(angle_deg, dist_m)
        crop = crop_frame(f)
        return None if crop is None else (crop[0], crop[1], f.T_world_optical)


class NearToolRecognizer:
    """The near recognizer (sos_cpp, BoW + SVM) run in batches through ``sos_near_bench``:
    views are written as a labelled PCD folder, and the tool's per-sample predictions say which
    views were recognised as their own class. A view without depth counts as a failure."""

    def __init__(self, cls: str, model_dir: str, work_dir):
        self.cls, self.model = cls, str(model_dir)
        self.work = Path(work_dir)

    def __call__(self, view) -> bool:
        return self.batch([view])[0]

    def _other_class(self) -> str:
        import json

        try:
            classes = json.loads((Path(self.model) / "train.json").read_text())["classes"]
        except (OSError, ValueError, KeyError):
            classes = sim_classes()
        others = [c for c in classes if c != self.cls]
        if not others:
            raise VopError(f"the near model {self.model} knows no class besides {self.cls}")
        return others[0]

    def batch(self, views) -> list[bool]:
        import shutil

        from ..near.pcd import write_pcd
        from ..near.tools import ToolError, run_tool

        root = self.work / "views"
        shutil.rmtree(root, ignore_errors=True)
        (root / self.cls).mkdir(parents=True)
        names, frames = {}, 1
        for i, v in enumerate(views):
            if isinstance(v, list):  # an approach: ROOT/<class>/<sample>/frame_K.pcd, registered by ICP
                seq = [f for f in v if f is not None]
                if seq:
                    names[i] = f"s{i:05d}"
                    frames = max(frames, len(seq))
                    for k, f in enumerate(seq):
                        write_pcd(root / self.cls / names[i] / f"frame_{k}.pcd", f[0], f[1], f[2])
            elif v is not None:
                names[i] = f"v{i:05d}"
                write_pcd(root / self.cls / f"{names[i]}.pcd", v[0], v[1], v[2])
        if not names:
            return [False] * len(views)
        # the tool wants two class folders: repeat one view under another class the model knows
        # (its prediction is not used)
        first = next(iter(names.values()))
        src = root / self.cls / (first if first.startswith("s") else first + ".pcd")
        dst = root / self._other_class() / src.name
        dst.parent.mkdir(parents=True, exist_ok=True)
        (shutil.copytree if src.is_dir() else shutil.copy)(src, dst)
        try:
            res = run_tool("sos_near_bench", ["--model", self.model, "--data", str(root),
                                              "--frames", str(frames)],
                           json_out=self.work / "near_bench.json", quiet=True)
        except ToolError as e:
            raise VopError(f"near recognizer: {e}") from None
        finally:
            shutil.rmtree(root, ignore_errors=True)  # the PCDs of a batch are tens of MB
        got = {Path(s["sample"]).stem: s.get("predicted") == self.cls for s in res["samples"]
               if s.get("label") == self.cls}
        return [bool(got.get(names.get(i, ""), False)) for i in range(len(views))]


def default_near_model() -> Path:
    """$SOS_NEAR_MODEL, else the committed model the missions use (cpp_nodes/sos_cpp/models/
    near_library): a fresh clone trains and benches VOPs without ./sos train near."""
    from ..mission.nearport import default_model

    return default_model()


def near_backend(cls: str, seed: int, model_dir: str | None = None):
    import atexit
    import shutil
    import tempfile

    model = Path(model_dir) if model_dir else default_near_model()
    if not (model / "classifier.yaml").exists():
        raise VopError(f"no near recognizer model in {model} (no classifier.yaml); set SOS_NEAR_MODEL "
                       f"to a model made by ./sos train near, or unset it for the committed one")
    try:
        render = SimSceneView(cls)
    except ValueError as e:
        raise VopError(str(e)) from None
    work = Path(tempfile.mkdtemp(prefix=f"sos_vop_{cls}_"))
    atexit.register(shutil.rmtree, work, True)
    prov = {"backend": "near", "views": "sos_py.sim.world.render_object_view + sos_py.near.views.crop_frame",
            "recognizer": f"sos_near_bench --model {model}"}
    try:  # what the model was trained on, so the VOP says which recognizer it describes
        import json

        t = json.loads((model / "train.json").read_text())
        prov["recognizer_model"] = {k: t[k] for k in ("keypoints", "descriptor", "n_words", "n_samples",
                                                      "cv_accuracy") if k in t}
    except (OSError, ValueError):
        pass
    return render, NearToolRecognizer(cls, model, work), prov


def get(name: str):
    """(backend(cls, seed), default classes(), default output sub-folder) for a backend name."""
    from .synthetic import SHAPES

    if name == "synthetic":
        return synthetic_backend, (lambda: list(SHAPES)), "out/vop_synthetic"
    if name == "sim-count":
        return sim_count_backend, sim_classes, "out/vop_sim_count"
    if name == "near":
        return near_backend, sim_classes, "py_nodes/sos_py/models/vop"
    raise VopError(f"unknown backend '{name}'; one of {', '.join(BACKENDS)}")
