"""Poses and yaw: the one place that turns quaternions, yaw angles and 4 x 4 matrices into each
other (scipy.spatial.transform), for nodes and cores alike. ROS-free: anything with the
geometry_msgs field names will do."""
from __future__ import annotations

import math

import numpy as np
from scipy.spatial.transform import Rotation


def yaw_of(q) -> float:
    """Yaw (rad) of a quaternion with fields x, y, z, w (rotation about z, roll and pitch ignored)."""
    return float(Rotation.from_quat([q.x, q.y, q.z, q.w]).as_euler("ZYX")[0])


def quat_of_yaw(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation by ``yaw`` about z."""
    return (0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0))


def matrix_of(t) -> np.ndarray:
    """4 x 4 from a geometry_msgs Transform (translation, rotation) or Pose (position, orientation)."""
    p = t.translation if hasattr(t, "translation") else t.position
    q = t.rotation if hasattr(t, "rotation") else t.orientation
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat([q.x, q.y, q.z, q.w]).as_matrix()
    T[:3, 3] = [p.x, p.y, p.z]
    return T


def pose_matrix(x: float, y: float, yaw: float, z: float = 0.0) -> np.ndarray:
    """4 x 4 of a planar pose."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0, x], [s, c, 0.0, y], [0.0, 0.0, 1.0, z], [0.0, 0.0, 0.0, 1.0]])


def wire_pose(x: float, y: float, yaw: float) -> tuple[float, float, float]:
    """The planar pose as a node reads it from /odom or tf: the yaw through its quaternion (it
    may come back an ulp off; the in-process ports see what the nodes see, up to tf2's own
    rounding of the quaternion)."""
    return float(x), float(y), float(Rotation.from_quat(quat_of_yaw(yaw)).as_euler("ZYX")[0])


def wire_matrix(x: float, y: float, yaw: float) -> np.ndarray:
    """4 x 4 of a planar pose as matrix_of builds it from the pose's tf."""
    T = np.eye(4)
    T[:3, :3] = Rotation.from_quat(quat_of_yaw(yaw)).as_matrix()
    T[:3, 3] = [x, y, 0.0]
    return T


def planar_pose(T) -> tuple[float, float, float]:
    """(x, y, yaw) of a 4 x 4."""
    T = np.asarray(T)
    return float(T[0, 3]), float(T[1, 3]), math.atan2(T[1, 0], T[0, 0])


def wrap_angle(a: float) -> float:
    """``a`` in [-pi, pi)."""
    return (a + math.pi) % (2 * math.pi) - math.pi
