"""Consolidated homography error per superpixel and the floor / non-floor MRF (paper 002, eq. 1-4).

Equation 2 as printed, xi^2 (1 - x) + xi^2 x, is the same for both labels and so cannot decide
anything; we read it as the usual two-sided unary: labelling a superpixel floor (x = 0) costs
(xi / sigma)^2, labelling it object (x = 1) costs tau^2, so an isolated superpixel becomes object
when its error exceeds tau noise levels.  Equation 3 as printed, lambda2 (xi_i - xi_j)^2, would make
a cut between a floor and an object superpixel *dearer* the more their errors differ; we use the
contrast-sensitive Potts weight lambda2 * exp(-(xi_i - xi_j)^2 / (2 s^2)) scaled by the shared
boundary length, which keeps the intent (smooth labels, cuts along error edges) and is submodular,
so the graph cut gives the exact minimum (eq. 4).
"""
from __future__ import annotations

import cv2
import maxflow
import numpy as np


def dense_residual(g2: np.ndarray, g1w: np.ndarray, valid: np.ndarray, labels: np.ndarray,
                   n: int, blur_sigma: float = 1.0, grad_floor: float = 4.0
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Per-superpixel RMS normal flow (px) of frame 1 warped by the floor homography against frame 2.

    For a residual displacement delta, I2 - I1w ~ -grad(I) . delta, so sqrt(sum It^2 / sum |grad I|^2)
    estimates the displacement that the floor homography fails to explain, from every pixel and
    not only from the corners KLT tracks.  The per-superpixel mean of It is removed first, which
    absorbs exposure changes, and with it the part of a displacement that a uniform gradient
    explains: the texture that counts is the gradient's variance over the superpixel.  Returns
    (xi in px, texture sum |grad I - mean grad I|^2 / pixel).
    """
    if blur_sigma > 0:
        g2 = cv2.GaussianBlur(g2, (0, 0), blur_sigma)
        g1w = cv2.GaussianBlur(g1w, (0, 0), blur_sigma)
    it = g2 - g1w
    avg = 0.5 * (g2 + g1w)
    gx = cv2.Sobel(avg, cv2.CV_32F, 1, 0, ksize=3) / 8.0
    gy = cv2.Sobel(avg, cv2.CV_32F, 0, 1, ksize=3) / 8.0
    g2sum = gx * gx + gy * gy
    lab = labels.ravel()
    v = valid.ravel().astype(np.float64)
    cnt = np.bincount(lab, weights=v, minlength=n)
    s_it = np.bincount(lab, weights=(it.ravel() * v), minlength=n)
    s_it2 = np.bincount(lab, weights=(it.ravel() ** 2 * v), minlength=n)
    s_g2 = np.bincount(lab, weights=(g2sum.ravel() * v), minlength=n)
    s_gx = np.bincount(lab, weights=(gx.ravel() * v), minlength=n)
    s_gy = np.bincount(lab, weights=(gy.ravel() * v), minlength=n)
    with np.errstate(divide="ignore", invalid="ignore"):
        mean = s_it / cnt
        var_it = np.maximum(s_it2 - cnt * mean * mean, 0.0)
        # with the mean of It removed, a displacement shows only through the gradient's
        # variation: a smooth shading ramp (a white bottle's body) has gradient but no variation
        s_g2 = np.maximum(s_g2 - (s_gx * s_gx + s_gy * s_gy) / cnt, 0.0)
        # grad_floor^2 per pixel keeps flat superpixels from dividing noise by nothing
        xi = np.sqrt(var_it / (s_g2 + cnt * grad_floor ** 2))
        tex = s_g2 / cnt
    xi[~(cnt > 0)] = np.nan
    tex[~(cnt > 0)] = 0.0
    return xi, tex


def group_quantile(lab: np.ndarray, val: np.ndarray, n: int, q: float) -> tuple[np.ndarray, np.ndarray]:
    """The q-quantile (lower neighbour) of ``val`` per label 0..n-1, vectorised; NaN for empty labels."""
    out = np.full(n, np.nan)
    cnt = np.bincount(lab, minlength=n)
    if len(lab) == 0:
        return out, cnt
    order = np.lexsort((val, lab))
    starts = np.concatenate([[0], np.cumsum(cnt)[:-1]])
    has = cnt > 0
    pick = starts[has] + np.floor(q * (cnt[has] - 1)).astype(int)
    out[has] = val[order][pick]
    return out, cnt


def grid_residual(g2: np.ndarray, g1w: np.ndarray, valid: np.ndarray, labels: np.ndarray, n: int,
                  step: int = 4, win: int = 11, levels: int = 2, min_eig: float = 0.3,
                  quantile: float = 0.75) -> tuple[np.ndarray, np.ndarray]:
    """Per-superpixel homography error (px) from LK on a dense grid of pixels, frame 1 pre-warped.

    Frame 1 warped by the floor homography lines up with frame 2 wherever the floor is, so the LK
    displacement of a pixel *is* its homography error; unlike a photometric residual it does not
    saturate at a pixel or two.  Pixels without texture (small min eigenvalue) are skipped.  The
    ``quantile`` of a superpixel's errors is its consolidated error (a small object fills only
    part of its superpixel).  Returns (xi px, NaN without texture; number of grid points used).
    """
    h, w = g2.shape
    off = step // 2
    vv, uu = np.mgrid[off:h:step, off:w:step]
    eig = cv2.cornerMinEigenVal(g2, 5, ksize=3)
    keep = valid[vv, uu] & (eig[vv, uu] >= min_eig)
    pts = np.stack([uu[keep], vv[keep]], 1).astype(np.float32).reshape(-1, 1, 2)
    xi = np.full(n, np.nan)
    cnt = np.zeros(n, int)
    if len(pts) == 0:
        return xi, cnt
    crit = (cv2.TERM_CRITERIA_EPS | cv2.TERM_CRITERIA_COUNT, 10, 0.02)
    a8 = np.clip(g1w, 0, 255).astype(np.uint8)
    b8 = np.clip(g2, 0, 255).astype(np.uint8)
    q, st, _ = cv2.calcOpticalFlowPyrLK(a8, b8, pts, None, winSize=(win, win), maxLevel=levels,
                                        criteria=crit)
    ok = st.ravel() == 1
    r = np.linalg.norm((q - pts).reshape(-1, 2), axis=1)
    r[~ok] = np.nan               # lost: mostly too little texture, not evidence either way
    lab = labels[vv[keep], uu[keep]]
    lab, r = lab[ok], r[ok]
    xi, cnt = group_quantile(lab, r, n, quantile)
    return xi, cnt


def track_residual(labels: np.ndarray, n: int, p2: np.ndarray, resid: np.ndarray
                   ) -> tuple[np.ndarray, np.ndarray]:
    """Median KLT residual (px) per superpixel and the number of tracks in it (NaN where none)."""
    h, w = labels.shape
    if len(p2) == 0:
        return np.full(n, np.nan), np.zeros(n, int)
    u = np.clip(np.round(p2[:, 0]).astype(int), 0, w - 1)
    v = np.clip(np.round(p2[:, 1]).astype(int), 0, h - 1)
    lab = labels[v, u]
    med, cnt = group_quantile(lab, np.asarray(resid, float), n, 0.5)
    return med, cnt


def graph_cut(xi: np.ndarray, weight: np.ndarray, pairs: np.ndarray, boundary: np.ndarray,
              sigma: float, tau: float, lam: float, contrast: float, clip: float = 8.0) -> np.ndarray:
    """Exact minimiser (0 floor, 1 object) of eq. 1 with the unary / pairwise terms described above.

    ``weight`` (0..1 per node) scales the unary so texture-less superpixels follow their
    neighbours; NaN xi (no data) counts as floor-like with zero weight.
    """
    n = len(xi)
    z = np.nan_to_num(xi / max(sigma, 1e-9), nan=0.0)
    z = np.minimum(z, clip)
    w = np.nan_to_num(weight, nan=0.0)
    e_floor = w * z * z
    e_obj = w * tau * tau
    g = maxflow.Graph[float](n, len(pairs))
    nodes = g.add_nodes(n)
    # maxflow: a node on the sink side (segment 1 = object) pays its source capacity
    g.add_grid_tedges(nodes, e_obj, e_floor)
    if len(pairs):
        zi, zj = z[pairs[:, 0]], z[pairs[:, 1]]
        b = boundary / max(float(np.mean(boundary)), 1e-9)
        cap = lam * b * np.exp(-((zi - zj) ** 2) / (2.0 * contrast ** 2))
        g.add_edges(nodes[pairs[:, 0]], nodes[pairs[:, 1]], cap, cap)
    g.maxflow()
    return g.get_grid_segments(nodes).astype(np.uint8)


def energy(x: np.ndarray, xi, weight, pairs, boundary, sigma, tau, lam, contrast, clip=8.0) -> float:
    """Eq. 1 for a labelling (tests compare the cut against brute force)."""
    z = np.minimum(np.nan_to_num(xi / max(sigma, 1e-9), nan=0.0), clip)
    w = np.nan_to_num(weight, nan=0.0)
    e = float(np.sum(np.where(x == 1, w * tau * tau, w * z * z)))
    if len(pairs):
        b = boundary / max(float(np.mean(boundary)), 1e-9)
        cap = lam * b * np.exp(-((z[pairs[:, 0]] - z[pairs[:, 1]]) ** 2) / (2.0 * contrast ** 2))
        e += float(np.sum(cap[x[pairs[:, 0]] != x[pairs[:, 1]]]))
    return e
