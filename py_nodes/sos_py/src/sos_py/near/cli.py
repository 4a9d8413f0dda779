"""``./sos clusters FILE.pcd [--json OUT] [...]``: the dominant plane and the objects standing on
it, computed by the C++ tool ``sos_clusters`` (PCL RANSAC + Euclidean clustering)."""
from __future__ import annotations

import argparse
import json
import sys
import tempfile
from pathlib import Path

from .tools import ToolError, run_tool


def main(argv: list[str]) -> int:
    ap = argparse.ArgumentParser(prog="sos clusters", description=__doc__)
    ap.add_argument("pcd", help="a PCD file with x y z and rgb/rgba")
    ap.add_argument("--json", type=Path, help="write the result here")
    ap.add_argument("--roi", help="X,Y,Z,R: only objects within R m of (X,Y,Z), camera frame")
    ap.add_argument("--any-plane", action="store_true",
                    help="take the dominant plane of any orientation (default: near-horizontal)")
    ap.add_argument("--plane-distance", type=float, help="m, RANSAC inlier band")
    ap.add_argument("--tolerance", type=float, help="m, Euclidean cluster tolerance")
    args = ap.parse_args(argv)
    if not Path(args.pcd).is_file():
        print(f"sos clusters: no such file: {args.pcd}", file=sys.stderr)
        return 1
    extra: list[str] = []
    if args.roi:
        extra += ["--roi", args.roi]
    if args.any_plane:
        extra.append("--any-plane")
    if args.plane_distance is not None:
        extra += ["--plane-distance", str(args.plane_distance)]
    if args.tolerance is not None:
        extra += ["--tolerance", str(args.tolerance)]
    try:
        if args.json:
            args.json.parent.mkdir(parents=True, exist_ok=True)
            out = args.json
            result = run_tool("sos_clusters", [args.pcd] + extra, json_out=out)
        else:
            with tempfile.TemporaryDirectory() as tmp:
                result = run_tool("sos_clusters", [args.pcd] + extra,
                                  json_out=Path(tmp) / "clusters.json")
    except ToolError as e:
        print(f"sos clusters: {e}", file=sys.stderr)
        return 1
    print(f"plane: {result['plane_inliers']} inliers; {len(result['clusters'])} objects "
          f"in {result['ms']:.0f} ms")
    for i, c in enumerate(result["clusters"]):
        cx, cy, cz = c["centroid"]
        sx, sy, sz = c["size"]
        print(f"  {i}: {c['n_points']:6d} points at ({cx:+.3f}, {cy:+.3f}, {cz:+.3f}) m, "
              f"size {sx:.3f} x {sy:.3f} x {sz:.3f} m")
    if args.json:
        print(f"wrote {args.json}")
    else:
        json.dump(result, sys.stdout)
        print()
    return 0
