"""Descriptors and masks of the far guess (sos_py.far.features) on tiny synthetic blobs."""
import numpy as np
import pytest

from sos_py.far import features as F
from sos_py.far.synthetic import synthetic_image


def _blob(k=1, yaw=30.0):
    img = synthetic_image(k, yaw)
    return img, F.mask_from_dark_background(img)


def test_mask_from_dark_background_finds_the_object_even_touching_the_border():
    img = np.full((20, 20, 3), 25, np.uint8)
    img[5:15, 0:20] = (200, 40, 40)           # spans the whole width, like a COIL car
    m = F.mask_from_dark_background(img)
    assert m[5:15].all() and not m[:5].any() and not m[15:].any()


def test_mask_keeps_only_the_largest_component():
    img = np.full((30, 30, 3), 20, np.uint8)
    img[2:4, 2:4] = 220
    img[10:25, 10:25] = 180
    m = F.mask_from_dark_background(img)
    assert m.sum() == 225 and not m[2:4, 2:4].any()


@pytest.mark.parametrize("name,dim", [("chroma_shape", None), ("hu_rgb82", 82)])
def test_descriptors_have_fixed_length_and_are_finite(name, dim):
    img, m = _blob()
    v = F.describe(img, m, name)
    assert np.all(np.isfinite(v))
    if dim:
        assert v.shape == (dim,)
    small = F.far_view(img, np.random.default_rng(0), size_px=(12, 12))
    assert F.describe(small, F.mask_from_dark_background(small), name).shape == v.shape


def test_chroma_shape_ignores_a_brightness_gain_but_the_papers_rgb_histogram_does_not():
    img, m = _blob(3, 40.0)
    dark = (img.astype(float) * 0.7).astype(np.uint8)
    a, b = F.chroma_shape(img, m), F.chroma_shape(dark, m)
    other = F.chroma_shape(*_blob(4, 40.0))
    # all but the last block (absolute brightness, 2 values, deliberately weak) are gain-free
    assert np.linalg.norm(a[:-2] - b[:-2]) < 0.1 * np.linalg.norm(a[:-2] - other[:-2])
    assert np.linalg.norm(a - b) < 0.5 * np.linalg.norm(a - other)
    h = F.hu_rgb82(img, m)[7:]
    h_dark = F.hu_rgb82(dark, m)[7:]
    assert np.abs(h - h_dark).sum() > 0.5      # histogram mass moved to other bins


def test_chroma_shape_is_nearly_size_invariant():
    img, m = _blob(2, 0.0)
    rng = np.random.default_rng(1)
    far = F.far_view(img, rng, size_px=(20, 20), gain=(1, 1), blur_sigma_max=0, noise_sigma=0)
    v_far = F.chroma_shape(far, F.mask_from_dark_background(far))
    v_near = F.chroma_shape(img, m)
    others = [F.chroma_shape(*_blob(k, 0.0)) for k in (3, 4, 5, 6)]
    assert np.linalg.norm(v_far - v_near) < min(np.linalg.norm(v_near - o) for o in others)


def test_small_masks_are_rejected_with_a_reason():
    img, _ = _blob()
    m = np.zeros(img.shape[:2], bool)
    m[10:14, 10:14] = True                     # 16 px
    with pytest.raises(F.FeatureError, match="16 px"):
        F.describe(img, m)
    with pytest.raises(F.FeatureError, match="0 px"):
        F.describe(img, np.zeros_like(m), "hu_rgb82")


def test_bad_contours_and_nan_input_are_rejected_with_a_reason():
    img, m = _blob()
    with pytest.raises(F.FeatureError, match="empty contour"):
        F.describe(img, m, "hu_rgb82", contour=np.zeros((0, 2)))
    open_c = np.array([[10, 10], [11, 10], [12, 10], [12, 11], [12, 12], [12, 13], [30, 40]])
    with pytest.raises(F.FeatureError, match="open contour"):
        F.check_contour(open_c)
    with pytest.raises(F.FeatureError, match="no area"):
        F.check_contour(np.array([[0, 0], [1, 1], [2, 2], [1, 1]]))
    with pytest.raises(F.FeatureError, match="non-finite"):
        F.check_contour(np.array([[0, 0], [np.nan, 1], [2, 0]]))
    closed = F.outer_contour(m)
    assert F.check_contour(closed).shape[1] == 2
    with pytest.raises(F.FeatureError, match="shape"):
        F.describe(img, m[:-1])
    with pytest.raises(ValueError, match="known: chroma_shape, hu_rgb82"):
        F.describe(img, m, "sift")


def test_far_view_sizes_and_noise():
    img, _ = _blob()
    rng = np.random.default_rng(0)
    sizes = {F.far_view(img, rng).shape[0] for _ in range(40)}
    assert min(sizes) >= 12 and max(sizes) <= 24 and len(sizes) > 5
