"""Inputs checked before conversion (common.images), refusals counted per cause and said once
(common.health.NodeHealth), node restarts told apart (Restarts), goal queries against what the
running stages know (mission.model.stage_gaps)."""
from types import SimpleNamespace

import numpy as np
import pytest

from sos_py.common.camera import PinholeCamera
from sos_py.common.health import ERROR, OK, WARN, NodeHealth, Restarts
from sos_py.common.images import ImageError, check, depth_m, rgb8
from sos_py.mission.model import stage_gaps

CAM = PinholeCamera(640, 480, 525.0, 525.0, 319.5, 239.5)


def image(encoding="rgb8", w=640, h=480, channels=3, itemsize=1, cut=0, step=None):
    step = w * channels * itemsize if step is None else step
    data = np.arange(h * step, dtype=np.uint32).astype(np.uint8).tobytes()
    return SimpleNamespace(encoding=encoding, width=w, height=h, step=step, is_bigendian=0,
                           data=data[:len(data) - cut])


@pytest.mark.parametrize("msg, kind, cause, words", [
    # a grey camera: converted as rgb8 it gave three equal channels and the floor segmenter
    # found 2 objects instead of 6-7
    (image("mono8", channels=1), "rgb", "encoding mono8", "not a colour image"),
    # a 320 x 240 image with a 640 x 480 camera_info: "too few tracks", and far_guess cropped
    # the wrong image
    (image(w=320, h=240), "rgb", "size 320x240 (camera_info 640x480)", "camera_info says 640 x 480"),
    # data shorter than height x step: a TypeError traceback on every frame
    (image(cut=100), "rgb", "data shorter than height x step", "need 921600"),
    (image(step=100), "rgb", "step shorter than a row", "step 100"),
    (image(w=0, h=0), "rgb", "empty image", "empty"),
    (image("rgb8"), "depth", "depth encoding rgb8", "not 32FC1"),
    (image("32FC1", channels=1, itemsize=4, cut=4), "depth", "data shorter than height x step", "bytes"),
    (image("bayer_grbg8", w=639, channels=1), "rgb", "size 639x480 (camera_info 640x480)", "639 x 480"),
    (image("bayer_grbg8", channels=1, cut=1), "rgb", "data shorter than height x step", "need 307200"),
])
def test_bad_images_are_refused_before_conversion_with_a_cause(msg, kind, cause, words):
    with pytest.raises(ImageError, match=words) as e:
        check(msg, kind, CAM)
    assert e.value.cause == cause
    with pytest.raises(ImageError):
        (rgb8 if kind == "rgb" else depth_m)(msg, CAM)


def test_a_kinect_bayer_mosaic_is_demosaiced():
    # openni's rgb/image_raw on a Kinect is the GRBG mosaic: rows G R G R / B G B G
    rgb = np.zeros((480, 640, 3), np.uint8)
    rgb[..., 0], rgb[..., 1], rgb[..., 2] = 200, 100, 30
    raw = np.empty((480, 640), np.uint8)
    raw[0::2, 0::2], raw[0::2, 1::2], raw[1::2, 0::2], raw[1::2, 1::2] = 100, 200, 30, 100
    msg = SimpleNamespace(encoding="bayer_grbg8", width=640, height=480, step=640, is_bigendian=0,
                          data=raw.tobytes())
    out = rgb8(msg, CAM)
    assert out.shape == (480, 640, 3) and (out[2:-2, 2:-2] == rgb[2:-2, 2:-2]).all()
    odd = SimpleNamespace(encoding="bayer_grbg8", width=639, height=480, step=639, is_bigendian=0,
                          data=bytes(639 * 480))
    with pytest.raises(ImageError, match="even width and height"):
        rgb8(odd)


def test_good_images_convert():
    assert rgb8(image(), CAM).shape == (480, 640, 3)
    bgr = image("bgr8")
    assert (rgb8(bgr, CAM)[..., 0] == rgb8(image(), CAM)[..., 2]).all()
    z = np.full((480, 640), 1500, np.uint16)
    z[0, 0] = 0
    msg = SimpleNamespace(encoding="16UC1", width=640, height=480, step=1280, is_bigendian=0, data=z.tobytes())
    d = depth_m(msg, CAM)
    assert d[1, 1] == pytest.approx(1.5) and np.isnan(d[0, 0])
    check(image(w=320, h=240), "rgb", None)           # no camera_info: no size to check against


def test_a_cause_is_said_once_then_counted():
    t = [0.0]
    h = NodeHealth("floor_segmenter", summary_s=30.0, clock=lambda: t[0])
    first = h.bad("image", "encoding mono8", "image encoding 'mono8' is not a colour image")
    assert "mono8" in first and "once per cause" in first
    said = [h.bad("image", "encoding mono8", "x") for _ in range(299)]   # 10 s of a 30 Hz camera
    assert said == [None] * 299
    assert h.bad("depth", "depth encoding rgb8", "y") is not None        # another cause: said at once
    t[0] = 31.0
    summary = h.bad("image", "encoding mono8", "x")
    assert summary is not None and "301 more" not in summary and "image: encoding mono8 x301" in summary
    level, message, values = h.status()
    assert level == WARN and "refusing image" in message
    assert values["refused image: encoding mono8"] == "301" and values["pid"] and values["started"]
    t[0] = 60.0
    h.ok("image")
    assert h.status()[0] == OK                                           # nothing refused lately
    h.problem = "no model"
    assert h.status()[:2] == (ERROR, "no model")


def test_a_restart_is_a_new_started_value():
    r = Restarts()
    assert r.seen("floor_segmenter", "100.0", "11") is None
    assert r.seen("floor_segmenter", "100.0", "11") is None
    note = r.seen("floor_segmenter", "160.5", "42")
    assert note == "floor_segmenter restarted (pid 11 -> 42; restart 1)"
    assert r.seen("far_guess", "170.0", "43") is None
    assert r.count == {"floor_segmenter": 1}


def test_goal_queries_against_what_the_stages_know():
    known = {"far_guess": ["shampoo_bottle", "cookie_pack", "tool_pack"],
             "near_recognizer": ["cup", "mug", "shampoo_bottle", "cookie_pack", "tool_pack"]}
    assert stage_gaps(["shampoo_bottle", "tool_pack"], known) == ""
    gaps = stage_gaps(["mug", "tool_pack"], known)
    assert gaps == "far_guess does not know mug (it knows shampoo_bottle, cookie_pack, tool_pack)"
    assert "has not reported" in stage_gaps(["mug"], {"near_recognizer": None})


def health(t, **kw):
    return NodeHealth("node", clock=lambda: t[0], recent_s=10.0, rate_window_s=10.0, stale_s=5.0,
                      tf_max_age_s=1.0, **kw)


def test_rates_are_counts_over_the_window():
    t = [0.0]
    h = health(t)
    for i in range(50):                 # 10 Hz for 5 s: the window is not full, the rate is per s so far
        t[0] = 0.1 * (i + 1)
        h.ok("image")
    assert h.rate("image") == pytest.approx(10.0)
    t[0] = 10.0                          # silent since 5 s: 50 messages in a 10 s window
    assert h.rate("image") == pytest.approx(5.0)
    t[0] = 15.2                          # all of them older than the window
    assert h.rate("image") == 0.0
    assert h.values()["rate image (Hz)"] == "0.00" and h.values()["accepted image"] == "50"


def feed(h, t, topic, hz, until):
    while t[0] + 1.0 / hz <= until + 1e-9:
        t[0] += 1.0 / hz
        h.ok(topic)


# Each rule of NodeHealth.decide as a case: facts, then the level and words of its reason.
@pytest.mark.parametrize("facts, level, words", [
    (lambda h, t: feed(h, t, "image", 10, 12), OK, "120 message(s) accepted"),
    # a required input that never came, and one that stopped
    (lambda h, t: (h.expect("image"), t.__setitem__(0, 6.0)), WARN, "no image yet"),
    (lambda h, t: (h.expect("image"), feed(h, t, "image", 10, 3), t.__setitem__(0, 9.0)), WARN, "no image for 6 s"),
    (lambda h, t: (h.expect("image"), t.__setitem__(0, 4.0)), OK, ""),          # within stale_s of the start
    # slower than its minimum, judged once a window has passed
    (lambda h, t: (h.expect("image", 5.0), feed(h, t, "image", 2, 12)), WARN, "image at 2.00 Hz (< 5 Hz)"),
    (lambda h, t: (h.expect("image", 5.0), feed(h, t, "image", 2, 8)), OK, ""),
    (lambda h, t: (h.expect("image", 5.0), feed(h, t, "image", 10, 12)), OK, ""),
    # tf: too old, failed lately, failed long ago
    (lambda h, t: h.tf_seen("odom", "base", 2.5), WARN, "tf odom -> base 2.50 s old"),
    (lambda h, t: h.tf_seen("odom", "base", 0.2), OK, ""),
    (lambda h, t: h.tf_failed("odom", "base", "no frame base"), WARN, "no tf odom -> base: no frame base"),
    (lambda h, t: (h.tf_failed("odom", "base", "x"), t.__setitem__(0, 11.0), h.tf_seen("odom", "base", 0.1)),
     OK, ""),
    # an error is WARN while recent; a standing problem is ERROR over everything
    (lambda h, t: h.error("plan failed"), WARN, "plan failed"),
    (lambda h, t: (h.error("plan failed"), t.__setitem__(0, 10.5)), OK, ""),
    (lambda h, t: (h.tf_seen("odom", "base", 9.0), setattr(h, "problem", "no model")), ERROR, "no model"),
    (lambda h, t: (h.bad("image", "encoding mono8", "grey"), h.tf_seen("o", "b", 9.0)), WARN, "refusing image: grey"),
])
def test_level_rules(facts, level, words):
    t = [0.0]
    h = health(t)
    facts(h, t)
    got, why, _ = h.status()
    assert (got, words in why) == (level, True), why


def test_values_name_the_model_the_tf_age_and_the_last_error():
    t = [0.0]
    h = health(t, host="robot-pc", pid=7)
    h.model_loaded("far model (hsv)", "/models/far.npz")
    h.tf_seen("odom", "base_footprint", 0.04)
    h.tf_failed("map", "odom", "no frame map")
    t[0] = 3.0
    v = h.values()
    assert v["model"] == "far model (hsv)" and v["model path"] == "/models/far.npz"
    assert v["tf odom -> base_footprint age (s)"] == "0.040" and v["tf map -> odom age (s)"] == "failed"
    assert v["last error"] == "tf map -> odom: no frame map" and v["last error age (s)"] == "3.0"
    assert (v["host"], v["pid"]) == ("robot-pc", "7")
