"""Primitive parts (boxes, cylinders, spheres) merged into one textured OBJ mesh per object.

Every face of every part gets its own cell of one texture atlas, so an object is a single
PyBullet body with a single texture (cheap to render) while its label, print and plain sides
stay where they belong on the real object.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np

from . import textures

PX_PER_M = 2500.0  # texture resolution on the object (0.4 mm/px), capped per cell
BOX_FACES = ("+x", "-x", "+y", "-y", "+z", "-z")
_AXES = {"x": np.array([1.0, 0, 0]), "y": np.array([0, 1.0, 0]), "z": np.array([0, 0, 1.0])}


@dataclass(frozen=True)
class Part:
    """One primitive of an object, in the object frame (x = front, z up, origin on the floor).

    shape: 'box' (size = sx, sy, sz), 'cylinder' (size = radius, length; along ``axis``) or
    'sphere' (size = radius,). ``tex`` maps a face to a texture spec (see textures.paint):
    box faces '+x' '-x' '+y' '-y' '+z' '-z', cylinder 'side' and 'cap', sphere 'surface'; key '*'
    is the default. ``text_along_axis`` prints a cylinder's side texture along its length
    (a pen lying down) instead of around it (a can standing up).
    """
    shape: str
    size: tuple
    pos: tuple = (0.0, 0.0, 0.0)
    axis: str = "z"
    tex: dict = field(default_factory=dict)
    text_along_axis: bool = False

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        c = np.asarray(self.pos, float)
        if self.shape == "box":
            h = np.asarray(self.size, float) / 2
        elif self.shape == "cylinder":
            r, length = self.size
            a = _AXES[self.axis]
            h = np.where(a > 0, length / 2, r)
        elif self.shape == "sphere":
            h = np.full(3, self.size[0])
        else:
            raise ValueError(f"unknown part shape '{self.shape}'")
        return c - h, c + h

    def spec(self, face: str):
        return self.tex.get(face, self.tex.get("*"))


class _MeshBuilder:
    def __init__(self):
        self.v: list = []
        self.vt: list = []
        self.vn: list = []
        self.f: list = []
        self.cells: list = []  # (spec, h_px, w_px, seed)

    def add_cell(self, spec, h_m: float, w_m: float, seed: int) -> int:
        h_px = int(np.clip(h_m * PX_PER_M, 8, 256))
        w_px = int(np.clip(w_m * PX_PER_M, 8, 256))
        self.cells.append((spec, h_px, w_px, seed))
        return len(self.cells) - 1

    def tri(self, verts, uvs, normals, cell):
        base_v, base_t, base_n = len(self.v), len(self.vt), len(self.vn)
        self.v.extend(verts)
        self.vt.extend((cell, u, v) for u, v in uvs)
        self.vn.extend(normals)
        self.f.append([(base_v + i + 1, base_t + i + 1, base_n + i + 1) for i in range(3)])

    def quad(self, corners, uvs, normals, cell):
        self.tri([corners[0], corners[1], corners[2]], [uvs[0], uvs[1], uvs[2]],
                 [normals[0], normals[1], normals[2]], cell)
        self.tri([corners[0], corners[2], corners[3]], [uvs[0], uvs[2], uvs[3]],
                 [normals[0], normals[2], normals[3]], cell)


def _add_box(mb: _MeshBuilder, p: Part, seed: int):
    c = np.asarray(p.pos, float)
    half = np.asarray(p.size, float) / 2
    for k, face in enumerate(BOX_FACES):
        i = "xyz".index(face[1])
        n = np.zeros(3)
        n[i] = 1.0 if face[0] == "+" else -1.0
        up = np.array([0, 0, 1.0]) if i != 2 else np.array([1.0, 0, 0])
        right = np.cross(-n, up)  # the viewer's right when facing the face from outside
        hr = abs(right @ half)
        hu = abs(up @ half)
        fc = c + n * half[i]
        cell = mb.add_cell(p.spec(face), 2 * hu, 2 * hr, seed + k)
        corners = [fc - right * hr - up * hu, fc + right * hr - up * hu,
                   fc + right * hr + up * hu, fc - right * hr + up * hu]
        mb.quad(corners, [(0, 0), (1, 0), (1, 1), (0, 1)], [n] * 4, cell)


def _frame(axis: str):
    a = _AXES[axis]
    e1 = np.array([1.0, 0, 0]) if axis == "z" else np.array([0, 0, 1.0])
    if axis == "x":
        e1 = np.array([0, 0, 1.0])
    e2 = np.cross(a, e1)
    return a, e1, e2


def _add_cylinder(mb: _MeshBuilder, p: Part, seed: int, segments: int = 20):
    r, length = p.size
    c = np.asarray(p.pos, float)
    a, e1, e2 = _frame(p.axis)
    circ = 2 * math.pi * r
    if p.text_along_axis:
        side = mb.add_cell(p.spec("side"), circ, length, seed)
    else:
        side = mb.add_cell(p.spec("side"), length, circ, seed)
    cap = mb.add_cell(p.spec("cap"), 2 * r, 2 * r, seed + 1)
    th = np.linspace(-math.pi, math.pi, segments + 1)
    for j in range(segments):
        t0, t1 = th[j], th[j + 1]
        n0 = math.cos(t0) * e1 + math.sin(t0) * e2
        n1 = math.cos(t1) * e1 + math.sin(t1) * e2
        lo, hi = c - a * length / 2, c + a * length / 2
        corners = [lo + r * n0, lo + r * n1, hi + r * n1, hi + r * n0]
        u0, u1 = (t0 + math.pi) / (2 * math.pi), (t1 + math.pi) / (2 * math.pi)
        if p.text_along_axis:
            uvs = [(0, u0), (0, u1), (1, u1), (1, u0)]
        else:
            uvs = [(u0, 0), (u1, 0), (u1, 1), (u0, 1)]
        mb.quad(corners, uvs, [n0, n1, n1, n0], side)
        for sgn in (1, -1):
            cc = c + sgn * a * length / 2
            pa, pb = cc + r * n0, cc + r * n1
            uv = [(0.5, 0.5), (0.5 + 0.5 * math.cos(t0), 0.5 + 0.5 * math.sin(t0)),
                  (0.5 + 0.5 * math.cos(t1), 0.5 + 0.5 * math.sin(t1))]
            nn = sgn * a
            if sgn > 0:
                mb.tri([cc, pa, pb], uv, [nn] * 3, cap)
            else:
                mb.tri([cc, pb, pa], [uv[0], uv[2], uv[1]], [nn] * 3, cap)


def _add_sphere(mb: _MeshBuilder, p: Part, seed: int, n_lat: int = 10, n_lon: int = 16):
    r = p.size[0]
    c = np.asarray(p.pos, float)
    cell = mb.add_cell(p.spec("surface"), math.pi * r, 2 * math.pi * r, seed)

    def pt(i, j):
        phi = math.pi * i / n_lat - math.pi / 2
        th = 2 * math.pi * j / n_lon - math.pi
        n = np.array([math.cos(phi) * math.cos(th), math.cos(phi) * math.sin(th), math.sin(phi)])
        return c + r * n, n, (j / n_lon, i / n_lat)

    for i in range(n_lat):
        for j in range(n_lon):
            q = [pt(i, j), pt(i, j + 1), pt(i + 1, j + 1), pt(i + 1, j)]
            mb.quad([x[0] for x in q], [x[2] for x in q], [x[1] for x in q], cell)


def build_mesh(parts, seed: int, atlas_px: int = 512):
    """Merge parts into (obj_text, atlas_rgb). UVs point into the atlas cell of each face."""
    mb = _MeshBuilder()
    for k, p in enumerate(parts):
        {"box": _add_box, "cylinder": _add_cylinder, "sphere": _add_sphere}[p.shape](
            mb, p, seed + 97 * k)
    n = len(mb.cells)
    g = int(math.ceil(math.sqrt(n)))
    cell_px = atlas_px // g
    atlas = np.zeros((g * cell_px, g * cell_px, 3), np.uint8)
    pad = 1.5 / (g * cell_px)  # keep samples inside the cell (no bleeding from neighbours)
    for idx, (spec, h_px, w_px, s) in enumerate(mb.cells):
        img = textures.paint(spec, h_px, w_px, np.random.default_rng(s))
        img = cv2.resize(img, (cell_px, cell_px), interpolation=cv2.INTER_AREA)
        r, cidx = divmod(idx, g)
        atlas[r * cell_px:(r + 1) * cell_px, cidx * cell_px:(cidx + 1) * cell_px] = img
    lines = ["# generated by sos_py.sim.meshes"]
    lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in mb.v]
    for cell, u, v in mb.vt:
        r, cidx = divmod(cell, g)
        uu = (cidx + pad * g + u * (1 - 2 * pad * g)) / g
        vv = 1.0 - (r + pad * g + (1 - v) * (1 - 2 * pad * g)) / g  # OBJ v = 0 at the image bottom
        lines.append(f"vt {uu:.6f} {vv:.6f}")
    for n in mb.vn:
        n = np.asarray(n, float)
        n = n / (np.linalg.norm(n) + 1e-12)
        lines.append(f"vn {n[0]:.5f} {n[1]:.5f} {n[2]:.5f}")
    for tri in mb.f:
        lines.append("f " + " ".join(f"{a}/{b}/{c}" for a, b, c in tri))
    return "\n".join(lines) + "\n", atlas
