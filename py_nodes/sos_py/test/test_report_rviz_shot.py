"""The checks mission_rviz.test runs on its screenshot of rviz/mission.rviz, on the left dock of
two real grabs: the synthetic scene's (camera "No Image", RobotModel in error: no
robot_description) and a live mission's (camera image, every display fine)."""
from pathlib import Path

import numpy as np
import pytest
import yaml
from PIL import Image

from sos_py.report import rviz_shot

DATA = Path(__file__).parent / "data" / "rviz"
CONFIG = Path(__file__).resolve().parents[3] / "src" / "sos_bringup" / "rviz" / "mission.rviz"


def _screen(dock: str, view: str = "drawn") -> np.ndarray:
    """A 1400 x 900 grab: ``dock``'s left dock, a 3-D view drawn (64 colours in bands) or blank."""
    img = np.full(rviz_shot.SIZE + (3,), 48, np.uint8)
    if view == "drawn":
        v = img[rviz_shot.VIEW]
        band = (np.arange(v.shape[1]) * 64 // v.shape[1]).astype(np.uint8)
        v[:, :, 0], v[:, :, 1], v[:, :, 2] = band * 4, 255 - band * 4, (band % 8) * 32
    left = np.asarray(Image.open(DATA / f"left_dock_{dock}.png").convert("RGB"))
    img[:left.shape[0], :left.shape[1]] = left
    return img


def _names():
    return rviz_shot.display_names(yaml.safe_load(CONFIG.read_text()))


def test_the_live_grab_passes():
    assert rviz_shot.problems(_screen("live_ok"), _names()) == []


def test_no_image_and_the_robot_model_in_error_fail_naming_the_display():
    bad = rviz_shot.problems(_screen("no_image_robot_error"), _names())
    assert len(bad) == 2
    assert "camera panel shows no image" in bad[0]
    assert bad[1].endswith(": RobotModel")


@pytest.mark.parametrize("fill", [48, 200])
def test_a_blank_or_one_colour_view_fails(fill):
    img = _screen("live_ok", view="blank")
    img[rviz_shot.VIEW] = fill
    img[400:420, 600:900] = [255, 0, 0]          # a label on it is not a picture
    bad = rviz_shot.problems(img, _names())
    assert len(bad) == 1 and "3-D view" in bad[0]


def test_a_displays_panel_elsewhere_is_reported_not_passed():
    img = _screen("live_ok")
    img[rviz_shot.NAMES] = 239
    assert "no display names" in rviz_shot.problems(img)[0]


def test_a_grab_of_another_size_is_refused():
    assert "1400 x 900" in rviz_shot.problems(np.zeros((600, 800, 3), np.uint8))[0]


def test_display_names_follow_the_configuration():
    names = _names()
    assert names[:2] == ["Global Options", "Global Status"] and "RobotModel" in names



@pytest.mark.parametrize("limit, lossless", [(10_000_000, True), (20_000, False)])
def test_the_picture_is_lossless_when_it_fits_else_256_colours(tmp_path, limit, lossless):
    img = _screen("live_ok")
    n = rviz_shot.save_small_png(img, tmp_path / "s.png", limit)
    back = np.asarray(Image.open(tmp_path / "s.png").convert("RGB"))
    assert n == (tmp_path / "s.png").stat().st_size
    assert np.array_equal(back, img) == lossless
