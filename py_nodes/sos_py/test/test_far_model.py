"""Per-object GMM models (sos_py.far.model/train): scores, file format and its errors."""
import json

import numpy as np
import pytest

from sos_py.far import features as F
from sos_py.far.model import ModelError, UnknownQueryError, load
from sos_py.far.synthetic import synthetic_image, synthetic_samples
from sos_py.far.train import TrainConfig, fit_model

N_OBJ = 6


@pytest.fixture(scope="module")
def model():
    cfg = TrainConfig(n_aug=4, pca_dim=12, max_components=2)
    return fit_model(synthetic_samples(N_OBJ, 12), cfg, {"source": "synthetic"}, log=lambda *_: None)


def _far_views(k, yaws, seed=0):
    rng = np.random.default_rng(seed)
    out = []
    for y in yaws:
        v = F.far_view(synthetic_image(k, y), rng)
        out.append(F.describe(v, F.mask_from_dark_background(v)))
    return np.array(out)


def test_far_views_at_unseen_yaws_score_their_own_object_highest(model):
    hits = 0
    for k in range(1, N_OBJ + 1):
        post = model.scores(_far_views(k, [15.0, 75.0, 195.0], seed=k), mode="posterior")
        assert np.allclose(post.sum(axis=1), 1.0)
        hits += int((post.argmax(axis=1) == k - 1).sum())
    assert hits >= 0.85 * 3 * N_OBJ


def test_vectorized_loglik_matches_sklearn_formula(model):
    from scipy.stats import multivariate_normal
    z = model.project(_far_views(2, [40.0]))[0]
    j = 1
    sel = np.nonzero(model.comp_object == j)[0]
    dens = 0.0
    for c in sel:
        L = model.comp_prec_chol[c]
        cov = np.linalg.inv(L @ L.T)
        dens += np.exp(model.comp_logw[c]) * multivariate_normal(model.comp_mean[c], cov).pdf(z)
    assert model.log_likelihood(z)[0, j] == pytest.approx(np.log(dens), rel=1e-6, abs=1e-6)


def test_query_subset_and_unknown_query(model):
    f = _far_views(3, [100.0])
    s = model.scores(f, ["synth3", "synth1"])
    assert s.shape == (1, 2) and s[0, 0] > s[0, 1]
    with pytest.raises(UnknownQueryError, match="'mug'.*knows: synth1, synth2"):
        model.scores(f, ["synth3", "mug"])


def test_save_load_roundtrip_keeps_scores_and_provenance(model, tmp_path):
    path = tmp_path / "m.npz"
    model.save(path)
    m2 = load(path, descriptor="chroma_shape")
    f = _far_views(4, [33.0])
    assert np.allclose(model.scores(f), m2.scores(f)) and np.allclose(model.scores(f, mode="posterior"), m2.scores(f, mode="posterior"))
    assert m2.provenance["source"] == "synthetic" and "created_utc" in m2.provenance
    assert m2.objects == model.objects
    with np.load(path, allow_pickle=False) as z:       # no pickled object anywhere
        assert json.loads(str(z["meta"]))["version"] == 1


def test_model_file_errors_name_the_file(model, tmp_path):
    missing = tmp_path / "none.npz"
    with pytest.raises(ModelError, match="none.npz does not exist"):
        load(missing)
    bad = tmp_path / "bad.npz"
    bad.write_bytes(b"not a zip at all")
    with pytest.raises(ModelError, match="bad.npz is corrupt"):
        load(bad)
    good = tmp_path / "good.npz"
    model.save(good)
    with pytest.raises(ModelError, match="good.npz uses descriptor 'chroma_shape', expected 'hu_rgb82'"):
        load(good, descriptor="hu_rgb82")
    # a file of another version
    with np.load(good, allow_pickle=False) as z:
        arrays = {k: z[k] for k in z.files}
    meta = json.loads(str(arrays.pop("meta")))
    meta["version"] = 99
    old = tmp_path / "old.npz"
    np.savez(old, meta=np.array(json.dumps(meta)), **arrays)
    with pytest.raises(ModelError, match="old.npz has version 99"):
        load(old)
    # inconsistent arrays
    meta["version"] = 1
    arrays["comp_mean"] = arrays["comp_mean"][:, :3]
    broken = tmp_path / "broken.npz"
    np.savez(broken, meta=np.array(json.dumps(meta)), **arrays)
    with pytest.raises(ModelError, match="broken.npz is inconsistent: bad 'comp_mean'"):
        load(broken)


def test_feature_length_mismatch_is_a_clear_error(model):
    with pytest.raises(ModelError, match="expects"):
        model.project(np.zeros(5))


def test_temperature_is_calibrated_above_one(model):
    # held-out orientations are less certain than the training views: T > 1 softens them
    assert model.temperature >= 1.0
    assert all(1 <= c <= 2 for c in model.provenance["components_per_object"])


def test_existence_keeps_look_alikes_and_drops_the_rest(model):
    n = len(model.objects)
    post = np.full((1, n), 0.02 / (n - 2))
    post[0, 0] = post[0, 1] = 0.49                  # two look-alikes share the view
    e = model.existence(post)[0]
    assert e[0] > 0.5 and e[1] > 0.5 and np.all(e[2:] < 0.45)
    # odds of E_q are the posterior odds times N - 1
    assert e[0] / (1 - e[0]) == pytest.approx(0.49 / 0.51 * (n - 1))
    with pytest.raises(ValueError, match="unknown score mode"):
        model.scores(_far_views(1, [0.0]), mode="odds")
