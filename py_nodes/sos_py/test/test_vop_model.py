"""VOP core: building from simulated views, shape of the maps, files, pictures."""
import json

import numpy as np
import pytest

from sos_py.vop.synthetic import SHAPES, PointCountRecognizer, ShapeRenderer
from sos_py.vop.train import build_vop
from sos_py.vop.vop import Vop, VopError, load_vops, truncate_outer, uniform_vop, vop_from_trials


def _build(cls, trials=24, seed=1, r_limit=1.25, bin_deg=15.0):
    return build_vop(cls, ShapeRenderer(SHAPES[cls]), PointCountRecognizer(seed=seed),
                     angle_bin_deg=bin_deg, r_step=0.25, r_limit=r_limit, trials_per_cell=trials, seed=seed)


def test_symmetric_object_gives_vop_uniform_in_angle():
    v = _build("symmetric")
    assert v.n_angle == 24 and v.r_min == pytest.approx(0.75)
    for j in range(v.n_dist):
        ring = v.p[:, j]
        # binomial noise of 24 trials is ~0.1 at p=0.5; a real angle effect is far larger
        assert ring.std() < 0.1, (j, ring.round(2))
        assert ring.max() - ring.min() < 0.35
    # and the underlying probability really is angle-independent
    rng = np.random.default_rng(0)
    r = ShapeRenderer(SHAPES["symmetric"], yaw_jitter_deg=0)
    counts = [len(r(a, 1.0, rng)) for a in range(0, 360, 30)]
    assert np.ptp(counts) < 0.05 * np.mean(counts)


@pytest.mark.parametrize("seed", [1, 2])
def test_slim_wide_bodied_object_is_best_seen_from_its_wide_side(seed):
    v = _build("slim", trials=10, r_limit=1.75, bin_deg=30.0, seed=seed)
    # the wide faces are normal to the object's x axis: viewers at 0 and 180 deg
    best = v.best_angles_deg(2)
    off = np.minimum(np.abs(((best - 0) + 180) % 360 - 180), np.abs(((best - 180) + 180) % 360 - 180))
    assert np.all(off <= 15), best
    a = v.angle_centres_deg()
    wide = (np.abs(np.cos(np.radians(a))) > 0.9)
    narrow = (np.abs(np.sin(np.radians(a))) > 0.9)
    assert v.p[wide].mean() - v.p[narrow].mean() > 0.2


def test_trials_to_vop_counts_and_truncation():
    # 4 angle bins, rings [0.75,1,1.25,1.5]; ring 2 has no success: it is cut
    angles = [10, 10, 100, 190, 280, 10, 100, 10]
    dists = [0.8, 0.9, 0.8, 0.8, 0.8, 1.1, 1.1, 1.3]
    ok = [1, 1, 0, 1, 1, 1, 0, 0]
    v = vop_from_trials("x", angles, dists, ok, 90.0, [0.75, 1.0, 1.25, 1.5], prior=(0, 0))
    assert v.n_dist == 2 and v.r_max == pytest.approx(1.25)
    assert v.n[0, 0] == 2 and v.p[0, 0] == 1.0 and v.p[1, 0] == 0.0 and v.p[0, 1] == 1.0
    assert v.value(10.0, 0.7) == 0.0 and v.value(370.0, 0.8) == 1.0 and v.value(-80.0, 0.8) == 1.0


def test_truncate_keeps_rings_until_all_angles_fall_below_floor():
    p = np.array([[0.9, 0.5, 0.2, 0.6], [0.9, 0.4, 0.1, 0.1], [0.9, 0.1, 0.1, 0.1]])
    n = np.ones_like(p, dtype=int)
    p2, _, e2 = truncate_outer(p, n, np.arange(5.0), floor=0.25)
    assert p2.shape == (3, 2) and len(e2) == 3  # ring 2 is below 25% at every angle


def test_files_round_trip_and_bad_files_give_clear_errors(tmp_path):
    v = _build("cuboid", trials=4)
    for ext in ("json", "npz"):
        w = Vop.load(v.save(tmp_path / f"cuboid.{ext}"))
        assert w.object_class == "cuboid" and np.allclose(w.p, v.p, atol=1e-6)
        assert np.array_equal(w.n, v.n) and w.provenance["trials_per_cell"] == 4
    assert set(load_vops(tmp_path)) == {"cuboid"}
    with pytest.raises(VopError, match="no VOP for zz"):
        load_vops(tmp_path, ["cuboid", "zz"])
    (tmp_path / "bad.json").write_text(json.dumps({"format": "other"}))
    with pytest.raises(VopError, match="not a VOP file"):
        Vop.load(tmp_path / "bad.json")
    (tmp_path / "junk.json").write_text("{not json")
    with pytest.raises(VopError, match="not a readable VOP"):
        Vop.load(tmp_path / "junk.json")
    with pytest.raises(VopError, match="expected"):
        Vop("x", 90.0, [0.75, 1.0], np.zeros((3, 1)))
    with pytest.raises(VopError, match="does not exist"):
        load_vops(tmp_path / "missing")


def test_polar_plot_is_written(tmp_path):
    out = uniform_vop("u", 0.7).plot(tmp_path / "u.png")
    assert out.stat().st_size > 5000
    assert out.read_bytes()[:4] == b"\x89PNG"
