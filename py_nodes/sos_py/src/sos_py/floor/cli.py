"""``./sos segment FRAME1 FRAME2``: find objects on the floor in FRAME2 and write them as JSON.

Without --height/--tilt the floor homography comes from the tracks alone (a hand-held camera of
unknown height) and ground positions are null; with them it is fitted as a planar motion of a
camera at that height and tilt, and every object gets a position on the floor (metres, x forward
and y left of the point on the floor below the camera).

The frames are raw camera images: with --camera-info (a camera_info YAML: camera_calibration's
file or a ``rostopic echo`` of the topic) or --D they are rectified first, as image_proc does,
and the boxes are in the rectified image.
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import cv2
import numpy as np

from sos_py.common.camera import PinholeCamera, optical_from_base

from .params import FloorParams
from .segmenter import FloorSegmenter, check_frames


def read_image(path: str) -> np.ndarray | None:
    """RGB uint8 (or a 2-D grey array, which the segmenter reports), None when unreadable."""
    img = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if img is None:
        return None
    if img.dtype == np.uint16:
        img = (img / 257).astype(np.uint8)
    if img.ndim == 3 and img.shape[2] == 4:
        img = img[:, :, :3]
    if img.ndim == 3 and img.shape[2] == 1:
        img = img[:, :, 0]
    if img.ndim == 3:
        img = np.ascontiguousarray(img[:, :, ::-1])
    return img


def parse_camera(text: str) -> tuple[float, float, float, float]:
    try:
        vals = [float(v) for v in text.split(",")]
    except ValueError:
        vals = []
    if len(vals) != 4 or vals[0] <= 0 or vals[1] <= 0:
        raise argparse.ArgumentTypeError(f"--camera wants fx,fy,cx,cy (pixels), got '{text}'")
    return tuple(vals)


def parse_distortion(text: str) -> tuple[float, ...]:
    try:
        vals = tuple(float(v) for v in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"--D wants comma-separated numbers (k1,k2,p1,p2,k3), "
                                         f"got '{text}'") from None
    return vals


def _matrix(v, name: str, n: int) -> np.ndarray:
    """camera_info's K/P as {rows, cols, data} (calibration file) or a flat list (topic echo)."""
    data = v.get("data") if isinstance(v, dict) else v
    a = np.asarray(data, float).ravel() if data is not None else np.zeros(0)
    if a.size != n:
        raise ValueError(f"camera_info {name} has {a.size} values, {n} expected")
    return a


def read_camera_info(path: str) -> dict:
    """K (PinholeCamera), D, distortion_model and P of a camera_info YAML file, in either of
    ROS's forms (camera_calibration_parsers: image_width, camera_matrix, distortion_coefficients,
    projection_matrix; rostopic echo: width, K, D, P). ValueError names what is wrong."""
    from sos_py.common.config import read_yaml

    y = read_yaml(Path(path), "camera_info")
    w, h = y.get("image_width", y.get("width")), y.get("image_height", y.get("height"))
    K = y.get("camera_matrix", y.get("K"))
    if w is None or h is None or K is None:
        raise ValueError(f"{path}: camera_info needs the image size and the camera matrix K")
    K = _matrix(K, "K", 9)
    D = y.get("distortion_coefficients", y.get("D")) or []
    D = D.get("data", []) if isinstance(D, dict) else D
    P = y.get("projection_matrix", y.get("P"))
    P = _matrix(P, "P", 12).reshape(3, 4) if P else None
    return {"camera": PinholeCamera(int(w), int(h), K[0], K[4], K[2], K[5]),
            "D": tuple(float(v) for v in D), "model": y.get("distortion_model") or None, "P": P}


def to_json(res) -> dict:
    objs = []
    for o in res.objects:
        xy = None if o.ground_xy is None else [round(float(o.ground_xy[0]), 3),
                                               round(float(o.ground_xy[1]), 3)]
        objs.append({"bbox": [int(v) for v in o.bbox], "area_px": int(o.area_px), "ground_xy": xy})
    return {"objects": objs, "ms": round(float(res.ms), 1)}


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="sos segment", description=__doc__.split("\n")[0],
                                 epilog="bbox is [x0, y0, x1, y1] in pixels, x1 and y1 exclusive.")
    ap.add_argument("frame1", help="earlier RGB image")
    ap.add_argument("frame2", help="later RGB image (objects are reported in this one)")
    ap.add_argument("--camera", type=parse_camera, default=None, metavar="FX,FY,CX,CY",
                    help="intrinsics in pixels (default: the Kinect's 525,525,319.5,239.5)")
    ap.add_argument("--camera-info", default=None, metavar="YAML",
                    help="camera_info of the frames (K, D, P): the frames are rectified with it")
    ap.add_argument("--D", type=parse_distortion, default=None, metavar="K1,K2,P1,P2,K3",
                    help="lens distortion of the frames (plumb_bob, or 8 rational_polynomial values)")
    ap.add_argument("--height", type=float, default=None, help="camera height above the floor, m")
    ap.add_argument("--tilt", type=float, default=None, help="camera pitch below horizontal, degrees")
    ap.add_argument("--params", default=None, help="floor.yaml to use instead of the package's")
    ap.add_argument("--json", required=True, help="output JSON path")
    ap.add_argument("--overlay", default=None, help="also write an overlay PNG")
    a = ap.parse_args(argv)
    if (a.height is None) != (a.tilt is None):
        print("sos segment: give both --height and --tilt, or neither", file=sys.stderr)
        return 2
    if a.height is not None and not (0.05 <= a.height <= 5.0 and -30.0 <= a.tilt <= 80.0):
        print(f"sos segment: --height {a.height} m / --tilt {a.tilt} deg out of range "
              "(0.05..5 m, -30..80 deg)", file=sys.stderr)
        return 2
    imgs = []
    for path in (a.frame1, a.frame2):
        img = read_image(path)
        if img is None:
            print(f"sos segment: cannot read image '{path}'", file=sys.stderr)
            return 2
        imgs.append(img)
    bad = check_frames(*imgs)      # frames that cannot be segmented are an error, not "no objects"
    if bad:
        print(f"sos segment: {a.frame1}, {a.frame2}: {bad}", file=sys.stderr)
        return 2
    try:
        params = FloorParams.load(a.params)
    except ValueError as e:
        print(f"sos segment: {e}", file=sys.stderr)
        return 2
    h, w = imgs[1].shape[:2]
    info = {"camera": PinholeCamera(), "D": None, "model": None, "P": None}   # the Kinect, pinhole
    if a.camera_info:
        try:
            info = read_camera_info(a.camera_info)
        except (OSError, ValueError, TypeError) as e:
            print(f"sos segment: {e}", file=sys.stderr)
            return 2
    if a.camera:
        info["camera"] = PinholeCamera(w, h, *a.camera)
    if a.D is not None:
        info["D"], info["model"] = a.D, None
    T_bo = optical_from_base(a.height, a.tilt) if a.height is not None else None
    cv2.setNumThreads(1)
    # the camera is rescaled by the segmenter when the image is not its size
    seg = FloorSegmenter(params, info["camera"], distortion=info["D"], distortion_model=info["model"],
                         P=info["P"])
    res = seg.segment(imgs[0], imgs[1], None, T_bo)
    out = to_json(res)
    Path(a.json).parent.mkdir(parents=True, exist_ok=True)
    with open(a.json, "w") as f:
        json.dump(out, f, indent=1)
    if a.overlay:
        from .overlay import draw_overlay
        base = res.rgb2 if res.rgb2 is not None else imgs[1]     # the rectified frame when D is given
        base = base if base.ndim == 3 else cv2.cvtColor(base, cv2.COLOR_GRAY2RGB)
        cv2.imwrite(a.overlay, draw_overlay(base, res)[:, :, ::-1])
    if res.diagnostic:
        print(f"sos segment: no objects: {res.diagnostic}", file=sys.stderr)
    else:
        print(f"sos segment: {len(res.objects)} objects in {res.ms:.0f} ms "
              f"(floor homography: {res.H_source}, {res.n_tracks} tracks) -> {a.json}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
