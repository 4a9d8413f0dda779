"""Tier 1: the floor's colour model (floor/appearance.py) and the exposure measurement."""
import numpy as np

from sos_py.floor.appearance import FloorColour, band_novelty, chroma_features
from sos_py.floor.segmenter import exposure_gain


def _grid(n_cols=40, n_rows=30, step=8.0):
    """Superpixel centres on a grid (processing pixels)."""
    cu, cv = np.meshgrid(np.arange(n_cols) * step + 4, np.arange(n_rows) * step + 100)
    return cu.ravel().astype(float), cv.ravel().astype(float)


def _planks(cu, cv, rng):
    """Planks of two tones 5 superpixels tall, a lamp's pool of light, a little noise."""
    tone = np.where((cv // 40) % 2 == 0, 1.0, 0.7)[:, None] * np.array([150.0, 110.0, 70.0])
    pool = 1.0 + 0.4 * np.exp(-((cu - 160) ** 2 + (cv - 200) ** 2) / (2 * 80.0 ** 2))
    return tone * pool[:, None] + rng.normal(0, 1.0, (len(cu), 3))


def test_planks_and_lamp_light_are_floor_and_a_new_colour_is_not():
    rng = np.random.default_rng(0)
    cu, cv = _grid()
    rgb = _planks(cu, cv, rng)
    obj = (np.abs(cu - 244) < 9) & (np.abs(cv - 180) < 9)          # a small blue object
    rgb[obj] = [60, 80, 140]
    floor = FloorColour.fit(rgb, cu, cv, ~obj, k=30, row_weight=6.0, anchor_px=24.0)
    z = floor.novelty(chroma_features(rgb), cu, cv)
    assert np.percentile(z[~obj], 99) < 3.0          # both tones, in and out of the pool
    assert z[obj].min() > 8.0


def test_a_gain_on_the_whole_image_moves_only_the_brightness_feature():
    rgb = np.array([[120.0, 90.0, 60.0]])
    d = chroma_features(1.3 * rgb) - chroma_features(rgb)
    assert abs(d[0, 0]) > 5 and np.allclose(d[0, 1:], 0, atol=1e-3)


def test_a_big_object_is_not_floor_for_its_own_neighbourhood_once_the_broad_model_leaves_it_out():
    """A white bottle near the camera fills the neighbourhood of its own superpixels; the
    band's broad floor colour tells it is not floor (as the segmenter applies it)."""
    rng = np.random.default_rng(1)
    cu, cv = _grid()
    rgb = np.array([80.0, 72.0, 60.0]) + rng.normal(0, 2.0, (len(cu), 3))     # a dark carpet
    big = (np.abs(cu - 160) < 50) & (np.abs(cv - 200) < 60)                   # ~13 x 15 superpixels
    rgb[big] = [200, 200, 210] + rng.normal(0, 2.0, (big.sum(), 3))
    f = chroma_features(rgb)
    naive = FloorColour.fit(rgb, cu, cv, np.ones(len(cu), bool), k=30, anchor_px=24.0)
    assert np.median(naive.novelty(f, cu, cv)[big]) < 3.0             # the failure this is about
    keep = band_novelty(f, cv, np.ones(len(cu), bool), 120) < 4.0
    assert not keep[big].any() and keep[~big].mean() > 0.95
    z = FloorColour.fit(rgb, cu, cv, keep, k=30, anchor_px=24.0).novelty(f, cu, cv)
    assert np.median(z[big]) > 8.0 and np.percentile(z[~big], 99) < 3.5


def test_too_little_floor_gives_no_model():
    cu, cv = _grid(4, 2)
    assert FloorColour.fit(np.full((8, 3), 100.0), cu, cv, np.ones(8, bool), k=30) is None


def test_exposure_gain_from_the_frames():
    rng = np.random.default_rng(2)
    a = rng.uniform(30, 200, (120, 160)).astype(np.float32)
    b = np.clip(0.8 * a + rng.normal(0, 1.0, a.shape), 0, 255).astype(np.float32)
    assert abs(exposure_gain(a, b, paired=True) - 0.8) < 0.01
    # not paired (frames of a moving camera): the means' ratio
    assert abs(exposure_gain(a, np.roll(b, 7, axis=1)) - 0.8) < 0.03
    # saturated or black pixels carry no ratio; too few usable pixels: no change
    assert exposure_gain(np.full((10, 10), 255.0), np.full((10, 10), 255.0)) == 1.0
