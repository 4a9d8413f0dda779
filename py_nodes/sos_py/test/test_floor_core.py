"""Floor segmentation core: superpixel graph, graph cut optimality, homographies, tracker, params."""
import itertools
from dataclasses import asdict

import numpy as np
import pytest

from sos_py.common.camera import PinholeCamera, optical_from_base
from sos_py.floor import motion, mrf
from sos_py.floor.evaluate import score_frame
from sos_py.floor.objects import FloorDetection, horizon_row, localize_pinhole
from sos_py.floor.params import FloorParams
from sos_py.floor.superpixels import adjacency, superpixels

CAM = PinholeCamera()
T_BO = optical_from_base(0.45, 10.0)


def test_adjacency_of_a_known_label_image():
    lab = np.array([[0, 0, 1], [2, 2, 1], [2, 3, 3]], np.int32)
    pairs, length = adjacency(lab)
    got = {tuple(p): int(n) for p, n in zip(pairs, length)}
    assert got == {(0, 1): 1, (0, 2): 2, (1, 2): 1, (1, 3): 1, (2, 3): 2}


@pytest.mark.parametrize("method", ["slic", "seeds", "grid"])
def test_superpixels_are_contiguous_labels(method):
    rng = np.random.default_rng(0)
    img = (rng.random((60, 80, 3)) * 255).astype(np.uint8)
    lab = superpixels(img, method, 10, 2)
    assert lab.shape == (60, 80)
    assert lab.min() == 0 and set(np.unique(lab)) == set(range(lab.max() + 1))
    assert 10 <= lab.max() + 1 <= 200


def test_graph_cut_is_the_exact_minimum_of_the_energy():
    rng = np.random.default_rng(3)
    for trial in range(5):
        n = 9
        xi = rng.gamma(1.5, 1.0, n)
        w = rng.uniform(0.2, 1.0, n)
        pairs = np.array([(i, j) for i in range(n) for j in range(i + 1, n) if rng.random() < 0.35])
        bl = rng.uniform(1, 10, len(pairs))
        args = (xi, w, pairs, bl, 1.0, 2.0, 1.5, 1.0)
        x = mrf.graph_cut(*args)
        e_cut = mrf.energy(x, *args)
        e_best = min(mrf.energy(np.array(c), *args) for c in itertools.product([0, 1], repeat=n))
        assert e_cut == pytest.approx(e_best, abs=1e-9), trial


def test_isolated_superpixel_is_object_when_error_exceeds_tau():
    xi = np.array([0.5, 5.0])
    x = mrf.graph_cut(xi, np.ones(2), np.zeros((0, 2), int), np.zeros(0), 1.0, 3.0, 1.0, 1.0)
    assert list(x) == [0, 1]


def test_predicted_homography_maps_floor_points():
    T_w1 = np.eye(4) @ T_BO
    T_b = np.eye(4)
    T_b[:2, :2] = [[np.cos(0.1), -np.sin(0.1)], [np.sin(0.1), np.cos(0.1)]]
    T_b[:2, 3] = [0.3, 0.05]
    T_w2 = T_b @ T_BO
    pts_w = np.array([[1.0, 0.2, 0, 1], [3.0, -0.5, 0, 1], [5.0, 1.0, 0, 1], [2.0, 0.0, 0, 1]])
    uv1 = CAM.project((np.linalg.inv(T_w1) @ pts_w.T).T[:, :3])
    uv2 = CAM.project((np.linalg.inv(T_w2) @ pts_w.T).T[:, :3])
    n, d = motion.floor_plane_optical(T_BO)
    T21 = np.linalg.inv(T_w2) @ T_w1
    H = motion.predicted_homography(CAM.K, T21, n, d)
    assert np.allclose(motion.apply_h(H, uv1), uv2, atol=1e-6)
    # the planar parametrisation reproduces the same motion
    q = motion.planar_motion_from_T(T21, T_BO)
    assert np.allclose(q, [0.3, 0.05, 0.1], atol=1e-9)
    assert np.allclose(motion.planar_motion_T(*q, T_BO), T21, atol=1e-9)


def test_planar_fit_recovers_the_motion_from_noisy_tracks_with_outliers():
    rng = np.random.default_rng(1)
    n, d = motion.floor_plane_optical(T_BO)
    T21 = motion.planar_motion_T(0.25, -0.03, 0.05, T_BO)
    H = motion.predicted_homography(CAM.K, T21, n, d)
    p1 = np.stack([rng.uniform(0, 640, 300), rng.uniform(200, 480, 300)], 1)
    p2 = motion.apply_h(H, p1) + rng.normal(0, 0.2, p1.shape)
    p2[:30] += rng.uniform(-15, 15, (30, 2))          # objects / bad tracks
    q, _ = motion.fit_planar_motion(motion.Tracks(p1, p2), np.ones(300, bool), CAM.K, T_BO, np.zeros(3))
    assert np.allclose(q, [0.25, -0.03, 0.05], atol=[0.005, 0.005, 0.002])


def test_pinhole_localisation_and_covariance_grow_with_distance():
    hz = horizon_row(CAM, T_BO)
    assert hz == pytest.approx(239.5 - 525 * np.tan(np.radians(10)), abs=1e-6)
    covs = []
    for dist in (1.5, 3.0, 6.0):
        uv = CAM.project((np.linalg.inv(T_BO) @ [dist, 0.2, 0, 1])[None, :3])[0]
        u, v = int(round(uv[0])), int(round(uv[1]))
        det = FloorDetection((u - 2, v - 4, u + 3, v), np.ones((4, 5), bool), np.zeros((0, 2)), 20, 9.0)
        localize_pinhole(det, CAM, T_BO, 1.0, 0.5)
        # contact row v - 1 + 0.5 and half the blob width behind it: within 3 % of the distance
        assert np.linalg.norm(det.ground_xy - [dist, 0.2]) < 0.03 * dist + 0.02
        covs.append(np.trace(det.ground_cov))
    assert covs[0] < covs[1] < covs[2]
    assert covs[2] > 4 * covs[1]       # range variance grows ~ with the 4th power of distance


def test_score_frame_counts_recall_and_false_positives():
    ids = np.zeros((20, 20), np.int32)
    ids[5:8, 5:8] = 1
    ids[12:15, 12:15] = 2
    blobs = [((4, 4, 9, 9), np.ones((5, 5), bool)), ((0, 15, 2, 17), np.ones((2, 2), bool))]
    sc = score_frame(blobs, [np.array([1.0, 0.0]), None], ids, {1: np.array([1.1, 0.0]), 2: np.zeros(2)})
    found = {s.obj_id: s.detected for s in sc.objects}
    assert found == {1: True, 2: False}
    assert sc.false_positives == 1
    assert sc.objects[0].loc_error_m == pytest.approx(0.1)


def test_yaml_defaults_equal_the_dataclass_defaults():
    assert asdict(FloorParams.load()) == asdict(FloorParams())


def test_unknown_or_mistyped_parameters_are_named():
    with pytest.raises(ValueError, match="mrf_tua"):
        FloorParams.from_dict({"mrf": {"tua": 3}})
    with pytest.raises(ValueError, match="superpixels_region_size"):
        FloorParams.from_dict({"superpixels/region_size": "big"})
