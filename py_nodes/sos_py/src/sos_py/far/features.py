"""Appearance descriptors of a small segmented blob (papers 002 III-B, 000 3.4).

Two descriptors feed the same per-object GMMs:

* ``hu_rgb82`` -- the papers' exact vector: 7 log-scaled Hu moments of the outer contour and a
  25-bin histogram of each RGB channel over the mask (82-d; PCA to 7 happens in the model).
* ``chroma_shape`` (default) -- built to survive what changes between a near training image and
  a far view: brightness gain (colour as chromaticity, brightness divided by its median) and
  size (everything resampled into the blob's own bounding box, so 12 px and 128 px look alike).

Images are RGB uint8 ``HxWx3`` arrays; masks are ``HxW`` bool (or uint8, nonzero = object).
A bad blob raises :class:`FeatureError` whose message is the reason, so a caller can skip the
belief update and say why.
"""
from __future__ import annotations

import cv2
import numpy as np

MIN_MASK_PX = 20          # below this a blob carries no usable shape or colour (issue 5)
DEFAULT_DESCRIPTOR = "chroma_shape"

_PATCH = 8                # side of the normalized shape/brightness patches, px
_CPATCH = 4               # side of the chromaticity patch, px
_RG_BINS = 6              # rg-chromaticity histogram bins per axis
_I_BINS = 8               # bins of brightness / median brightness over [0, 2.5]
_LEVEL_WEIGHT = 0.6       # weight of the (not gain-invariant) absolute brightness block


class FeatureError(ValueError):
    """The blob cannot be described; ``str(err)`` is the reason."""


# ---------------------------------------------------------------------------------------------
# masks and contours

def mask_from_dark_background(rgb: np.ndarray, margin: float = 22.0) -> np.ndarray:
    """Object mask of an image taken on a dark background (the COIL layout).

    The background level is the 10th percentile of the brightest channel: objects often fill
    the frame to its border, so the border itself is no estimate, but some background is always
    darker than the object. Only the largest 8-connected component is kept, as a floor
    segmenter would return one blob.
    """
    img = _check_rgb(rgb)
    v = img.max(axis=2).astype(np.float32)
    mask = v > float(np.percentile(v, 10)) + margin
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask.astype(np.uint8), connectivity=8)
    if n <= 1:
        return np.zeros(v.shape, bool)
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    return labels == best


def outer_contour(mask: np.ndarray) -> np.ndarray:
    """The largest outer contour of ``mask`` as an Nx2 int array (closed polygon)."""
    m = _check_mask(mask)
    contours, _ = cv2.findContours(m.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    if not contours:
        raise FeatureError("empty contour: the mask has no outline")
    c = max(contours, key=cv2.contourArea).reshape(-1, 2)
    return c


def check_contour(points: np.ndarray, max_gap_px: float = 2.0) -> np.ndarray:
    """Validate a contour given by a segmenter (Nx2 pixels); return it as float32.

    Raises FeatureError for an empty contour, fewer than 3 points, a polygon that encloses no
    area, or an open one (its last point farther than ``max_gap_px`` and than the longest step
    between consecutive points from the first).
    """
    p = np.asarray(points, dtype=np.float32).reshape(-1, 2) if len(points) else np.zeros((0, 2))
    if len(p) == 0:
        raise FeatureError("empty contour")
    if not np.all(np.isfinite(p)):
        raise FeatureError("contour has non-finite points")
    if len(p) < 3:
        raise FeatureError(f"contour has {len(p)} points (need at least 3)")
    steps = np.linalg.norm(np.diff(p, axis=0), axis=1)
    gap = float(np.linalg.norm(p[-1] - p[0]))
    if gap > max(max_gap_px, float(steps.max()) * 1.01):
        raise FeatureError(f"open contour: its ends are {gap:.1f} px apart")
    if abs(cv2.contourArea(p)) < 1.0:
        raise FeatureError("degenerate contour: it encloses no area")
    return p


# ---------------------------------------------------------------------------------------------
# descriptors

def hu_rgb82(rgb: np.ndarray, mask: np.ndarray, contour: np.ndarray | None = None) -> np.ndarray:
    """The papers' 82-d vector: 7 log-scaled Hu moments + 3 x 25-bin RGB histograms."""
    img, m = _check_blob(rgb, mask)
    c = outer_contour(m) if contour is None else check_contour(contour)
    mom = cv2.moments(c.astype(np.float32).reshape(-1, 1, 2))
    if mom["m00"] <= 0:
        raise FeatureError("degenerate contour: it encloses no area")
    hu = cv2.HuMoments(mom).ravel()
    # the usual log scaling: the raw moments span 20 orders of magnitude
    hu_log = -np.sign(hu) * np.log10(np.abs(hu) + 1e-30)
    px = img[m]
    hists = [np.histogram(px[:, ch], bins=25, range=(0, 256))[0] for ch in range(3)]
    hist = np.concatenate(hists).astype(np.float64) / len(px)
    return _finite(np.concatenate([hu_log, hist]), "hu_rgb82")


def chroma_shape(rgb: np.ndarray, mask: np.ndarray, contour: np.ndarray | None = None) -> np.ndarray:
    """Default descriptor: gain-invariant colour and a size-normalized shape/brightness patch.

    Blocks (each scaled so that no block dominates the later PCA by its length):
    rg-chromaticity histogram (36, Hellinger), brightness/median histogram (8), mask patch (64),
    brightness/median patch (64), chromaticity patch (2 x 16), log aspect ratio and fill (2).
    """
    img, m = _check_blob(rgb, mask)
    if contour is not None:
        check_contour(contour)
    ys, xs = np.nonzero(m)
    y0, y1, x0, x1 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
    h, w = y1 - y0, x1 - x0
    crop = img[y0:y1, x0:x1].astype(np.float32)
    cm = m[y0:y1, x0:x1].astype(np.float32)

    inten = crop.sum(axis=2)
    s = np.maximum(inten, 1.0)
    chrom = crop[..., :2] / s[..., None]                 # r, g; b = 1 - r - g
    med = float(np.median(inten[cm > 0]))
    if med <= 0:
        raise FeatureError("blob is black: no colour to describe")
    rel = inten / med

    # colour histogram, weighted by brightness so dark (noisy-chroma) pixels count less
    sel = cm > 0
    wts = np.sqrt(rel[sel])
    hrg = _soft_hist2d(chrom[sel][:, 0], chrom[sel][:, 1], wts, _RG_BINS, 0.0, 0.75)
    ib = np.minimum((rel[sel] * (_I_BINS / 2.5)).astype(np.intp), _I_BINS - 1)
    hi = np.bincount(ib, minlength=_I_BINS) / max(1, ib.size)

    # resample into a square around the box, so aspect stays visible in the patch
    side = max(h, w)
    pad_y, pad_x = (side - h) // 2, (side - w) // 2
    sq = np.zeros((side, side, 4), np.float32)
    sq[pad_y:pad_y + h, pad_x:pad_x + w, 0] = cm
    sq[pad_y:pad_y + h, pad_x:pad_x + w, 1] = rel * cm
    sq[pad_y:pad_y + h, pad_x:pad_x + w, 2:] = chrom * cm[..., None]
    small = cv2.resize(sq, (_PATCH, _PATCH), interpolation=cv2.INTER_AREA)
    pm = small[..., 0]
    pi = small[..., 1]
    csmall = cv2.resize(sq, (_CPATCH, _CPATCH), interpolation=cv2.INTER_AREA)
    cw = np.maximum(csmall[..., 0:1], 1e-3)
    pc = np.where(csmall[..., 0:1] > 0.05, csmall[..., 2:] / cw, 1.0 / 3.0)

    shape = np.array([np.log(w / h), sel.sum() / float(h * w)])
    # absolute brightness, weakly: a gain moves it by +-0.3, black vs white objects by ~2
    level = np.array([np.log(med / 3.0 / 100.0), np.mean(inten[sel] < 3 * 50.0)])
    blocks = [
        (np.sqrt(hrg), 1.5),
        (np.sqrt(hi), 0.8),
        (pm.ravel(), 1.0),
        (pi.ravel(), 1.0),
        (pc.ravel() * 3.0, 1.0),
        (shape, 0.8),
        (level, _LEVEL_WEIGHT),
    ]
    # block weight / sqrt(length): each block has a comparable share of the total variance
    v = np.concatenate([b * (wt / np.sqrt(b.size)) for b, wt in blocks])
    return _finite(v, "chroma_shape")


DESCRIPTORS = {"chroma_shape": chroma_shape, "hu_rgb82": hu_rgb82}


def describe(rgb: np.ndarray, mask: np.ndarray, descriptor: str = DEFAULT_DESCRIPTOR,
             contour: np.ndarray | None = None) -> np.ndarray:
    """The named descriptor of a blob (raises FeatureError with the reason if it has none)."""
    try:
        fn = DESCRIPTORS[descriptor]
    except KeyError:
        raise ValueError(f"unknown descriptor '{descriptor}'; known: {', '.join(DESCRIPTORS)}") from None
    return fn(rgb, mask, contour)


# ---------------------------------------------------------------------------------------------
# augmentation: how a near training image looks from far (the far-test protocol)

def far_view(rgb: np.ndarray, rng: np.random.Generator, size_px: tuple[int, int] = (12, 24),
             gain: tuple[float, float] = (0.7, 1.3), blur_sigma_max: float = 0.8,
             noise_sigma: float = 5.0, squeeze: float = 0.0) -> np.ndarray:
    """Shrink a full-resolution image to ``size_px`` pixels, then apply gain, blur and noise.

    ``squeeze`` > 0 also stretches the width by up to that fraction, which mimics a small
    turn of the object about its vertical axis.
    """
    img = _check_rgb(rgb).astype(np.float32)
    n = int(rng.integers(size_px[0], size_px[1] + 1))
    h, w = img.shape[:2]
    sc = n / max(h, w)
    sx = sc * (1.0 + rng.uniform(-squeeze, squeeze)) if squeeze > 0 else sc
    out = cv2.resize(img, (max(1, int(round(w * sx))), max(1, int(round(h * sc)))),
                     interpolation=cv2.INTER_AREA)
    out = out * rng.uniform(*gain)
    sig = rng.uniform(0.0, blur_sigma_max)
    if sig > 0.05:
        out = cv2.GaussianBlur(out, (0, 0), sig)
    out = out + rng.normal(0.0, noise_sigma, out.shape)
    return np.clip(out, 0, 255).astype(np.uint8)


def jitter(rgb: np.ndarray, rng: np.random.Generator, gain: tuple[float, float] = (0.7, 1.3),
           blur_sigma_max: float = 0.8, noise_sigma: float = 5.0) -> np.ndarray:
    """Lighting gain, blur and noise on an image already at its far size (mask unchanged)."""
    out = _check_rgb(rgb).astype(np.float32) * rng.uniform(*gain)
    sig = rng.uniform(0.0, blur_sigma_max)
    if sig > 0.05:
        out = cv2.GaussianBlur(out, (0, 0), sig)
    out = out + rng.normal(0.0, noise_sigma, out.shape)
    return np.clip(out, 0, 255).astype(np.uint8)


# ---------------------------------------------------------------------------------------------
# helpers

def load_rgb(path) -> np.ndarray:
    """Read an image file as RGB uint8; raises FeatureError naming the file if unreadable."""
    img = cv2.imread(str(path), cv2.IMREAD_COLOR)
    if img is None:
        raise FeatureError(f"cannot read image {path}")
    return cv2.cvtColor(img, cv2.COLOR_BGR2RGB)


def _soft_hist2d(a, b, w, bins, lo, hi):
    # bilinear vote: at 12 px a blob has ~100 pixels, hard bins would flicker with noise
    fa = np.minimum(np.maximum((a - lo) * (bins / (hi - lo)) - 0.5, 0.0), bins - 1.0)
    fb = np.minimum(np.maximum((b - lo) * (bins / (hi - lo)) - 0.5, 0.0), bins - 1.0)
    ia, ib = fa.astype(np.intp), fb.astype(np.intp)
    da, db = fa - ia, fb - ib
    ia1, ib1 = np.minimum(ia + 1, bins - 1), np.minimum(ib + 1, bins - 1)
    idx = np.concatenate([ia * bins + ib, ia1 * bins + ib, ia * bins + ib1, ia1 * bins + ib1])
    vote = np.concatenate([w * (1 - da) * (1 - db), w * da * (1 - db), w * (1 - da) * db, w * da * db])
    hist = np.bincount(idx, weights=vote, minlength=bins * bins)
    tot = hist.sum()
    return hist / tot if tot > 0 else hist


def _check_rgb(rgb) -> np.ndarray:
    img = np.asarray(rgb)
    if img.ndim != 3 or img.shape[2] != 3 or img.size == 0:
        raise FeatureError(f"image must be HxWx3 RGB, got shape {img.shape}")
    return img


def _check_mask(mask) -> np.ndarray:
    m = np.asarray(mask)
    if m.ndim != 2:
        raise FeatureError(f"mask must be HxW, got shape {m.shape}")
    return m > 0


def _check_blob(rgb, mask):
    img = _check_rgb(rgb)
    m = _check_mask(mask)
    if m.shape != img.shape[:2]:
        raise FeatureError(f"mask shape {m.shape} differs from image shape {img.shape[:2]}")
    n = int(m.sum())
    if n < MIN_MASK_PX:
        raise FeatureError(f"mask has {n} px (< {MIN_MASK_PX})")
    return img, m


def _finite(v: np.ndarray, name: str) -> np.ndarray:
    if not np.all(np.isfinite(v)):
        raise FeatureError(f"{name} feature has NaN/inf values")
    return v.astype(np.float64)
