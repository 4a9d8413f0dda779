"""What a screenshot of rviz with ``rviz/mission.rviz`` shows (ROS-free: numpy and PIL).

The regions are those of the configuration's window (``Window Geometry``: 1400 x 900 at 0, 0, the
camera panel above the Displays panel in the left dock). rviz reports a display's status only in
its window (the name turns red on an error, blue when it is fine), never on a topic or its log,
so the picture is what the test reads.
"""
from __future__ import annotations

from pathlib import Path

import numpy as np

SIZE = (900, 1400)                              # rows, columns of the window
CAMERA = (slice(84, 273), slice(0, 343))        # the "Camera overlay" image panel
NAMES = (slice(295, 526), slice(44, 170))       # the Displays tree's name column (no icons)
FIRST_ROW_Y, ROW_H = 311.0, 19.05               # centre of its first row (Global Options), row height
VIEW = (slice(100, 800), slice(400, 1300))      # the 3-D view
# rviz's colours of a display's name (display.cpp, status_property.cpp)
OK_BLUE, ERROR_RED = (40, 120, 197), (192, 32, 32)


def _near(img: np.ndarray, colour, tol: int = 40) -> np.ndarray:
    return np.all(np.abs(img.astype(int) - np.asarray(colour)) < tol, axis=2)


def _codes(a: np.ndarray) -> np.ndarray:
    """Each pixel's colour at 16 levels a channel, as one integer."""
    q = a.reshape(-1, 3).astype(np.int32) // 16
    return q[:, 0] * 256 + q[:, 1] * 16 + q[:, 2]


def _colours(a: np.ndarray) -> int:
    return len(np.unique(_codes(a)))


def camera_problem(img: np.ndarray) -> str:
    """Why the camera panel shows no camera image ("" when it does): rviz's "No Image" is black,
    white and the grey edges of its letters (16 colours at 16 levels a channel); an image of the
    arena, even a grey carpet, has well over a hundred."""
    cam = img[CAMERA]
    n = _colours(cam)
    if cam.std() < 10 or n <= 40:
        return f"the camera panel shows no image (std {cam.std():.1f}, {n} colours: rviz's 'No Image' has 16)"
    return ""


def display_names(config: dict) -> list[str]:
    """The rows of the Displays tree of an rviz configuration (its YAML, loaded), collapsed."""
    return ["Global Options", "Global Status"] + [d.get("Name", d.get("Class", "?"))
                                                 for d in config["Visualization Manager"]["Displays"]]


def _bands(rows: np.ndarray) -> list[float]:
    """The centres of runs of consecutive row numbers."""
    cuts = np.nonzero(np.diff(rows) > 2)[0] + 1
    return [float(r.mean()) for r in np.split(rows, cuts) if len(r)]


def displays_problem(img: np.ndarray, names: list[str] | None = None) -> str:
    """Why the Displays panel shows a display in error ("" when none is): red names (``names``,
    from ``display_names``, say which); no blue names at all means the panel is not where
    mission.rviz puts it."""
    panel = img[NAMES]
    red, blue = _near(panel, ERROR_RED), int(_near(panel, OK_BLUE).sum())
    if blue < 200:
        return f"no display names in the Displays panel ({blue} blue pixels): is the window laid out as mission.rviz says?"
    if red.sum() <= 20:
        return ""
    rows = np.nonzero(red.sum(axis=1) > 1)[0] + NAMES[0].start
    which = []
    for y in _bands(rows):
        k = int(round((y - FIRST_ROW_Y) / ROW_H))
        which.append(names[k] if names and 0 <= k < len(names) else f"row at y {y:.0f}")
    return f"in error (red in the Displays panel): {', '.join(which)}"


def view_problem(img: np.ndarray) -> str:
    """Why the picture or its 3-D view is blank ("" when something is drawn)."""
    if img.std() < 15:
        return f"the screenshot is blank (std {img.std():.1f})"
    _, counts = np.unique(_codes(img[VIEW]), return_counts=True)
    if len(counts) <= 20:
        return f"only {len(counts)} colours in the 3-D view: nothing drawn"
    top = counts.max() / counts.sum()
    return f"one colour fills {top:.0%} of the 3-D view: nothing drawn over it" if top > 0.8 else ""


def problems(img: np.ndarray, names: list[str] | None = None) -> list[str]:
    """Everything wrong with a screenshot of mission.rviz; ``names``: its Displays tree's rows."""
    if img.shape[:2] != SIZE:
        return [f"the screenshot is {img.shape[1]} x {img.shape[0]}, mission.rviz's window is {SIZE[1]} x {SIZE[0]}"]
    return [p for p in (view_problem(img), camera_problem(img), displays_problem(img, names)) if p]


def save_small_png(img: np.ndarray, path: Path, max_bytes: int = 300_000) -> int:
    """``img`` as a PNG of at most about ``max_bytes`` (the README's picture): lossless when it fits,
    else in 256 colours; its size in bytes."""
    from PIL import Image
    Image.fromarray(img).save(path, optimize=True)
    if Path(path).stat().st_size > max_bytes:
        Image.fromarray(img).quantize(256, method=Image.Quantize.MEDIANCUT).save(path, optimize=True)
    return Path(path).stat().st_size
