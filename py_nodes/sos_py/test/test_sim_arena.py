"""Object library and arena generator: sizes, groups, symmetry, placement rules, world files."""
import json
import math
import os
from pathlib import Path

import numpy as np
import pytest

os.environ.setdefault("SOS_ROOT", str(Path(__file__).resolve().parents[3]))

from sos_py.sim import textures  # noqa: E402
from sos_py.sim.arena import Arena, generate_arena, parse_objects  # noqa: E402
from sos_py.sim.objects import LIBRARY, SYMMETRIES, UnknownObjectClass, get_class, groups  # noqa: E402


def test_library_is_big_and_small():
    assert len(LIBRARY) >= 15
    for name, c in LIBRARY.items():
        assert c.name == name
        assert 0.01 <= max(c.size) <= 0.125, (name, c.size)
        assert min(c.size) >= 0.005, (name, c.size)
        assert c.symmetry in SYMMETRIES
        lo, _ = c.bounds
        assert lo[2] == pytest.approx(0.0, abs=1e-9), f"{name} must stand on the floor"


def test_library_has_the_kinds_the_papers_need():
    syms = {c.symmetry for c in LIBRARY.values()}
    assert "none" in syms and ({"rotational", "spherical"} & syms)
    slim = [c for c in LIBRARY.values() if c.slim_wide]
    assert len(slim) >= 3
    for c in slim:  # slim side and wide body: clearly different widths
        sx, sy, _ = c.size
        assert max(sx, sy) > 1.8 * min(sx, sy), c.name
    for name in ("shampoo_bottle", "cookie_pack", "tool_box", "multimeter", "marker_pen",
                 "battery_aa", "cup", "soap_bar", "remote_control"):
        assert name in LIBRARY
    # the papers' red look-alikes
    assert LIBRARY["shampoo_bottle"].group == LIBRARY["cookie_pack"].group
    assert LIBRARY["shampoo_bottle"].parts != LIBRARY["cookie_pack"].parts
    for g, members in groups().items():
        assert len(members) >= 2, f"look-alike group {g} has one member"


def test_unknown_class_names_itself_and_known():
    with pytest.raises(UnknownObjectClass) as e:
        get_class("flux_capacitor", "world file x.json")
    msg = str(e.value)
    assert "flux_capacitor" in msg and "x.json" in msg and "shampoo_bottle" in msg


def test_assets_are_generated(tmp_path, monkeypatch):
    monkeypatch.setenv("SOS_SIM_CACHE", str(tmp_path))
    obj, png = LIBRARY["cookie_pack"].assets()
    assert obj.exists() and png.exists() and str(tmp_path) in str(obj)
    text = obj.read_text()
    assert text.count("\nf ") >= 12 and "vt " in text
    uv = np.array([[float(t) for t in line.split()[1:]] for line in text.splitlines()
                   if line.startswith("vt ")])
    assert uv.min() >= 0 and uv.max() <= 1


def test_generate_arena_rules():
    a = generate_arena(7, n_objects=20)
    assert len(a.objects) == 20
    names = [o.class_name for o in a.objects]
    for q in a.queries:
        assert names.count(q) == 1
        alikes = set(LIBRARY[q].look_alikes())
        distractors = [o for o in a.objects if o.class_name in alikes]
        assert len(distractors) >= 2
    x0, y0, x1, y1 = a.bounds
    assert (x1 - x0, y1 - y0) == pytest.approx((12.0, 7.0))
    for i, o in enumerate(a.objects):
        assert x0 < o.x < x1 and y0 < o.y < y1
        for p in a.objects[i + 1:]:
            assert math.hypot(o.x - p.x, o.y - p.y) >= 0.4
        for f in a.furniture:
            ob = f.obstacle()
            c, s = math.cos(ob.yaw), math.sin(ob.yaw)
            lx = c * (o.x - ob.x) + s * (o.y - ob.y)
            ly = -s * (o.x - ob.x) + c * (o.y - ob.y)
            assert not (abs(lx) < ob.half_x and abs(ly) < ob.half_y), "object inside furniture"
    # the robot starts at the world origin, inside the room, clear of everything
    assert a.robot_start == (0.0, 0.0, 0.0)
    assert min(math.hypot(o.x, o.y) for o in a.objects) >= 1.0
    # yaw is random
    assert np.std([o.yaw for o in a.objects]) > 0.5


def test_generate_arena_is_deterministic_and_seeded():
    assert generate_arena(3).to_json() == generate_arena(3).to_json()
    assert generate_arena(3).to_json() != generate_arena(4).to_json()


def test_arena_json_round_trip(tmp_path):
    a = generate_arena(11, n_objects=12, queries=("multimeter", "tool_box"), furniture=True)
    b = Arena.from_json(a.to_json())
    assert b == a
    path = a.save(tmp_path / "w.json")
    assert Arena.load(path) == a


def test_world_file_errors(tmp_path):
    a = generate_arena(1, n_objects=9)
    d = json.loads(a.to_json())
    d["objects"][0]["class_name"] = "banana_phone"
    p = tmp_path / "bad.json"
    p.write_text(json.dumps(d))
    with pytest.raises(ValueError, match="banana_phone.*known classes"):
        Arena.load(p)
    with pytest.raises(ValueError, match="not valid JSON"):
        Arena.from_json("{nope")
    with pytest.raises(ValueError, match="cannot read"):
        Arena.load(tmp_path / "missing.json")
    with pytest.raises(ValueError, match="too few"):
        generate_arena(0, n_objects=5)
    with pytest.raises(UnknownObjectClass):
        generate_arena(0, queries=("nothing",))


@pytest.mark.parametrize("kind", textures.FLOOR_TYPES)
def test_floor_textures_are_seamless_and_not_checkerboards(kind):
    img, metres = textures.floor_tile(kind, 5, size_px=256)
    f = img.astype(float)
    # the wrap-around seam is no stronger than the texture's own edges (grout, plank joints)
    inner = np.abs(f[:, 1:] - f[:, :-1]).mean(axis=(0, 2)).max()
    seam = np.abs(f[:, 0] - f[:, -1]).mean()
    assert seam <= 1.05 * inner
    inner_r = np.abs(f[1:] - f[:-1]).mean(axis=(1, 2)).max()
    assert np.abs(f[0] - f[-1]).mean() <= 1.05 * inner_r
    # a checkerboard has two colours; a real floor has many
    grey = img.astype(int).sum(axis=2)
    assert len(np.unique(grey // 3)) > 40
    assert 0.3 < metres < 3.0


def test_parse_objects():
    assert parse_objects("dice 2 0; soda_can 6.0 0.8 0.3\n") == [("dice", 2.0, 0.0, 0.0),
                                                                ("soda_can", 6.0, 0.8, 0.3)]
    assert parse_objects("") == []
    with pytest.raises(ValueError, match="'dice 2'"):
        parse_objects("dice 2")
    with pytest.raises(ValueError, match="not finite"):
        parse_objects("dice nan 0")
    with pytest.raises(UnknownObjectClass, match="ghost.*~objects"):
        parse_objects("ghost 1 1", "~objects")
    a, oid = generate_arena(2, n_objects=0, queries=()).with_object("cup", 1.0, 0.5)
    assert a.object_by_id(oid).class_name == "cup"
