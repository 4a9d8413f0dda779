"""Existential probability and pose belief over views (sos_py.far.belief, 001 eq. 1-4)."""
import numpy as np
import pytest

from sos_py.far.belief import FarBelief, fuse_eps
from sos_py.far.model import UnknownQueryError


def test_ep_is_the_normalized_product_of_view_scores():
    b = FarBelief(["a", "b"], p_clip=1e-9)
    b.update(1, [0.7, 0.2])
    b.update(1, [0.6, 0.4])
    # eta * prod P(E|I_k), eta over E in {0, 1}
    ea = 0.7 * 0.6 / (0.7 * 0.6 + 0.3 * 0.4)
    eb = 0.2 * 0.4 / (0.2 * 0.4 + 0.8 * 0.6)
    assert b.eps(1)["a"] == pytest.approx(ea)
    assert b.eps(1)["b"] == pytest.approx(eb)
    assert fuse_eps([[0.7, 0.2], [0.6, 0.4]], p_clip=1e-9) == pytest.approx([ea, eb])
    assert b.blob(1).n_views == 2


def test_pruning_at_the_threshold_and_similar_queries():
    b = FarBelief(["a", "b", "c"], ep_threshold=0.45)
    b.update(1, {"a": 0.9, "b": 0.5, "c": 0.01})
    b.update(2, {"a": 0.1, "b": 0.2, "c": 0.3})
    assert b.similar_queries(1) == ["a", "b"]
    assert b.similar_queries(2) == [] and not b.is_candidate(2)
    assert b.candidates() == [1]
    assert b.similar_queries(99) == ["a", "b", "c"]     # never seen: nothing ruled out


def test_one_confident_wrong_view_is_outvoted_by_clipping():
    b = FarBelief(["a"], p_clip=1e-3)
    b.update(1, [1e-12])
    for _ in range(2):
        b.update(1, [0.999])
    assert b.eps(1)["a"] > 0.5


def test_a_few_garbage_views_do_not_outvote_many_good_ones_at_the_default_clip():
    # what missions showed: a shampoo blob scored ~0.9 in most views and exactly 0 in a few
    # (partial masks); at p_clip 1e-3 five zeros outweigh twelve 0.9s, at the default they do not
    views = [0.9] * 12 + [0.0] * 5
    old = FarBelief(["a"], p_clip=1e-3)
    new = FarBelief(["a"])
    for p in views:
        old.update(1, [p])
        new.update(1, [p])
    assert old.eps(1)["a"] < 0.2 < 0.9 < new.eps(1)["a"]
    # and a blob that is not the query (scores ~0 with one stray 0.9) stays out
    no = FarBelief(["a"])
    for p in [0.0] * 8 + [0.9]:
        no.update(1, [p])
    assert no.eps(1)["a"] < 0.01


def test_the_mission_and_the_node_fuse_with_far_yaml_settings():
    from sos_py.far.guess import FarGuesser
    from sos_py.mission.models import far_params
    import inspect
    cfg = far_params()
    assert cfg["p_clip"] == inspect.signature(FarGuesser).parameters["p_clip"].default
    assert cfg["p_clip"] == inspect.signature(FarBelief).parameters["p_clip"].default


def test_bad_scores_give_no_update_with_a_reason():
    b = FarBelief(["a", "b"])
    r = b.update(3, [np.nan, 0.5])
    assert not r.updated and "not finite" in r.reason
    r = b.update(3, [0.5])
    assert not r.updated and "missing" in r.reason
    r = b.update(3, [1.5, 0.5])
    assert not r.updated and "outside" in r.reason
    r = b.reject(3, "mask has 5 px (< 20)")
    assert not r.updated and b.blob(3).last_reason == "mask has 5 px (< 20)"
    assert b.blob(3).n_views == 0 and b.eps(3) == {"a": 0.5, "b": 0.5}


def test_unknown_queries_and_bad_threshold():
    with pytest.raises(UnknownQueryError, match="'cup'.*known objects: a, b"):
        FarBelief(["a", "cup"], known_objects=["a", "b"])
    with pytest.raises(ValueError):
        FarBelief(["a"], ep_threshold=1.5)
    with pytest.raises(ValueError):
        FarBelief([])


def test_pose_belief_fuses_views_taken_from_different_bearings():
    bins = np.arange(0, 360, 20.0)
    true_map_yaw = 100.0
    b = FarBelief(["a"])

    def view(bearing, peak_sharpness=0.02):
        rel = (true_map_yaw - bearing) % 360
        d = np.minimum(np.abs(bins - rel), 360 - np.abs(bins - rel))
        return np.exp(-peak_sharpness * d) + 0.3     # weak, ambiguous single views

    for bearing in (0.0, 45.0, 90.0, 200.0):
        b.update(1, [0.8], {"a": view(bearing)}, view_bearing_deg=bearing, yaw_bins_deg={"a": bins})
    st = b.blob(1).queries["a"]
    assert abs(st.yaw_deg - true_map_yaw) <= 10.0
    assert st.yaw_belief.sum() == pytest.approx(1.0)
    assert st.yaw_belief.max() > 3.0 / len(bins)
