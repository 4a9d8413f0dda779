"""The library of small objects (1-12 cm) the robot searches for, modelled on the papers' objects.

Each class is a few primitives with procedurally printed textures (labels, stripes, buttons),
its real size, its symmetry and its look-alike group. Look-alike groups hold classes that share
colour and size, so they are confused from far (GMM on colour/shape) and told apart when near
(texture, 3-D shape): e.g. the red shampoo bottle, the red cookie pack and the red soda can.

Object frame: origin on the floor under the object's centre, z up, x towards the *front*
(the labelled, wide face of slim/wide objects).

symmetry: 'none' (every yaw looks different), 'mirror' (yaw and yaw+180 deg look alike),
'four_fold' (90 deg), 'rotational' (any yaw about z), 'spherical' (any orientation).
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import meshes, textures
from .meshes import Part

SYMMETRIES = ("none", "mirror", "four_fold", "rotational", "spherical")


class UnknownObjectClass(ValueError):
    """An object class name that is not in LIBRARY (the message lists the known ones)."""

    def __init__(self, name: str, where: str = ""):
        self.name = name
        known = ", ".join(sorted(LIBRARY))
        at = f" in {where}" if where else ""
        super().__init__(f"unknown object class '{name}'{at}; known classes: {known}")


@dataclass(frozen=True)
class ObjectClass:
    name: str
    description: str
    parts: tuple
    symmetry: str
    group: str            # look-alike group: same colour and size class, different shape/texture
    color: str            # dominant colour name, what a far view sees
    slim_wide: bool = False  # asymmetric: a slim side and a wide body (viewpoint-dependent)
    material: str = "matte"  # to the Kinect's IR: matte, glossy or metal (kinect.yaml depth/materials)
    drawn_as: str = ""       # an enrolled object drawn as this library class (same mesh and print)

    @property
    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        lo = np.min([p.bounds()[0] for p in self.parts], axis=0)
        hi = np.max([p.bounds()[1] for p in self.parts], axis=0)
        return lo, hi

    @property
    def size(self) -> tuple[float, float, float]:
        """Bounding box (x depth, y width, z height) in metres."""
        lo, hi = self.bounds
        return tuple(float(v) for v in hi - lo)

    @property
    def footprint_radius(self) -> float:
        lo, hi = self.bounds
        return float(np.hypot(max(abs(lo[0]), abs(hi[0])), max(abs(lo[1]), abs(hi[1]))))

    def look_alikes(self) -> list[str]:
        return sorted(n for n, c in LIBRARY.items() if c.group == self.group and n != self.name)

    def to_dict(self) -> dict:
        return {"name": self.name, "description": self.description, "size": list(self.size),
                "symmetry": self.symmetry, "group": self.group, "color": self.color,
                "slim_wide": self.slim_wide}

    def assets(self) -> tuple[Path, Path]:
        """(OBJ mesh, PNG atlas) in the cache, generated on first use."""
        key = textures.stable_seed(repr(self.parts), textures.CACHE_VERSION)
        d = textures.cache_dir() / "objects"
        base = self.drawn_as or self.name
        obj = d / f"{base}_{key:08x}.obj"
        png = d / f"{base}_{key:08x}.png"
        if not (obj.exists() and png.exists()):
            text, atlas = meshes.build_mesh(self.parts, seed=textures.stable_seed(base))
            d.mkdir(parents=True, exist_ok=True)
            textures.write_png(png, atlas)
            tmp = obj.with_suffix(".tmp")
            tmp.write_text(text)
            tmp.replace(obj)
        return obj, png


# ----- texture shorthands -------------------------------------------------------------------
RED = (0.80, 0.08, 0.08)
DARK_RED = (0.60, 0.05, 0.05)
BLUE = (0.10, 0.25, 0.75)
YELLOW = (0.95, 0.80, 0.10)
WHITE = (0.93, 0.93, 0.90)
BLACK = (0.08, 0.08, 0.09)
GREEN = (0.15, 0.60, 0.25)
SILVER = (0.75, 0.75, 0.78)


def _lbl(bg, band, text, ink=(0.08, 0.08, 0.08), logo=None):
    return ("label", {"bg": bg, "band": band, "text": text, "ink": ink, "logo": logo})


def _solid(c):
    return ("solid", {"color": c})


def _stripes(colors, width=8, vertical=False):
    return ("stripes", {"colors": colors, "width": width, "vertical": vertical})


def _box(sx, sy, sz, x=0.0, y=0.0, z=None, **tex):
    faces = {k.replace("px", "+x").replace("nx", "-x").replace("py", "+y").replace("ny", "-y")
             .replace("pz", "+z").replace("nz", "-z").replace("all", "*"): v for k, v in tex.items()}
    return Part("box", (sx, sy, sz), (x, y, sz / 2 if z is None else z), tex=faces)


def _cyl(r, length, x=0.0, y=0.0, z=None, axis="z", side=None, cap=None, along=False):
    if z is None:
        z = length / 2 if axis == "z" else r
    return Part("cylinder", (r, length), (x, y, z), axis=axis, tex={"side": side, "cap": cap},
                text_along_axis=along)


def _sph(r, x=0.0, y=0.0, z=None, tex=None):
    return Part("sphere", (r,), (x, y, r if z is None else z), tex={"surface": tex})


def _library() -> dict[str, ObjectClass]:
    L = [
        # --- red: look alike from far (red, ~9 x 12 cm upright) ------------------------------
        ObjectClass("shampoo_bottle", "red shampoo bottle, flat oval body, white cap, front label",
                    (_box(0.035, 0.05, 0.10, px=_lbl(RED, WHITE, "SHAMPOO", logo=BLUE),
                          nx=_lbl(RED, (0.9, 0.8, 0.8), "ingredients"), all=_solid(RED)),
                     _cyl(0.0175, 0.10, y=0.025, side=_solid(RED), cap=_solid(RED)),
                     _cyl(0.0175, 0.10, y=-0.025, side=_solid(RED), cap=_solid(RED)),
                     _cyl(0.012, 0.02, z=0.11, side=_solid(WHITE), cap=_solid(WHITE))),
                    "none", "red", "red", slim_wide=True),
        ObjectClass("cookie_pack", "red cookie pack standing, yellow band, printed cookies",
                    (_box(0.04, 0.09, 0.12,
                          px=_lbl(RED, YELLOW, "COOKIES", ink=DARK_RED, logo=(0.5, 0.3, 0.1)),
                          nx=("dots", {"bg": RED, "colors": [(0.6, 0.4, 0.2), (0.4, 0.25, 0.1)],
                                       "n": 14}),
                          all=_stripes([RED, DARK_RED], 6)),),
                    "none", "red", "red", slim_wide=True),
        ObjectClass("soda_can", "red soda can", (_cyl(0.033, 0.115, side=_lbl(RED, WHITE, "COLA"),
                                                      cap=_solid(SILVER)),),
                    "rotational", "red", "red", material="metal"),
        ObjectClass("toy_car", "red toy car with black wheels",
                    (_box(0.05, 0.11, 0.025, z=0.025, all=_solid(RED),
                          pz=_stripes([RED, WHITE], 10, vertical=True)),
                     _box(0.04, 0.05, 0.02, z=0.0475, all=_stripes([(0.3, 0.5, 0.8), RED], 5)),
                     *[_cyl(0.012, 0.01, x=sx * 0.03, y=sy * 0.035, z=0.012, axis="x",
                            side=_solid(BLACK), cap=_solid(SILVER))
                       for sx in (-1, 1) for sy in (-1, 1)]),
                    "none", "red", "red"),
        # --- blue: the tool box / tool pack group ---------------------------------------------
        ObjectClass("tool_box", "blue tool box with black handle",
                    (_box(0.06, 0.12, 0.05, px=_stripes([BLUE, (0.05, 0.15, 0.5)], 12),
                          nx=_stripes([BLUE, (0.05, 0.15, 0.5)], 12), all=_solid(BLUE),
                          pz=_lbl(BLUE, SILVER, "TOOLS")),
                     _box(0.012, 0.07, 0.008, z=0.066, all=_solid(BLACK)),
                     _box(0.012, 0.008, 0.016, y=0.031, z=0.058, all=_solid(BLACK)),
                     _box(0.012, 0.008, 0.016, y=-0.031, z=0.058, all=_solid(BLACK))),
                    "mirror", "blue", "blue"),
        ObjectClass("tool_pack", "blue blister pack of tools, standing",
                    (_box(0.02, 0.09, 0.12, px=_lbl(BLUE, WHITE, "TOOL SET", logo=RED),
                          nx=_lbl(BLUE, (0.8, 0.8, 0.9), "contents"), all=_solid(BLUE)),),
                    "none", "blue", "blue", slim_wide=True),
        ObjectClass("pencil_case", "blue zip pencil case lying down",
                    (_cyl(0.028, 0.12, axis="y", side=_stripes([BLUE, BLUE, BLUE, SILVER], 6),
                          cap=_solid(BLUE), along=True),),
                    "mirror", "blue", "blue", slim_wide=True),
        # --- yellow -------------------------------------------------------------------------
        ObjectClass("multimeter", "yellow multimeter standing, LCD and dial on the front",
                    (_box(0.035, 0.075, 0.12, px=("display", {"body": YELLOW}),
                          nx=_solid((0.2, 0.2, 0.2)), all=_solid(YELLOW)),),
                    "none", "yellow", "yellow", slim_wide=True),
        ObjectClass("sponge", "yellow kitchen sponge with green scrub side",
                    (_box(0.09, 0.06, 0.025, all=("dots", {"bg": YELLOW, "colors": [(0.85, 0.7, 0.1)],
                                                          "n": 40})),
                     _box(0.09, 0.06, 0.01, z=0.03, all=_solid(GREEN))),
                    "mirror", "yellow", "yellow"),
        ObjectClass("tennis_ball", "yellow-green tennis ball",
                    (_sph(0.033, tex=_stripes([(0.8, 0.9, 0.2), (0.8, 0.9, 0.2), WHITE,
                                               (0.8, 0.9, 0.2)], 6, vertical=True)),),
                    "spherical", "yellow", "yellow"),
        ObjectClass("rubber_duck", "yellow rubber duck",
                    (_sph(0.035, tex=_solid(YELLOW)), _sph(0.02, x=0.02, z=0.075, tex=_solid(YELLOW)),
                     _box(0.02, 0.015, 0.008, x=0.045, z=0.073, all=_solid((1.0, 0.5, 0.0)))),
                    "none", "yellow", "yellow"),
        # --- slim and dark --------------------------------------------------------------------
        ObjectClass("marker_pen", "black marker pen lying down, blue cap",
                    (_cyl(0.009, 0.085, y=-0.0175, axis="y", side=_lbl(BLACK, WHITE, "MARKER"),
                          cap=_solid(BLACK), along=True),
                     _cyl(0.0095, 0.035, y=0.0425, axis="y", side=_solid(BLUE), cap=_solid(BLUE))),
                    "none", "dark", "black", slim_wide=True),
        ObjectClass("remote_control", "black TV remote lying flat",
                    (_box(0.045, 0.12, 0.02, pz=("buttons", {"body": BLACK, "rows": 6, "cols": 3,
                                                            "button_colors": [(0.5, 0.5, 0.5), RED,
                                                                              (0.3, 0.3, 0.3)]}),
                          all=_solid(BLACK)),),
                    "none", "dark", "black"),
        ObjectClass("phone", "black smartphone lying flat, screen up",
                    (_box(0.065, 0.12, 0.009, pz=("buttons", {"body": (0.05, 0.05, 0.12), "rows": 5,
                                                             "cols": 4, "button_colors": [
                                                                 GREEN, BLUE, RED, YELLOW]}),
                          all=_solid(BLACK)),),
                    "none", "dark", "black", material="glossy"),
        # --- small cylinders/cells ------------------------------------------------------------
        ObjectClass("battery_aa", "AA battery lying down",
                    (_cyl(0.007, 0.048, axis="y", side=_lbl(BLACK, (0.85, 0.6, 0.1), "1.5V"),
                          cap=_solid(SILVER), along=True),
                     _cyl(0.0025, 0.002, y=0.025, z=0.007, axis="y", side=_solid(SILVER),
                          cap=_solid(SILVER))),
                    "mirror", "cell", "black", slim_wide=True, material="metal"),
        ObjectClass("battery_9v", "9V battery standing",
                    (_box(0.017, 0.026, 0.045, px=_lbl(BLACK, (0.85, 0.6, 0.1), "9V"),
                          all=_solid(BLACK)),
                     _cyl(0.004, 0.004, y=0.006, z=0.047, side=_solid(SILVER), cap=_solid(SILVER)),
                     _cyl(0.004, 0.004, y=-0.006, z=0.047, side=_solid(SILVER), cap=_solid(SILVER))),
                    "none", "cell", "black", material="metal"),
        # --- white round ----------------------------------------------------------------------
        ObjectClass("cup", "white paper cup with a blue stripe",
                    (_cyl(0.04, 0.095, side=_stripes([WHITE] * 5 + [BLUE], 12), cap=_solid(WHITE)),),
                    "rotational", "white", "white"),
        ObjectClass("mug", "white mug with a handle and a print",
                    (_cyl(0.04, 0.09, side=_lbl(WHITE, WHITE, "I <3 ROBOTS", ink=RED),
                          cap=_solid((0.3, 0.2, 0.1))),
                     _box(0.025, 0.01, 0.05, x=-0.05, z=0.045, all=_solid(WHITE))),
                    "none", "white", "white", material="glossy"),
        ObjectClass("glue_stick", "white glue stick with purple cap",
                    (_cyl(0.014, 0.07, side=_lbl(WHITE, (0.5, 0.2, 0.6), "GLUE"), cap=_solid(WHITE)),
                     _cyl(0.0145, 0.025, z=0.0825, side=_solid((0.5, 0.2, 0.6)),
                          cap=_solid((0.5, 0.2, 0.6)))),
                    "rotational", "white", "white"),
        # --- green ----------------------------------------------------------------------------
        ObjectClass("soap_bar", "green soap bar in a printed wrapper",
                    (_box(0.09, 0.055, 0.03, pz=_lbl(GREEN, WHITE, "SOAP"), all=_solid(GREEN)),),
                    "mirror", "green", "green"),
        ObjectClass("juice_box", "green juice box standing, straw on top",
                    (_box(0.04, 0.06, 0.095, px=_lbl(GREEN, YELLOW, "JUICE", logo=(1.0, 0.5, 0.0)),
                          all=_stripes([GREEN, (0.1, 0.45, 0.2)], 10)),
                     _cyl(0.003, 0.025, y=0.015, z=0.1075, side=_solid(WHITE), cap=_solid(WHITE))),
                    "none", "green", "green"),
        # --- cubes ----------------------------------------------------------------------------
        ObjectClass("toy_cube", "puzzle cube with coloured squares",
                    (_box(0.057, 0.057, 0.057, all=("checker", {"colors": [RED, GREEN, BLUE, YELLOW,
                                                                           WHITE, (1.0, 0.5, 0.0)],
                                                                "n": 3})),),
                    "four_fold", "cube", "multi"),
        ObjectClass("dice", "big white foam dice with black pips",
                    (_box(0.05, 0.05, 0.05, all=("dots", {"bg": WHITE, "colors": [BLACK], "n": 5})),),
                    "four_fold", "cube", "white"),
    ]
    return {c.name: c for c in L}


LIBRARY: dict[str, ObjectClass] = _library()


def get_class(name: str, where: str = "") -> ObjectClass:
    """The class called ``name``; an object enrolled in the catalogue from a simulated capture
    is drawn as the library class it was captured from (``sim_class``), under its own name;
    UnknownObjectClass (naming it and the known ones) otherwise."""
    try:
        return LIBRARY[name]
    except (KeyError, TypeError):
        pass
    enrolled = _enrolled_class(name)
    if enrolled is None:
        raise UnknownObjectClass(str(name), where) from None
    return enrolled


def _enrolled_class(name) -> ObjectClass | None:
    from dataclasses import replace

    from sos_py.catalogue import CatalogueError
    from sos_py.catalogue import default as catalogue
    try:
        o = catalogue().objects.get(name)
    except (CatalogueError, RuntimeError):
        return None
    if o is None or o.source != "enrolled" or o.sim_class not in LIBRARY:
        return None
    return replace(LIBRARY[o.sim_class], name=o.name, drawn_as=o.sim_class)


def groups() -> dict[str, list[str]]:
    out: dict[str, list[str]] = {}
    for n, c in LIBRARY.items():
        out.setdefault(c.group, []).append(n)
    return out


def library_json() -> str:
    return json.dumps({n: c.to_dict() for n, c in LIBRARY.items()}, indent=1)
