"""Real-data check of ``./sos segment`` from one real organised RGB-D frame (a PCD file).

There are no real hand-held frame pairs in the data, so frame 2 is the real RGB image and frame 1
is rendered from it for a camera displaced by a few cm: every pixel with a depth return is
forward-warped with its own depth (z-buffered, one pixel per point); pixels nothing lands on
(no depth return in the real frame, disocclusions, the border) stay holes (black) unless
``--fill`` inpaints them.  The pair then goes through ``./sos segment`` without height or
odometry (tracks alone), and the blobs are compared with the objects the near library's plane +
clusters (``sos_clusters``) find in the same frame and with hand-drawn boxes of the objects.

What it shows: the tracks-only homography, superpixel error and graph cut work on real colours,
texture, sensor noise and real geometry (a carpet, objects 20-30 cm tall at 0.6-0.8 m).  What it
does not: a warp is not a second exposure.  Frame 1 has no new noise, blur, exposure change or
rolling shutter, its geometry is exactly the Kinect's depth (errors included), and its holes are
black, which an edge-based error sees: the fraction of blob pixels on holes is reported.

    python -m sos_py.floor.realdata PCD --out out/floor/real [--shift X,Y,Z] [--fill]
        [--boxes NAME] [--camera FX,FY,CX,CY]
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import cv2
import numpy as np

from sos_py.near.pcd import read_pcd

# Hand-drawn boxes [x0, y0, x1, y1] (x1, y1 exclusive) of the objects standing on the floor or
# table in the PCL sample frames, read off the RGB images; independent of any algorithm here.
HAND_BOXES = {
    "milk_cartoon_all_small_clorox": {
        "detergent": (92, 135, 197, 293), "milk_carton": (232, 56, 328, 233),
        "bleach_bottle": (400, 69, 498, 260), "near_bottle_no_depth": (34, 390, 200, 480),
        "chair_base": (140, 0, 345, 66)},
    "table_scene_mug_stereo_textured": {},   # filled from the image below if measured
}


def intrinsics_of(xyz: np.ndarray) -> tuple[float, float, float, float]:
    """fx, fy, cx, cy of an organised cloud, fitted to u = fx x/z + cx, v = fy y/z + cy."""
    h, w = xyz.shape[:2]
    vv, uu = np.mgrid[0:h, 0:w]
    ok = np.isfinite(xyz).all(-1) & (xyz[..., 2] > 0)
    if ok.sum() < 100:
        raise ValueError("the cloud has fewer than 100 valid points")
    a = np.stack([xyz[..., 0][ok] / xyz[..., 2][ok], np.ones(ok.sum())], 1)
    b = np.stack([xyz[..., 1][ok] / xyz[..., 2][ok], np.ones(ok.sum())], 1)
    fx, cx = np.linalg.lstsq(a, uu[ok], rcond=None)[0]
    fy, cy = np.linalg.lstsq(b, vv[ok], rcond=None)[0]
    return float(fx), float(fy), float(cx), float(cy)


def fill_with_plane(xyz: np.ndarray, K: tuple[float, float, float, float], seed: int = 0
                    ) -> tuple[np.ndarray, np.ndarray]:
    """Pixels without a depth return get the point where their ray meets the dominant plane
    (RANSAC on the lower half of the image, where the floor is).  Returns (cloud, filled mask)."""
    from .baseline import ransac_plane

    fx, fy, cx, cy = K
    h, w = xyz.shape[:2]
    ok = np.isfinite(xyz).all(-1)
    low = ok.copy()
    low[: h // 2] = False
    plane = ransac_plane(xyz[low].astype(np.float64), 0.015, 200, np.random.default_rng(seed))
    if plane is None:
        return xyz, np.zeros((h, w), bool)
    n, d = plane
    vv, uu = np.mgrid[0:h, 0:w]
    rays = np.stack([(uu - cx) / fx, (vv - cy) / fy, np.ones((h, w))], -1)
    denom = rays @ n
    with np.errstate(divide="ignore", invalid="ignore"):
        t = -d / denom
    fill = ~ok & np.isfinite(t) & (t > 0.1) & (t < 10.0)
    out = xyz.copy()
    out[fill] = (rays[fill] * t[fill, None]).astype(np.float32)
    return out, fill


def warp_view(xyz: np.ndarray, rgb: np.ndarray, K: tuple[float, float, float, float],
              centre: np.ndarray, splat: int = 1, R: np.ndarray | None = None
              ) -> tuple[np.ndarray, np.ndarray]:
    """The view of the coloured cloud from a camera at ``centre`` (in the optical frame of the
    cloud) turned by ``R`` (its axes as columns in that frame; None: same orientation), each
    point drawn as a ``splat`` x ``splat`` square (2 closes the gaps of a view a few % closer),
    z-buffered.  Returns (RGB image, hole mask: no point landed)."""
    fx, fy, cx, cy = K
    h, w = xyz.shape[:2]
    ok = np.isfinite(xyz).all(-1)
    P = xyz[ok].astype(np.float64) - np.asarray(centre, float)
    if R is not None:
        P = P @ np.asarray(R, float)          # rows: R^T (X - c)
    col = rgb[ok]
    front = P[:, 2] > 0.05
    P, col = P[front], col[front]
    uf = fx * P[:, 0] / P[:, 2] + cx
    vf = fy * P[:, 1] / P[:, 2] + cy
    # a splat covers the splat x splat pixels nearest the projected point
    u0 = np.floor(uf - (splat - 1) / 2.0 + 0.5).astype(np.int64)
    v0 = np.floor(vf - (splat - 1) / 2.0 + 0.5).astype(np.int64)
    us, vs, idx = [], [], []
    for dy in range(splat):
        for dx in range(splat):
            us.append(u0 + dx)
            vs.append(v0 + dy)
            idx.append(np.arange(len(P)))
    u, v, i = np.concatenate(us), np.concatenate(vs), np.concatenate(idx)
    inside = (u >= 0) & (u < w) & (v >= 0) & (v < h)
    u, v, i = u[inside], v[inside], i[inside]
    order = np.argsort(-P[i, 2], kind="stable")   # far first: later (nearer) writes win
    u, v, i = u[order], v[order], i[order]
    out = np.zeros((h, w, 3), np.uint8)
    hit = np.zeros((h, w), bool)
    out[v, u] = col[i]
    hit[v, u] = True
    return out, ~hit


def rotation_deg(rx: float, ry: float, rz: float) -> np.ndarray:
    """Rotation by rx, ry, rz degrees about the optical x (right), y (down), z (forward) axes."""
    a, b, c = np.radians([rx, ry, rz])
    Rx = np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])
    Ry = np.array([[np.cos(b), 0, np.sin(b)], [0, 1, 0], [-np.sin(b), 0, np.cos(b)]])
    Rz = np.array([[np.cos(c), -np.sin(c), 0], [np.sin(c), np.cos(c), 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def standing_objects(xyz: np.ndarray, min_height: float = 0.03, max_height: float = 0.6,
                     min_px: int = 400, seed: int = 0) -> list[dict]:
    """Objects standing on the floor in an organised cloud, from its depth alone: the RANSAC
    floor plane of the lower half, returns 3 cm or more above it (and below ``max_height``:
    chairs and tables are furniture), connected in the image without a depth jump of 5 cm,
    ``min_px`` or more pixels.  Each
    object: bbox (x1, y1 exclusive), pixels, distance (m, camera to the median return), width
    across (m, the larger extent on the floor) and height (m, 95th percentile above it)."""
    from .baseline import ransac_plane

    h, w = xyz.shape[:2]
    ok = np.isfinite(xyz).all(-1)
    low = ok.copy()
    low[: h // 2] = False
    plane = ransac_plane(xyz[low].astype(np.float64), 0.015, 200, np.random.default_rng(seed))
    if plane is None:
        return []
    n, d = plane
    above = np.full((h, w), -1.0)
    above[ok] = (xyz[ok].astype(np.float64) @ n + d) * np.sign(d)    # the camera's side is up
    m = ((above > min_height) & (above < max_height)).astype(np.uint8)
    # objects touching in the image but apart in depth are two: cut at depth jumps of 5 cm
    z = np.where(ok, xyz[..., 2], 1e6)
    jump = np.zeros((h, w), bool)
    jump[:, 1:] |= ~(np.abs(np.diff(z, axis=1)) < 0.05)
    jump[1:, :] |= ~(np.abs(np.diff(z, axis=0)) < 0.05)
    m[jump] = 0
    m = cv2.morphologyEx(m, cv2.MORPH_OPEN, np.ones((3, 3), np.uint8))
    k, lab, stats, _ = cv2.connectedComponentsWithStats(m, connectivity=8)
    out = []
    for i in range(1, k):
        x, y, bw, bh, area = (int(v) for v in stats[i])
        if area < min_px:
            continue
        sel = (lab == i) & ok
        pts = xyz[sel].astype(np.float64)
        flat = pts - np.outer(pts @ n + d, n)          # onto the floor plane
        c = flat - flat.mean(0)
        ext = np.ptp(c @ np.linalg.svd(c, full_matrices=False)[2][:2].T, axis=0)
        out.append({"bbox": (x, y, x + bw, y + bh), "pixels": int(area),
                    "distance_m": round(float(np.median(np.linalg.norm(pts, axis=1))), 3),
                    "width_m": round(float(ext.max()), 3),
                    "height_m": round(float(np.percentile(above[sel], 95)), 3)})
    return out


def box_iou(a, b) -> float:
    """IoU of two boxes (x0, y0, x1, y1), x1/y1 exclusive."""
    ix = max(0, min(a[2], b[2]) - max(a[0], b[0]))
    iy = max(0, min(a[3], b[3]) - max(a[1], b[1]))
    inter = ix * iy
    union = (a[2] - a[0]) * (a[3] - a[1]) + (b[2] - b[0]) * (b[3] - b[1]) - inter
    return inter / union if union > 0 else 0.0


# hand-held motions between two frames 0.1-0.3 s apart: the earlier camera's centre (m, in the
# later camera's optical frame) and turn (degrees about x, y, z); each a plausible step of a
# person carrying a Kinect towards, past or around the objects
HANDHELD_MOTIONS = {
    "forward": ((0.01, -0.005, 0.06), (1.0, -1.5, 0.5)),
    "sideways": ((0.06, 0.01, 0.02), (-0.5, 2.5, -1.0)),
    "tilt": ((-0.02, 0.02, 0.04), (3.0, 1.0, 1.5)),
    "back_left": ((-0.04, -0.01, -0.04), (-1.5, -2.0, 0.0)),
}


def real_like_pair(xyz: np.ndarray, rgb: np.ndarray, motion: str | tuple, seed: int = 0,
                   missing: str = "floor", splat: int = 2, blur_px: tuple = (2.0, 1.0)):
    """A real-like moving-camera pair from one organised RGB-D frame: frame 2 is the real image,
    frame 1 the frame seen from the earlier pose (``HANDHELD_MOTIONS`` name or (centre, degrees)),
    exposed a second time by the realistic Kinect (``sim.camera_model.reexpose``: motion blur,
    an exposure and white-balance change drawn from its AE/AWB jitter, new Bayer sensor noise).
    Returns (frame 1, frame 2, K, what reexpose applied)."""
    from sos_py.sim.camera_model import KinectRealism, reexpose

    centre, deg = HANDHELD_MOTIONS[motion] if isinstance(motion, str) else motion
    K = intrinsics_of(xyz)
    src = fill_with_plane(xyz, K)[0] if missing == "floor" else xyz
    f1, holes = warp_view(src, rgb, K, np.asarray(centre, float), splat, rotation_deg(*deg))
    if holes.any():      # the border a turn uncovers: the nearest warped colour, not black
        f1 = cv2.inpaint(f1, holes.astype(np.uint8), 3, cv2.INPAINT_TELEA)
    f1, applied = reexpose(f1, KinectRealism.from_yaml(True).rgb, seed, blur_px=blur_px)
    return f1, rgb.copy(), K, applied


def handheld_check(xyz: np.ndarray, rgb: np.ndarray, params, motions=None, seeds=(0, 1),
                   boxes: dict | None = None, border_px: int = 30, max_distance: float = 2.0) -> dict:
    """``./sos segment``'s hand-held case on real-like pairs (``real_like_pair``) of one frame:
    per pair, the IoU of the best blob box with each object standing in the frame's depth
    (fully in view: ``border_px`` from the image's edges; within ``max_distance`` m), the number
    of blobs, and the blobs that touch no object (neither one in depth nor a hand-drawn
    ``boxes`` one, e.g. an object too near for the Kinect's depth)."""
    from sos_py.common.camera import PinholeCamera

    from .segmenter import FloorSegmenter

    h, w = xyz.shape[:2]
    objs = standing_objects(xyz)
    inview = [o for o in objs if o["distance_m"] <= max_distance and o["bbox"][0] >= border_px
              and o["bbox"][1] >= border_px and o["bbox"][2] <= w - border_px
              and o["bbox"][3] <= h - border_px]
    refs = [o["bbox"] for o in objs] + list((boxes or {}).values())
    pairs = []
    for m in (motions or list(HANDHELD_MOTIONS)):
        for seed in seeds:
            f1, f2, K, applied = real_like_pair(xyz, rgb, m, seed)
            res = FloorSegmenter(params, PinholeCamera(w, h, *K)).segment(f1, f2)
            ious = [max([box_iou(b.bbox, o["bbox"]) for b in res.objects] or [0.0]) for o in inview]
            grown = [(x0 - 5, y0 - 5, x1 + 5, y1 + 5) for x0, y0, x1, y1 in refs]
            stray = [b.bbox for b in res.objects if not any(box_iou(b.bbox, g) > 0 for g in grown)]
            pairs.append({"motion": m, "seed": seed, "exposure_gain": round(applied["gain"], 3),
                          "blobs": len(res.objects), "stray_blobs": len(stray),
                          "iou": [round(v, 3) for v in ious], "diagnostic": res.diagnostic,
                          "tracks": res.n_tracks, "ms": round(res.ms, 1)})
    n = len(pairs)
    return {"objects": inview, "pairs": pairs,
            "covered_fraction": [round(sum(p["iou"][i] >= 0.3 for p in pairs) / n, 3)
                                 for i in range(len(inview))],
            "pairs_with_at_most_8_blobs": round(sum(p["blobs"] <= 8 for p in pairs) / n, 3),
            "stray_blobs_per_pair": round(sum(p["stray_blobs"] for p in pairs) / n, 3)}


def score_blobs(objects: list[dict], masks: dict[str, np.ndarray], shape: tuple[int, int],
                min_cover: float = 0.2, dilate_px: int = 3) -> dict:
    """Per reference object the fraction of its pixels inside blob boxes (found when >=
    ``min_cover``: a white bottle is often split into its cap and its label), the blobs that
    touch no reference object (false positives), and the fraction of blob-box pixels on one."""
    h, w = shape
    k = np.ones((2 * dilate_px + 1, 2 * dilate_px + 1), np.uint8)
    any_ref = np.zeros((h, w), bool)
    for m in masks.values():
        any_ref |= cv2.dilate(m.astype(np.uint8), k) > 0
    union = np.zeros((h, w), bool)
    fps = []
    for o in objects:
        x0, y0, x1, y1 = o["bbox"]
        b = np.zeros((h, w), bool)
        b[max(0, y0):y1, max(0, x0):x1] = True
        union |= b
        if not (b & any_ref).any():
            fps.append(o["bbox"])
    cover = {n: round(float((union & m).sum()) / max(int(m.sum()), 1), 3) for n, m in masks.items()}
    return {"cover": cover, "found": {n: c >= min_cover for n, c in cover.items()},
            "false_positives": fps,
            "blob_px_on_objects": round(float((union & any_ref).sum()) / max(int(union.sum()), 1), 3)}


def box_mask(box, shape) -> np.ndarray:
    m = np.zeros(shape, bool)
    x0, y0, x1, y1 = box
    m[y0:y1, x0:x1] = True
    return m


def main(argv: list[str]) -> int:
    from . import cli
    from .baseline import ToolError, cpp_status, organised_clusters

    ap = argparse.ArgumentParser(prog="python -m sos_py.floor.realdata",
                                 description=__doc__.split("\n")[0])
    ap.add_argument("pcd", help="an organised RGB-D PCD (e.g. ../shared/data/pcl/*.pcd)")
    ap.add_argument("--out", default="out/floor/real", help="directory for the pair and results")
    ap.add_argument("--shift", default="0.02,0,0.05",
                    help="frame 1's camera centre in frame 2's optical frame, m (default "
                    "0.02,0,0.05: 5 cm ahead and 2 cm right, so frame 1 sees a part of frame 2 "
                    "and has no border of holes)")
    ap.add_argument("--missing", choices=("floor", "hole"), default="floor",
                    help="pixels without a depth return: put them on the floor plane (default) "
                    "or leave them as holes in frame 1")
    ap.add_argument("--splat", type=int, default=2, help="pixels per warped point side (1-3)")
    ap.add_argument("--fill", action="store_true", help="inpaint the remaining holes of frame 1")
    ap.add_argument("--boxes", default=None, help="name of the hand-drawn boxes (default: file stem)")
    ap.add_argument("--handheld", action="store_true",
                    help="instead: real-like hand-held pairs (turned and moved camera, second exposure "
                    "by the realistic Kinect) through the segmenter, scored against the objects "
                    "standing in the frame's depth; writes OUT/handheld.json")
    a = ap.parse_args(argv)
    try:
        centre = np.array([float(v) for v in a.shift.split(",")])
        if centre.shape != (3,):
            raise ValueError
    except ValueError:
        print(f"realdata: --shift wants X,Y,Z in m, got '{a.shift}'", file=sys.stderr)
        return 2
    try:
        xyz, rgb = read_pcd(a.pcd)
    except (OSError, ValueError) as e:
        print(f"realdata: cannot read {a.pcd}: {e}", file=sys.stderr)
        return 2
    if xyz.shape[0] < 32:
        print(f"realdata: {a.pcd} is not an organised cloud (height {xyz.shape[0]})", file=sys.stderr)
        return 2
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    stem = Path(a.pcd).stem
    if a.handheld:
        from .params import FloorParams
        cv2.setNumThreads(1)
        rep = handheld_check(xyz, rgb, FloorParams.load(), boxes=HAND_BOXES.get(a.boxes or stem, {}))
        (out / "handheld.json").write_text(json.dumps(rep, indent=1))
        for p in rep["pairs"]:
            print(f"  {p['motion']:>10} seed {p['seed']}: {p['blobs']} blobs ({p['stray_blobs']} on no "
                  f"object), IoU with the objects {p['iou']} {p['diagnostic']}")
        print(f"realdata: objects {[o['bbox'] for o in rep['objects']]} covered (IoU >= 0.3) in "
              f"{rep['covered_fraction']} of the pairs; <= 8 blobs in {rep['pairs_with_at_most_8_blobs']}; "
              f"{rep['stray_blobs_per_pair']} stray blobs per pair -> {out / 'handheld.json'}")
        return 0
    K = intrinsics_of(xyz)
    if not 1 <= a.splat <= 3:
        print("realdata: --splat wants 1, 2 or 3", file=sys.stderr)
        return 2
    src, on_plane = (fill_with_plane(xyz, K) if a.missing == "floor"
                     else (xyz, np.zeros(xyz.shape[:2], bool)))
    f1, holes = warp_view(src, rgb, K, centre, a.splat)
    if a.fill:
        f1 = cv2.inpaint(f1, holes.astype(np.uint8), 3, cv2.INPAINT_TELEA)
    tag = f"{stem}_{a.missing}{'_filled' if a.fill else ''}"
    p1, p2 = out / f"{tag}_frame1_warped.png", out / f"{stem}_frame2_real.png"
    cv2.imwrite(str(p1), f1[:, :, ::-1])
    cv2.imwrite(str(p2), rgb[:, :, ::-1])
    seg_json, seg_png = out / f"{tag}_segment.json", out / f"{tag}_segment.png"
    cam = ",".join(f"{v:.3f}" for v in K)
    rc = cli.main([str(p1), str(p2), "--camera", cam, "--json", str(seg_json),
                   "--overlay", str(seg_png)])
    if rc != 0:
        return rc
    seg = json.loads(seg_json.read_text())
    shape = rgb.shape[:2]
    refs: dict[str, dict[str, np.ndarray]] = {}
    boxes = HAND_BOXES.get(a.boxes or stem, {})
    if boxes:
        refs["hand_boxes"] = {n: box_mask(b, shape) for n, b in boxes.items()}
    why = cpp_status()
    clusters_info = None
    if why is None:
        try:
            cl, res = organised_clusters(xyz, rgb)
            m = {}
            for i, c in enumerate(cl):
                full = np.zeros(shape, bool)
                x0, y0, x1, y1 = c.bbox
                full[y0:y1, x0:x1] = c.mask
                m[f"cluster{i}"] = full
            refs["sos_clusters"] = m
            clusters_info = [{"bbox": list(c.bbox), "pixels": c.n_points, "height_m": c.height_m,
                              "centroid": [round(float(v), 3) for v in c.centroid]} for c in cl]
        except ToolError as e:
            why = str(e)
    if why:
        print(f"realdata: no sos_clusters reference: {why}", file=sys.stderr)
    blob_px = np.zeros(shape, bool)
    for o in seg["objects"]:
        x0, y0, x1, y1 = o["bbox"]
        blob_px[y0:y1, x0:x1] = True
    report = {"pcd": str(a.pcd), "intrinsics": K, "frame1_camera_centre_m": centre.tolist(),
              "missing_depth": a.missing, "missing_depth_on_plane_fraction": float(on_plane.mean()),
              "splat": a.splat, "holes_inpainted": a.fill, "hole_fraction": float(holes.mean()),
              "blob_box_hole_fraction": float(holes[blob_px].mean()) if blob_px.any() else None,
              "segment": seg, "sos_clusters": clusters_info,
              "scores": {k: score_blobs(seg["objects"], v, shape) for k, v in refs.items()}}
    rep = out / f"{tag}_report.json"
    rep.write_text(json.dumps(report, indent=1))
    print(f"realdata: {len(seg['objects'])} blobs; holes {100 * holes.mean():.0f} % of frame 1"
          + (f", {100 * report['blob_box_hole_fraction']:.0f} % of the blob boxes"
             if blob_px.any() else ""))
    for k, s in report["scores"].items():
        hit = [n for n, f in s["found"].items() if f]
        print(f"  {k}: found {len(hit)}/{len(s['found'])} ({', '.join(hit) or '-'}); "
              f"{len(s['false_positives'])} blobs on no reference object; "
              f"{100 * s['blob_px_on_objects']:.0f} % of blob-box pixels on objects")
        print("    cover: " + ", ".join(f"{n} {c:.2f}" for n, c in s["cover"].items()))
    print(f"  -> {rep}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
