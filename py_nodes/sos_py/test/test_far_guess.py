"""The far guess over a stream of blobs (sos_py.far.guess) and the train/eval/bench commands."""
import json
from pathlib import Path

import cv2
import numpy as np
import pytest

from sos_py.far import bench, evaluate, train
from sos_py.far import features as F
from sos_py.far.guess import Blob, FarGuesser
from sos_py.far.model import UnknownQueryError
from sos_py.far.synthetic import synthetic_image, synthetic_samples
from sos_py.far.train import TrainConfig, fit_model

DATA = Path("/work/shared/data")


@pytest.fixture(scope="module")
def model():
    cfg = TrainConfig(n_aug=4, pca_dim=12, max_components=2)
    return fit_model(synthetic_samples(5, 12), cfg, log=lambda *_: None)


def _view(k, yaw, rng):
    img = F.far_view(synthetic_image(k, yaw), rng, size_px=(16, 24))
    return img, F.mask_from_dark_background(img)


def test_views_of_one_blob_raise_its_true_query_and_prune_the_others(model):
    g = FarGuesser(model, ["synth2", "synth4"])
    rng = np.random.default_rng(3)
    for yaw in (10.0, 40.0, 70.0):
        img, m = _view(2, yaw, rng)
        obs = g.observe(Blob(7, img, m))
        assert obs.updated, obs.reason
    img, m = _view(5, 100.0, rng)                 # an object that is no query
    g.observe(Blob(8, img, m))
    assert g.similar_queries(7) == ["synth2"]
    assert g.similar_queries(8) == []
    assert g.candidates() == [7]
    st = g.belief.blob(7).queries["synth2"]
    assert st.yaw_belief is not None and len(st.yaw_belief) == 12


def test_bad_blobs_give_no_update_and_say_why(model):
    g = FarGuesser(model, ["synth1"])
    img, m = _view(1, 0.0, np.random.default_rng(0))
    tiny = np.zeros_like(m)
    tiny[0:3, 0:3] = 1
    obs = g.observe(Blob(1, img, tiny))
    assert not obs.updated and "< 20" in obs.reason
    obs = g.observe(Blob(1, features=np.full(10, np.nan), feature_type="chroma_shape"))
    assert not obs.updated and "NaN" in obs.reason
    obs = g.observe(Blob(1, features=np.zeros(82), feature_type="hu_rgb82"))
    assert not obs.updated and "no image crop" in obs.reason and "hu_rgb82" in obs.reason
    obs = g.observe(Blob(1, img, m, contour=np.array([[0, 0], [1, 0], [9, 9]])))
    assert not obs.updated and "open contour" in obs.reason
    assert g.belief.blob(1).n_views == 0


def test_precomputed_features_are_used_without_pixels(model):
    g = FarGuesser(model, ["synth3"])
    img, m = _view(3, 50.0, np.random.default_rng(1))
    obs = g.observe(Blob(4, features=F.describe(img, m), feature_type="chroma_shape"))
    assert obs.updated and obs.scores["synth3"] > 0.5


def test_unknown_query_at_start_lists_known_objects(model):
    with pytest.raises(UnknownQueryError, match="'teapot'.*synth1, synth2, synth3, synth4, synth5"):
        FarGuesser(model, ["synth1", "teapot"])


def _write_folder(folder: Path, n_obj, yaws, far=False, seed=0):
    folder.mkdir()
    rng = np.random.default_rng(seed)
    for k in range(1, n_obj + 1):
        for y in yaws:
            img = synthetic_image(k, y)
            if far:
                img = F.far_view(img, rng)
            cv2.imwrite(str(folder / f"obj{k}__{int(y)}.png"), cv2.cvtColor(img, cv2.COLOR_RGB2BGR))


def test_train_and_eval_commands_on_a_tiny_folder(tmp_path, capsys):
    _write_folder(tmp_path / "train", 4, range(0, 360, 30))
    _write_folder(tmp_path / "test", 4, range(15, 360, 30), far=True)
    out = tmp_path / "m.npz"
    assert train.main(["--images", str(tmp_path / "train"), "--out", str(out), "--n-aug", "3"]) == 0
    assert out.is_file()
    js = tmp_path / "eval.json"
    rc = evaluate.main(["--train", str(tmp_path / "train"), "--train-step", "60", "--test", str(tmp_path / "test"),
                        "--json", str(js), "--views", "3"])
    assert rc == 0
    res = json.loads(js.read_text())
    for key in ("top1", "top3", "auc_mean", "recall_at_ep", "pruned_at_ep", "pose_error_median_deg",
                "fused", "baseline_top1", "paper_top1", "confusion_png"):
        assert key in res
    assert res["top1"] >= 0.75 and res["top3"] >= res["top1"]
    assert set(res["fused"]) == {"1", "2", "3"}
    assert Path(res["confusion_png"]).is_file()


def test_commands_fail_cleanly_on_bad_input(tmp_path, capsys):
    assert train.main(["--images", str(tmp_path / "nowhere"), "--out", str(tmp_path / "m.npz")]) == 1
    assert "does not exist" in capsys.readouterr().err
    assert bench.main(["--model", str(tmp_path / "none.npz")]) == 1
    assert "none.npz does not exist" in capsys.readouterr().err


def test_bench_scores_a_blob_quickly(model):
    rng = np.random.default_rng(0)
    blobs = [_view(k, 25.0 * k, rng) for k in range(1, 6)]
    res = bench.bench(model, blobs, repeat=2)
    assert res["n_queries"] == 5
    # generous bound for a loaded CI machine; the 1 ms figure is measured by ./sos bench far
    assert res["describe_and_score_ms"] < 20.0


@pytest.mark.skipif(not (DATA / "coil-100-far-test").is_dir(), reason="COIL far-test data not present")
def test_coil_far_test_masks_are_usable():
    files = train.list_images(DATA / "coil-100-far-test", objects={1, 2, 3})
    assert all(p.stem.split("__")[1] and float(d) % 20 for _, d, p in files)
    sizes = [F.mask_from_dark_background(F.load_rgb(p)).sum() for _, _, p in files[:60]]
    assert min(sizes) >= F.MIN_MASK_PX


@pytest.mark.skipif(not (DATA / "coil-100-dev").is_dir(),
                    reason="COIL dev data not present")
def test_coil_small_subset_far_accuracy():
    # 5 objects, train every 40 deg: a quick check that the default beats nothing-special
    train_s = train.load_samples(DATA / "coil-100-dev", 40, {1, 3, 5, 7, 9})
    m = fit_model(train_s, TrainConfig(n_aug=4), log=lambda *_: None)
    files = train.list_images(DATA / "coil-100-far-test", objects={1, 3, 5, 7, 9})[::3]
    imgs = [F.load_rgb(p) for _, _, p in files]
    feats = [F.describe(i, F.mask_from_dark_background(i)) for i in imgs]
    pred = m.scores(np.array(feats)).argmax(axis=1)
    truth = np.array([m.objects.index(o) for o, _, _ in files])
    assert (pred == truth).mean() >= 0.9
