"""Library renders for training (sos_py.far.library), with the renderer replaced by a stub."""
import numpy as np

from sos_py.far import library
from sos_py.far.synthetic import synthetic_image
from sos_py.far.features import mask_from_dark_background


def test_render_views_keeps_usable_blobs_caches_and_renders_small_objects_closer(tmp_path, monkeypatch):
    calls = []

    def fake_render(name, distance, azimuth_deg, noise=True, realistic=None):
        calls.append((name, distance))
        if name == "tiny" and distance > 4.6:
            return None                                   # invisible from far
        img = synthetic_image(1 if name == "big" else 2, azimuth_deg, size=24)
        return img, mask_from_dark_background(img).astype(np.uint8)

    monkeypatch.setattr(library, "render_blob", fake_render)
    # the per-object tasks run here, not in fresh processes (which would not see the stub)
    from sos_py.common import executor

    def in_process(fn, args):
        mod, _, name = fn.partition(":")
        return getattr(__import__(mod, fromlist=[name]), name)(**args)

    monkeypatch.setattr(executor, "run_isolated", in_process)
    s, meta = library.render_views(["big", "tiny"], [0.0, 90.0], library.DISTANCES_M, cache=tmp_path,
                                   log=lambda *_: None)
    assert [x.obj for x in s] == ["big"] * 10 + ["tiny"] * 10  # in the order asked, tiny from closer
    assert meta["rendered_closer_m"]["objects"] == ["tiny"]
    assert sorted({x.yaw_deg for x in s}) == [90.0, 180.0]      # stored yaw = 180 - azimuth
    n_calls = len(calls)
    s2, _ = library.render_views(["big", "tiny"], [0.0, 90.0], library.DISTANCES_M, cache=tmp_path,
                                 log=lambda *_: None)
    assert len(calls) == n_calls and len(s2) == len(s)          # second time from the cache
    assert np.array_equal(s2[0].rgb, s[0].rgb) and s2[0].mask.dtype == np.uint8


def test_stored_yaw_gives_map_yaw_from_the_bearing():
    # object at yaw 30 in the map; camera at azimuth 90 in the object frame, i.e. at map
    # direction 120 from the object, looking back along bearing 300
    obj_yaw, az = 30.0, 90.0
    bearing = (obj_yaw + az + 180.0) % 360.0
    assert (bearing + library.stored_yaw(az)) % 360.0 == obj_yaw
