"""Training and test views of the simulator's object library (sos_py.sim.world.render_object_view).

Each object is rendered alone on the stage floor by the simulated 640x480 Kinect at the mast
height and tilt, at T orientations and 5 distances (5-8 m, 002 III-B), and cut out with its
segmentation mask: the blob a floor segmenter would hand over. Objects too small to give a
20 px blob at 5-8 m are also rendered closer (2.5-4.5 m) so that the model knows them; from far
they give no update (their EP stays at 0.5, they are never pruned).

Orientation convention: the stored yaw is the object's yaw relative to the camera's line of
sight, ``180 - azimuth`` (azimuth: camera direction in the object frame), so that
``map yaw = bearing of the camera-to-object ray + stored yaw`` (see ``belief.py``).

Renders are cached as an npz under ``out/far/`` (never in the source tree).
"""
from __future__ import annotations

import hashlib
import json
from pathlib import Path

import numpy as np

from . import features as F
from .train import Sample

DISTANCES_M = (5.0, 5.75, 6.5, 7.25, 8.0)
NEAR_DISTANCES_M = (2.5, 3.0, 3.5, 4.0, 4.5)
MARGIN_PX = 2
CACHE_VERSION = 3          # 2: each object rendered in its own process; 3: the camera in the key


def _sim():
    try:
        from sos_py.sim import objects, world
    except ImportError as e:
        raise RuntimeError(f"the simulator's object library is not available ({e})") from None
    return objects, world


def object_names() -> list[str]:
    objects, _ = _sim()
    return list(objects.LIBRARY)


def symmetry(name: str) -> str:
    objects, _ = _sim()
    return objects.get_class(name).symmetry


def render_blob(name: str, distance: float, azimuth_deg: float, noise: bool = True,
                realistic: bool | None = None):
    """(rgb crop, mask crop) of one object seen from ``distance`` m, or None if not visible.
    ``realistic``: the simulated Kinect (None: kinect.yaml's). A realistic frame is rectified
    first (``common.camera.rectify``), as the floor detector's frames are: the far guess crops
    its blobs from those."""
    from sos_py.common.camera import rectify

    _, world = _sim()
    fr = world.render_object_view(name, float(distance), float(azimuth_deg), noise=noise,
                                  realistic=realistic)
    rgb, seg = fr.rgb, fr.seg
    if np.any(fr.distortion):
        rgb = rectify(rgb, fr.camera, fr.distortion, "rgb")
        seg = rectify(seg, fr.camera, fr.distortion, "labels")
    m = seg == 1
    if not m.any():
        return None
    ys, xs = np.nonzero(m)
    h, w = m.shape
    y0, y1 = max(0, ys.min() - MARGIN_PX), min(h, ys.max() + 1 + MARGIN_PX)
    x0, x1 = max(0, xs.min() - MARGIN_PX), min(w, xs.max() + 1 + MARGIN_PX)
    return np.ascontiguousarray(rgb[y0:y1, x0:x1]), m[y0:y1, x0:x1].astype(np.uint8)


def stored_yaw(azimuth_deg: float) -> float:
    return float((180.0 - azimuth_deg) % 360.0)


def render_views(names, azimuths_deg, distances_m, cache: Path | None = None, log=print,
                 near_fallback: bool = True, jobs: int = 1, realistic: bool | None = None
                 ) -> tuple[list[Sample], dict]:
    """Samples for every (object, azimuth, distance); cached by the request's hash (the camera
    included; ``realistic`` None: kinect.yaml's realism). Each object is rendered in its own
    process (common.executor, ``jobs`` local workers), so its views (the Kinect noise included)
    do not depend on which objects came before it."""
    import tempfile

    from sos_py.common.executor import Task, run_tasks
    from sos_py.sim.camera_model import KinectRealism

    realistic = KinectRealism.from_yaml(realistic).enabled
    names, az, dist = list(names), [float(a) for a in azimuths_deg], [float(d) for d in distances_m]
    key = hashlib.sha1(json.dumps([CACHE_VERSION, names, az, dist, near_fallback, realistic]
                                  ).encode()).hexdigest()[:12]
    path = Path(cache) / f"library_views_{key}.npz" if cache else None
    if path and path.is_file():
        return _load_cache(path)
    with tempfile.TemporaryDirectory(prefix="sos_far_views_") as d:
        tasks = [Task(n, "sos_py.far.library:render_object",
                      {"name": n, "azimuths_deg": az, "distances_m": dist, "near_fallback": near_fallback,
                       "out": str(Path(d) / f"{i}.npz"), "realistic": realistic}) for i, n in enumerate(names)]
        res = run_tasks(tasks, jobs, desc="far library: rendering", unit="object", describe=lambda t, r: (
            f"far library: {t.key}: ERROR {r['error']}" if "error" in r else
            f"far library: {t.key}: {r['usable']} usable views"))
        failed = [f"{k}: {r['error']}" for k, r in res.items() if "error" in r]
        if failed:
            raise RuntimeError("rendering the far library failed: " + "; ".join(failed))
        samples = [smp for t in tasks for smp in _load_cache(Path(t.args["out"]))[0]]
    meta = {"source": "sos_py.sim.world.render_object_view (640x480 Kinect, mast height and tilt)",
            "camera": "realistic (rectified)" if realistic else "ideal",
            "objects": names, "azimuths_deg": az, "distances_m": dist,
            "rendered": sum(r["rendered"] for r in res.values()),
            "rendered_closer_m": {"objects": [n for n in names if res[n]["closer"]],
                                  "distances_m": list(NEAR_DISTANCES_M)}}
    if path:
        _save_cache(path, samples, meta)
    return samples, meta


def render_object(name: str, azimuths_deg, distances_m, near_fallback: bool, out: str,
                  realistic: bool | None = None) -> dict:
    """One object's views into the npz ``out`` (a task of common.executor: its own process)."""
    got, rendered = [], 0
    for a in azimuths_deg:
        for d in distances_m:
            b = render_blob(name, d, a, realistic=realistic)
            rendered += 1
            if b is not None and int(b[1].sum()) >= F.MIN_MASK_PX:
                got.append(Sample(name, stored_yaw(a), b[0], b[1]))
    closer = near_fallback and len(got) < len(azimuths_deg)
    if closer:
        for a in azimuths_deg:
            for d in NEAR_DISTANCES_M:
                b = render_blob(name, d, a, realistic=realistic)
                rendered += 1
                if b is not None and int(b[1].sum()) >= F.MIN_MASK_PX:
                    got.append(Sample(name, stored_yaw(a), b[0], b[1]))
    _save_cache(Path(out), got, {"object": name})
    return {"usable": len(got), "rendered": rendered, "closer": bool(closer)}


def _save_cache(path: Path, samples, meta):
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {}
    for i, s in enumerate(samples):
        arrays[f"rgb{i}"] = s.rgb
        arrays[f"mask{i}"] = s.mask
    info = {"meta": meta, "samples": [[s.obj, s.yaw_deg] for s in samples]}
    with open(path, "wb") as f:
        np.savez_compressed(f, info=np.array(json.dumps(info)), **arrays)


def _load_cache(path: Path):
    with np.load(path, allow_pickle=False) as z:
        info = json.loads(str(z["info"]))
        samples = [Sample(o, float(y), z[f"rgb{i}"], z[f"mask{i}"]) for i, (o, y) in enumerate(info["samples"])]
    return samples, info["meta"]
