"""Pose from far: nearest training vector + directional chamfer matching (sos_py.far.pose)."""
import numpy as np
import pytest

from sos_py.far import features as F
from sos_py.far import pose as P
from sos_py.far.synthetic import synthetic_image, synthetic_samples
from sos_py.far.train import TrainConfig, fit_model


@pytest.fixture(scope="module")
def model():
    cfg = TrainConfig(n_aug=3, pca_dim=12, max_components=1, calibrate=False)
    return fit_model(synthetic_samples(3, 18), cfg, log=lambda *_: None)


def test_directional_chamfer_prefers_the_same_shape_and_orientation():
    a = np.zeros((32, 32), np.uint8)
    a[8:24, 6:26] = 200
    b = np.zeros_like(a)
    b[4:28, 12:20] = 200                      # same area, turned by 90 degrees
    ea, ca = P.edge_map(a, (a > 0).astype(np.uint8))
    eb, cb = P.edge_map(b, (b > 0).astype(np.uint8))
    da, db = P.directional_dt(ea, ca), P.directional_dt(eb, cb)
    assert P.chamfer_cost(ea, ca, da) == pytest.approx(0.0)
    assert P.chamfer_cost(ea, ca, db) > 1.0


def test_pose_of_far_views_is_close_to_the_truth(model):
    pe = P.PoseEstimator(model)
    rng = np.random.default_rng(0)
    errs = []
    for k in (1, 2, 3):
        for yaw in (30.0, 50.0, 130.0, 250.0, 310.0):
            img = F.far_view(synthetic_image(k, yaw), rng, size_px=(20, 24))
            m = F.mask_from_dark_background(img)
            z = model.project(F.describe(img, m))
            est = pe.estimate(z, k - 1, img, m)
            assert est.likelihood.sum() == pytest.approx(1.0)
            errs.append(P.angle_diff_deg(est.yaw_deg, yaw))
    assert np.median(errs) <= 20.0


def test_refine_peak_interpolates_between_bins():
    yaws = np.arange(0, 360, 20.0)
    true = 47.0
    d = P.angle_diff_deg(yaws, true)
    assert P.refine_peak(yaws, -0.01 * d ** 2) == pytest.approx(true, abs=3.0)
    assert P.angle_diff_deg(359.0, 1.0) == pytest.approx(2.0)
