"""Procedural textures (numpy RGB uint8) for objects, floors and walls, and their PNG cache.

Everything is generated from a seed, so an arena looks the same on every machine and nothing
binary is committed. Images are HxWx3 uint8 in RGB order.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

import cv2
import numpy as np

CACHE_VERSION = "v2"


def cache_dir() -> Path:
    """Where generated meshes and textures go: $SOS_SIM_CACHE, else /tmp/sos_sim_cache/<version>."""
    root = Path(os.environ.get("SOS_SIM_CACHE", "/tmp/sos_sim_cache")) / CACHE_VERSION
    root.mkdir(parents=True, exist_ok=True)
    return root


def stable_seed(*parts) -> int:
    """A seed from strings/ints that does not change between Python runs (unlike hash())."""
    h = hashlib.sha1("/".join(str(p) for p in parts).encode()).digest()
    return int.from_bytes(h[:4], "little")


def write_png(path: Path, rgb: np.ndarray) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(f".{os.getpid()}.tmp.png")
    if not cv2.imwrite(str(tmp), np.ascontiguousarray(rgb[:, :, ::-1])):
        raise RuntimeError(f"cannot write {path}")
    os.replace(tmp, path)  # atomic, so parallel processes never read half a file
    return path


def _rgb(color) -> np.ndarray:
    c = np.asarray(color, dtype=float)
    return (c * 255.0 if c.max() <= 1.0 else c).clip(0, 255)


def smooth_noise(h: int, w: int, scale: float, rng: np.random.Generator) -> np.ndarray:
    """Value noise in [-1, 1] with features about ``scale`` pixels wide."""
    gh, gw = max(2, int(h / scale) + 2), max(2, int(w / scale) + 2)
    g = rng.standard_normal((gh, gw)).astype(np.float32)
    n = cv2.resize(g, (w, h), interpolation=cv2.INTER_CUBIC)
    return np.clip(n / (np.abs(n).max() + 1e-6), -1, 1)


def solid(h: int, w: int, color, rng: np.random.Generator, grain: float = 6.0) -> np.ndarray:
    """A plain colour with a little surface grain (a real plastic is never perfectly flat)."""
    base = _rgb(color)
    n = rng.standard_normal((h, w, 1)) * grain + smooth_noise(h, w, 8, rng)[..., None] * grain
    return (base + n).clip(0, 255).astype(np.uint8)


def stripes(h: int, w: int, colors, rng: np.random.Generator, width: int = 8,
            vertical: bool = False) -> np.ndarray:
    img = np.zeros((h, w, 3), np.float64)
    idx = (np.arange(w) if vertical else np.arange(h)) // max(1, width)
    cols = np.array([_rgb(c) for c in colors])
    band = cols[idx % len(cols)]
    img[:] = band[None, :, :] if vertical else band[:, None, :]
    img += rng.standard_normal((h, w, 1)) * 4
    return img.clip(0, 255).astype(np.uint8)


def checker(h: int, w: int, colors, n: int, rng: np.random.Generator) -> np.ndarray:
    cols = np.array([_rgb(c) for c in colors])
    yy, xx = np.mgrid[0:h, 0:w]
    k = ((yy * n // h) + (xx * n // w)) % len(cols)
    img = cols[k] + rng.standard_normal((h, w, 1)) * 4
    return img.clip(0, 255).astype(np.uint8)


def label(h: int, w: int, bg, band, text: str, rng: np.random.Generator, ink=(20, 20, 20),
          logo=None) -> np.ndarray:
    """A product label: a coloured band with printed text, small print lines and a logo.

    The text and print give the wide face many keypoints; side faces stay plain, which is what
    makes recognition depend on the viewpoint.
    """
    img = solid(h, w, bg, rng, grain=3).astype(np.float64)
    y0, y1 = int(h * 0.28), int(h * 0.72)
    img[y0:y1] = _rgb(band)
    img = img.clip(0, 255).astype(np.uint8)
    ink_c = tuple(int(c) for c in _rgb(ink))
    font = cv2.FONT_HERSHEY_DUPLEX
    scale = 1.0
    (tw, th), _ = cv2.getTextSize(text, font, scale, 2)
    scale = min(0.9 * w / max(tw, 1), 0.3 * h / max(th, 1))
    (tw, th), _ = cv2.getTextSize(text, font, scale, 2)
    cv2.putText(img, text, ((w - tw) // 2, (y0 + y1 + th) // 2), font, scale, ink_c,
                max(1, int(scale * 2)), cv2.LINE_AA)
    # small print below the band
    for i in range(3):
        yy = int(y1 + (i + 1) * (h - y1) / 4.5)
        x = int(w * 0.1)
        while x < w * 0.9:
            seg = int(rng.integers(3, max(4, w // 8)))
            cv2.line(img, (x, yy), (min(x + seg, int(w * 0.9)), yy), ink_c, 1)
            x += seg + int(rng.integers(2, 6))
    if logo is not None:
        r = max(2, int(min(h, w) * 0.09))
        cv2.circle(img, (int(w * 0.2), int(h * 0.15)), r, tuple(int(c) for c in _rgb(logo)), -1,
                   cv2.LINE_AA)
    return img


def buttons(h: int, w: int, body, button_colors, rows: int, cols: int,
            rng: np.random.Generator) -> np.ndarray:
    """A remote-control/keypad face: a grid of rounded buttons."""
    img = solid(h, w, body, rng, grain=3)
    bc = [tuple(int(c) for c in _rgb(b)) for b in button_colors]
    for r in range(rows):
        for c in range(cols):
            cx = int((c + 0.5) * w / cols)
            cy = int((r + 0.5) * h / rows)
            rad = max(1, int(0.3 * min(w / cols, h / rows)))
            cv2.circle(img, (cx, cy), rad, bc[(r * cols + c) % len(bc)], -1, cv2.LINE_AA)
    return img


def display_face(h: int, w: int, body, rng: np.random.Generator) -> np.ndarray:
    """A multimeter front: body colour, dark LCD with digits, a rotary dial and sockets."""
    img = solid(h, w, body, rng, grain=3)
    x0, x1, y0, y1 = int(w * 0.12), int(w * 0.88), int(h * 0.06), int(h * 0.32)
    img[y0:y1, x0:x1] = (150, 170, 140)
    cv2.putText(img, "8.88", (x0 + (x1 - x0) // 8, y1 - (y1 - y0) // 5), cv2.FONT_HERSHEY_SIMPLEX,
                (y1 - y0) / 30.0, (30, 30, 30), max(1, (y1 - y0) // 12), cv2.LINE_AA)
    c = (w // 2, int(h * 0.6))
    r = int(min(w, h) * 0.22)
    cv2.circle(img, c, r, (40, 40, 40), -1, cv2.LINE_AA)
    cv2.line(img, c, (c[0] + int(r * 0.8), c[1] - int(r * 0.5)), (230, 230, 230), max(1, r // 6))
    for k, col in enumerate([(200, 30, 30), (20, 20, 20), (20, 20, 20)]):
        cv2.circle(img, (int(w * (0.25 + 0.25 * k)), int(h * 0.9)), max(1, int(min(w, h) * 0.05)),
                   col, -1, cv2.LINE_AA)
    return img


def dots(h: int, w: int, bg, colors, n: int, rng: np.random.Generator) -> np.ndarray:
    img = solid(h, w, bg, rng, grain=3)
    for _ in range(n):
        col = tuple(int(c) for c in _rgb(colors[int(rng.integers(len(colors)))]))
        r = int(rng.integers(max(1, min(h, w) // 20), max(2, min(h, w) // 8)))
        cv2.circle(img, (int(rng.integers(w)), int(rng.integers(h))), r, col, -1, cv2.LINE_AA)
    return img


def paint(spec, h: int, w: int, rng: np.random.Generator) -> np.ndarray:
    """Render a texture spec (a tuple ``(kind, kwargs)`` or a colour) at h x w."""
    if spec is None:
        spec = ("solid", {"color": (0.6, 0.6, 0.6)})
    if not isinstance(spec[0], str):
        return solid(h, w, spec, rng)
    kind, kw = spec
    fn = {"solid": solid, "stripes": stripes, "checker": checker, "label": label,
          "buttons": buttons, "display": display_face, "dots": dots}[kind]
    return fn(h, w, rng=rng, **kw)


# ----- floors and walls -------------------------------------------------------------------

FLOOR_TYPES = ("wood", "tiles", "carpet")
# what each floor is to the Kinect's IR (kinect.yaml depth/materials)
FLOOR_MATERIAL = {"wood": "varnished", "tiles": "glazed", "carpet": "matte"}


def floor_tile(kind: str, seed: int, size_px: int = 1024, room_like: bool = False) -> tuple[np.ndarray, float]:
    """A seamless (wrap-around) floor texture and its size in metres.

    wood: planks with grain and tone changes; tiles: ceramic tiles with grout and mottling;
    carpet: fibre noise with a faint woven pattern, or with ``room_like`` (the realistic
    camera's rooms) office carpet tiles as in the real Kinect frames: 50 cm squares laid with
    their pile turned, so neighbours differ in tone, with seams. Returns (rgb, metres covered).
    """
    if kind == "carpet" and room_like:
        return carpet_tiles(seed, size_px), 1.0
    rng = np.random.default_rng(seed)
    n = size_px

    def wrap_noise(scale):
        # tile 3x3 then crop the middle: noise continuous across the borders
        big = smooth_noise(3 * n, 3 * n, scale, rng)
        t = big[n:2 * n, n:2 * n]
        # blend edges so the wrap is seamless
        ramp = np.minimum(np.arange(n), np.arange(n)[::-1]).astype(np.float32)
        wgt = np.clip(ramp / (n * 0.1), 0, 1)
        rolled = np.roll(np.roll(t, n // 2, 0), n // 2, 1)
        m = np.minimum(wgt[:, None], wgt[None, :])
        return t * m + rolled * (1 - m)

    if kind == "wood":
        metres = 1.2
        plank_px = n // 10  # 12 cm planks
        base = np.array(rng.choice([[150, 105, 65], [175, 130, 85], [120, 80, 50]]), float)
        img = np.zeros((n, n, 3), np.float64)
        yy, xx = np.mgrid[0:n, 0:n]
        for k in range(10):
            rows = slice(k * plank_px, (k + 1) * plank_px if k < 9 else n)
            tone = base * rng.uniform(0.82, 1.15)
            img[rows] = tone
        grain = np.sin((yy + 6 * wrap_noise(40)) * 2 * np.pi / 7.0 + 3 * wrap_noise(120))
        img *= (1 + 0.06 * grain[..., None] + 0.08 * wrap_noise(30)[..., None])
        # plank seams (long) and butt joints (staggered)
        for k in range(10):
            y = k * plank_px
            img[y:y + 2] *= 0.55
            off = int(rng.integers(0, n))
            img[y:y + plank_px, off:off + 2] *= 0.6
    elif kind == "tiles":
        metres = 1.2
        tile_px = n // 4  # 30 cm tiles
        base = np.array(rng.choice([[205, 200, 190], [180, 170, 160], [150, 150, 155]]), float)
        img = np.ones((n, n, 3)) * base
        img *= (1 + 0.07 * wrap_noise(25)[..., None] + 0.05 * wrap_noise(90)[..., None])
        for i in range(4):
            for j in range(4):
                img[i * tile_px:(i + 1) * tile_px, j * tile_px:(j + 1) * tile_px] *= rng.uniform(0.95, 1.05)
        grout = np.array([120, 115, 110], float)
        for k in range(4):
            img[k * tile_px:k * tile_px + 4] = grout
            img[:, k * tile_px:k * tile_px + 4] = grout
    elif kind == "carpet":
        metres = 0.8
        base = np.array(rng.choice([[90, 95, 110], [120, 70, 60], [95, 110, 90]]), float)
        img = np.ones((n, n, 3)) * base
        fib = rng.standard_normal((n, n))
        img *= (1 + 0.12 * fib[..., None] + 0.1 * wrap_noise(12)[..., None]
                + 0.05 * wrap_noise(80)[..., None])
        yy, xx = np.mgrid[0:n, 0:n]
        weave = np.sin(2 * np.pi * (xx + yy) / (n / 16)) * np.sin(2 * np.pi * (xx - yy) / (n / 16))
        img *= (1 + 0.05 * weave[..., None])
    else:
        raise ValueError(f"unknown floor type '{kind}'; known: {', '.join(FLOOR_TYPES)}")
    img += rng.standard_normal((n, n, 1)) * 3
    return img.clip(0, 255).astype(np.uint8), metres


def carpet_tiles(seed: int, n: int = 1024) -> np.ndarray:
    """2 x 2 carpet tiles (the texture covers 1 m): loop-pile fibres of a few colours,
    streaks along the pile, the pile turned 90 degrees from tile to tile (a tone change), and
    dark seams."""
    rng = np.random.default_rng(seed)
    base = np.array(rng.choice([[105, 96, 80], [90, 95, 110], [110, 75, 62], [88, 100, 86]]), float)
    half = n // 2
    img = np.empty((n, n, 3))
    for i in range(2):
        for j in range(2):
            fib = rng.standard_normal((half, half, 3)) * [0.14, 0.12, 0.16] + rng.standard_normal((half, half, 1)) * 0.12
            sx, sy = (6.0, 0.8) if (i + j) % 2 else (0.8, 6.0)
            streak = cv2.GaussianBlur(rng.standard_normal((half, half)).astype(np.float32), (0, 0),
                                      sigmaX=sx, sigmaY=sy)
            tone = 1.0 + (0.08 if (i + j) % 2 else -0.06) + 0.02 * rng.standard_normal()
            img[i * half:(i + 1) * half, j * half:(j + 1) * half] = base * tone * (1 + fib + 0.4 * streak[..., None])
    img *= 1 + 0.06 * smooth_noise(n, n, 60, rng)[..., None]
    for k in (0, half):
        img[k:k + 3] *= 0.7
        img[:, k:k + 3] *= 0.7
    return img.clip(0, 255).astype(np.uint8)


def wall_texture(seed: int, width_px: int = 512, height_px: int = 256,
                 baseboard_frac: float = 0.04) -> np.ndarray:
    """Painted wall with a darker baseboard at the bottom (row 0 is the top of the wall)."""
    rng = np.random.default_rng(seed)
    paint_c = np.array(rng.choice([[225, 222, 210], [210, 220, 225], [230, 215, 200]]), float)
    img = np.ones((height_px, width_px, 3)) * paint_c
    img *= (1 + 0.03 * smooth_noise(height_px, width_px, 40, rng)[..., None])
    bb = max(2, int(height_px * baseboard_frac))
    img[-bb:] = np.array([110, 90, 75]) * (1 + 0.03 * rng.standard_normal((bb, width_px, 1)))
    return img.clip(0, 255).astype(np.uint8)
