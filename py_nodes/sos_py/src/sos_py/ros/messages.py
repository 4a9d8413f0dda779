"""sos_msgs from the pipelines' plain data and back: the one conversion the nodes, the executive
and the mission bag writer share, so what the robot's executive sees of a blob is exactly what
the lockstep ports hand the mission core (``mission.model.blob_from``).

Angles: messages carry radians (REP-103); the VOP core (``vop.cvop``, ``vop.vop``) keeps degrees,
so the conversion happens here and nowhere else."""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from geometry_msgs.msg import Point32
from sensor_msgs.msg import Image, RegionOfInterest

from sos_msgs.msg import ExistenceBelief, FloorObject, FloorObjectArray, QueryBelief, VopGrid
from sos_py.far.guess import FarSummary


def mono8(mask: np.ndarray, header) -> Image:
    m = np.ascontiguousarray((np.asarray(mask) > 0).astype(np.uint8) * 255)
    img = Image(header=header, height=int(m.shape[0]), width=int(m.shape[1]), encoding="mono8",
                is_bigendian=0, step=int(m.shape[1]))
    img.data = m.tobytes()
    return img


def mask_of(img: Image) -> np.ndarray:
    """The bool mask of a mono8 Image; ValueError naming what is wrong."""
    if img.encoding != "mono8":
        raise ValueError(f"mask encoding is '{img.encoding}', expected mono8")
    if len(img.data) < img.height * img.step or img.step < img.width:
        raise ValueError(f"mask data has {len(img.data)} bytes for {img.height} rows of {img.step}")
    a = np.frombuffer(bytes(img.data), np.uint8, img.height * img.step).reshape(img.height, img.step)
    return a[:, :img.width] > 0


def floor_object(s, header) -> FloorObject:
    """A ``floor.pipeline.Sighting``: the detection, and its track's fused position after it."""
    d = s.detection
    m = FloorObject(header=header, id=int(s.track_id), n_views=int(s.n_views))
    x0, y0, x1, y1 = (int(v) for v in d.bbox)
    m.bbox = RegionOfInterest(x_offset=x0, y_offset=y0, width=x1 - x0, height=y1 - y0)
    m.mask = mono8(d.mask, header)
    m.contour = [Point32(x=float(u), y=float(v), z=0.0) for u, v in d.contour]
    m.area_px, m.from_depth, m.n_depth_points = int(d.area_px), bool(d.from_depth), int(d.n_depth_points)
    m.has_ground_pose = True
    m.ground_pose.pose.position.x, m.ground_pose.pose.position.y = float(s.x), float(s.y)
    m.ground_pose.pose.orientation.w = 1.0
    cov = np.zeros((6, 6))
    cov[0, 0] = cov[1, 1] = float(s.var)
    cov[2, 2] = cov[3, 3] = cov[4, 4] = 1e-4     # on the floor
    cov[5, 5] = math.pi ** 2                      # yaw unknown from a blob
    m.ground_pose.covariance = [float(v) for v in cov.ravel()]
    m.distance_m = float(d.distance_m)
    if d.size_m is not None:
        m.size.x, m.size.y, m.size.z = (float(v) for v in d.size_m)
    m.feature_type = "none"
    return m


def floor_object_array(sightings, header, pending: bool, ms: float = 0.0, diagnostic: str = "") -> FloorObjectArray:
    return FloorObjectArray(header=header, objects=[floor_object(s, header) for s in sightings],
                            processing_ms=float(ms), pending=bool(pending), diagnostic=diagnostic)


@dataclass
class TrackView:
    """A track as the floor_segmenter published it (what ``mission.model.blob_from`` reads)."""
    id: int
    x: float
    y: float
    sigma_m: float
    n_depth_points: int
    distance_m: float
    n_views: int


def track_of(m: FloorObject) -> TrackView:
    p = m.ground_pose.pose.position
    return TrackView(int(m.id), p.x, p.y, math.sqrt(max(m.ground_pose.covariance[0], 0.0)),
                     int(m.n_depth_points), float(m.distance_m), int(m.n_views))


def existence_belief(object_id: int, pose, summary: FarSummary | None, queries, candidate: bool,
                     header) -> ExistenceBelief:
    """``pose``: the blob's PoseWithCovariance; ``summary`` None before any view described it."""
    m = ExistenceBelief(header=header, object_id=int(object_id), pose=pose, candidate=bool(candidate),
                        n_views=int(summary.n_views) if summary else 0)
    for q in queries:
        qb = QueryBelief(query=q, ep=float(summary.eps.get(q, 0.5)) if summary else 0.5)
        if summary is not None and q in summary.yaw:
            qb.has_yaw, qb.yaw = True, float(summary.yaw[q])
            qb.yaw_bins = [float(v) for v in summary.yaw_bins[q]]
            qb.yaw_belief = [float(v) for v in summary.yaw_belief[q]]
        m.beliefs.append(qb)
    return m


def far_summary_of(m: ExistenceBelief) -> FarSummary | None:
    if m.n_views == 0:
        return None
    out = FarSummary(int(m.n_views))
    for qb in m.beliefs:
        out.eps[qb.query] = float(qb.ep)
        if qb.has_yaw:
            out.yaw[qb.query] = float(qb.yaw)
            out.yaw_bins[qb.query] = np.asarray(qb.yaw_bins, float)
            out.yaw_belief[qb.query] = np.asarray(qb.yaw_belief, float)
    return out


def vop_query_beliefs(m: ExistenceBelief, queries) -> list:
    """The VOP core's ``QueryBelief`` (degrees) of a blob's beliefs (radians), for ``queries``."""
    from sos_py.vop.cvop import QueryBelief as VopQueryBelief
    return [VopQueryBelief(q.query, float(q.ep), math.degrees(q.yaw) if q.has_yaw else 0.0,
                           np.degrees(np.asarray(q.yaw_bins, float)), np.asarray(q.yaw_belief, float))
            for q in m.beliefs if q.query in queries]


def vop_grid(vop) -> VopGrid:
    """A ``vop.vop.Vop`` (angle bins in degrees) as a VopGrid (radians)."""
    return VopGrid(object_class=vop.object_class, version=str(vop.version),
                   angle_bin=math.radians(vop.angle_bin_deg),
                   distance_edges_m=[float(v) for v in vop.distance_edges_m],
                   n_angle=int(vop.n_angle), n_dist=int(vop.n_dist), p=[float(v) for v in vop.p.ravel()])


def vop_of(m: VopGrid):
    """The ``vop.vop.Vop`` of a VopGrid; VopError naming what is wrong (an angle bin that is not
    n_angle bins to the circle, as one in degrees is not; p of the wrong size)."""
    from sos_py.vop.vop import Vop, VopError
    if m.n_angle < 1 or abs(m.n_angle * m.angle_bin - 2 * math.pi) > 1e-5 * m.n_angle:
        raise VopError(f"VopGrid '{m.object_class}': angle_bin {m.angle_bin:g} rad is not 2 pi / n_angle "
                       f"({m.n_angle}): the bin width must be in radians")
    if len(m.p) != m.n_angle * m.n_dist:
        raise VopError(f"VopGrid '{m.object_class}': {len(m.p)} values in p for {m.n_angle} x {m.n_dist} bins")
    # float32 on the wire: the bin width from the whole number of bins
    return Vop(object_class=m.object_class, angle_bin_deg=360.0 / m.n_angle,
               distance_edges_m=list(m.distance_edges_m), p=np.asarray(m.p, float).reshape(m.n_angle, m.n_dist),
               version=m.version)


def stamp_of(seconds: float):
    """The rospy.Time of a time a node read from the clock (rospy.get_time()), to the nanosecond:
    rospy.Time.from_sec truncates, and 1.2 s came back as 1.199999999 s, a tf lookup between two
    ticks (an interpolated pose 5e-11 m off the tick's)."""
    import rospy

    from sos_py.common.clock import ns_of_s, stamp_parts
    return rospy.Time(*stamp_parts(ns_of_s(seconds)))
