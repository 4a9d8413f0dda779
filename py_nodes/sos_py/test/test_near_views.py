"""near.views: a rendered training set is rendered once, views that showed no object included."""
import numpy as np
import pytest

from sos_py.near import views as V


@pytest.fixture
def fake_sim(monkeypatch):
    calls = []

    def render(cls, d, az, realistic=None):
        calls.append((cls, az))
        return type("F", (), {"T_world_optical": np.eye(4), "az": az})()

    monkeypatch.setattr(V, "_sim", lambda: (None, render))
    # the view at azimuth 90 shows no object (crop None), the others a tiny cloud
    monkeypatch.setattr(V, "crop_frame", lambda f: None if f.az == 90.0 else (
        np.zeros((3, 3), np.float32), np.zeros((3, 3), np.uint8)))
    return calls


def _views():
    return [V.View("mug", 1.0, az, f"view_{i}") for i, az in enumerate((0.0, 90.0, 180.0))]


def test_views_without_an_object_are_not_rendered_again(tmp_path, fake_sim):
    assert V.render_views(tmp_path, _views(), log=None) == 2
    assert len(fake_sim) == 3
    assert V.render_views(tmp_path, _views(), log=None) == 2
    assert len(fake_sim) == 3                      # the empty view is marked, not redrawn
    assert sorted(p.suffix for p in (tmp_path / "mug").iterdir()) == [".no_object", ".pcd", ".pcd"]


def test_a_complete_set_starts_no_task(tmp_path, fake_sim, monkeypatch):
    V.render_views(tmp_path, _views(), log=None)

    def no_tasks(*a, **k):
        raise AssertionError("a task was started for views already rendered")

    monkeypatch.setattr("sos_py.common.executor.run_tasks", no_tasks)
    assert V.render_parallel(tmp_path, _views(), jobs=2) == 2
