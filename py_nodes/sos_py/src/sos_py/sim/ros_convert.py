"""Simulator state -> ROS messages, shared by the bag recorder (and meant for the simulator node).

Only message modules (genpy, sensor_msgs, ...) are imported: no rospy, no master needed, so the
recorder writes bags offline. The messages are the ones the `simulator` node publishes.
"""
from __future__ import annotations

import math

import genpy
import numpy as np
from geometry_msgs.msg import TransformStamped
from nav_msgs.msg import Odometry
from sensor_msgs.msg import CameraInfo, Image, PointCloud2, PointField
from sos_msgs.msg import GroundTruthObject, GroundTruthObjectArray

from sos_py.common.camera import PinholeCamera
from sos_py.sim.urdf import joint_chain

# frame names of the simulator node's defaults (its ~frames/* parameters)
FRAMES = {"odom": "odom", "base": "base_footprint", "camera": "camera_rgb_optical_frame",
          "world": "world"}


def stamp(t: float) -> genpy.Time:
    return genpy.Time.from_sec(float(t))


def yaw_quat(yaw: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of a rotation about z."""
    return 0.0, 0.0, math.sin(yaw / 2.0), math.cos(yaw / 2.0)


def rpy_quat(r: float, p: float, y: float) -> tuple[float, float, float, float]:
    """(x, y, z, w) of URDF roll-pitch-yaw (fixed axes x, y, z: R = Rz Ry Rx)."""
    cr, sr = math.cos(r / 2), math.sin(r / 2)
    cp, sp = math.cos(p / 2), math.sin(p / 2)
    cy, sy = math.cos(y / 2), math.sin(y / 2)
    return (sr * cp * cy - cr * sp * sy, cr * sp * cy + sr * cp * sy,
            cr * cp * sy - sr * sp * cy, cr * cp * cy + sr * sp * sy)


def camera_info(cam: PinholeCamera, frame_id: str, t: genpy.Time, D=None) -> CameraInfo:
    """The openni driver's camera_info: plumb_bob with the lens' ``D`` (zeros when None, the
    ideal camera) and K = P of the pinhole (the images are not rectified)."""
    info = CameraInfo()
    info.header.stamp = t
    info.header.frame_id = frame_id
    info.width, info.height = cam.width, cam.height
    info.distortion_model = "plumb_bob"
    info.D = [0.0] * 5 if D is None else [float(v) for v in D]
    if len(info.D) != 5:
        raise ValueError(f"plumb_bob wants 5 distortion coefficients, got {len(info.D)}")
    info.K = [cam.fx, 0.0, cam.cx, 0.0, cam.fy, cam.cy, 0.0, 0.0, 1.0]
    info.R = [1.0, 0, 0, 0, 1.0, 0, 0, 0, 1.0]
    info.P = [cam.fx, 0.0, cam.cx, 0.0, 0.0, cam.fy, cam.cy, 0.0, 0.0, 0.0, 1.0, 0.0]
    return info


_ENCODINGS = {"rgb8": (np.uint8, 3), "mono8": (np.uint8, 1), "32FC1": (np.float32, 1),
              "32SC1": (np.int32, 1), "16UC1": (np.uint16, 1), "bayer_grbg8": (np.uint8, 1)}


def image(arr: np.ndarray, encoding: str, frame_id: str, t: genpy.Time) -> Image:
    """sensor_msgs/Image of an HxW(xC) array (rgb8, mono8, 32FC1, 32SC1, 16UC1, bayer_grbg8)."""
    if encoding not in _ENCODINGS:
        raise ValueError(f"unsupported encoding {encoding!r}; one of {sorted(_ENCODINGS)}")
    dtype, ch = _ENCODINGS[encoding]
    a = np.ascontiguousarray(arr, dtype=dtype)
    if a.ndim != (3 if ch > 1 else 2) or (ch > 1 and a.shape[2] != ch):
        raise ValueError(f"{encoding} needs shape HxW{'x%d' % ch if ch > 1 else ''}, got {a.shape}")
    m = Image()
    m.header.stamp = t
    m.header.frame_id = frame_id
    m.height, m.width = a.shape[:2]
    m.encoding = encoding
    m.is_bigendian = 0
    m.step = a.shape[1] * ch * a.itemsize
    m.data = a.tobytes()
    return m


def depth_mm(depth_m: np.ndarray) -> np.ndarray:
    """Depth in m (NaN = no return) as the openni driver's 16UC1: mm, 0 = no return."""
    z = np.nan_to_num(np.asarray(depth_m, np.float64) * 1000.0, nan=0.0, posinf=0.0, neginf=0.0)
    return np.clip(np.rint(z), 0, 65535).astype(np.uint16)


# depth_image_proc point_cloud_xyzrgb's layout ("xyz" padded to 16 bytes, then "rgb": 32 bytes)
_XYZRGB32 = np.dtype({"names": ["x", "y", "z", "rgb"], "formats": ["<f4"] * 4,
                      "offsets": [0, 4, 8, 16], "itemsize": 32})


def xyzrgb_points(depth_m: np.ndarray, rgb: np.ndarray, cam: PinholeCamera, frame_id: str,
                  t: genpy.Time) -> PointCloud2:
    """The organized cloud depth_image_proc makes of rectified registered depth (m, NaN = none)
    and rectified colour of the pinhole ``cam`` (P's intrinsics): NaN points where no depth."""
    from sos_py.sim.sensor import organized_cloud, pack_rgb_float
    if depth_m.shape != rgb.shape[:2] or depth_m.shape != (cam.height, cam.width):
        raise ValueError(f"depth {depth_m.shape}, colour {rgb.shape[:2]} and camera "
                         f"{cam.height}x{cam.width} differ")
    xyz = organized_cloud(depth_m, cam)
    a = np.zeros(depth_m.shape, _XYZRGB32)
    a["x"], a["y"], a["z"] = xyz[..., 0], xyz[..., 1], xyz[..., 2]
    a["rgb"] = pack_rgb_float(rgb)
    m = PointCloud2()
    m.header.stamp = t
    m.header.frame_id = frame_id
    m.height, m.width = depth_m.shape
    m.fields = [PointField(n, _XYZRGB32.fields[n][1], PointField.FLOAT32, 1) for n in ("x", "y", "z", "rgb")]
    m.is_bigendian = False
    m.point_step = _XYZRGB32.itemsize
    m.row_step = m.point_step * m.width
    m.is_dense = False
    m.data = a.tobytes()
    return m


def odometry(pose: tuple, v: float, w: float, frame_id: str, child: str, t: genpy.Time) -> Odometry:
    """nav_msgs/Odometry of a planar (x, y, yaw) pose with the simulator's covariance."""
    x, y, yaw = pose
    m = Odometry()
    m.header.stamp = t
    m.header.frame_id = frame_id
    m.child_frame_id = child
    m.pose.pose.position.x, m.pose.pose.position.y = float(x), float(y)
    q = m.pose.pose.orientation
    q.x, q.y, q.z, q.w = yaw_quat(yaw)
    m.twist.twist.linear.x, m.twist.twist.angular.z = float(v), float(w)
    cov = [0.0] * 36
    cov[0] = cov[7] = 1e-3
    cov[35] = 1e-2
    cov[14] = cov[21] = cov[28] = 1e6  # z, roll, pitch unobserved (planar)
    m.pose.covariance = cov
    m.twist.covariance = list(cov)
    return m


def transform(parent: str, child: str, xyz, quat, t: genpy.Time) -> TransformStamped:
    m = TransformStamped()
    m.header.stamp = t
    m.header.frame_id = parent
    m.child_frame_id = child
    tr, r = m.transform.translation, m.transform.rotation
    tr.x, tr.y, tr.z = (float(v) for v in xyz)
    r.x, r.y, r.z, r.w = (float(v) for v in quat)
    return m


def odom_transform(odom: Odometry) -> TransformStamped:
    """The tf odom -> base of an Odometry message (what the simulator broadcasts beside it)."""
    p, q = odom.pose.pose.position, odom.pose.pose.orientation
    return transform(odom.header.frame_id, odom.child_frame_id, (p.x, p.y, p.z),
                     (q.x, q.y, q.z, q.w), odom.header.stamp)


def urdf_fixed_chain(urdf_xml: str, root: str, link: str, t: genpy.Time) -> list[TransformStamped]:
    """The fixed joints from ``root`` down to ``link`` as static transforms (what
    robot_state_publisher puts on /tf_static); ValueError if the chain is broken or not fixed."""
    out = []
    for j in joint_chain(urdf_xml, root, link):
        if j["type"] != "fixed":
            raise ValueError(f"joint '{j['name']}' between '{root}' and '{link}' is not fixed")
        out.append(transform(j["parent"], j["child"], j["xyz"], rpy_quat(*j["rpy"]), t))
    return out


def ground_truth_objects(truth, frame_id: str, t: genpy.Time) -> GroundTruthObjectArray:
    """sos_msgs/GroundTruthObjectArray of World.object_truth() (world frame)."""
    msg = GroundTruthObjectArray()
    msg.header.stamp = t
    msg.header.frame_id = frame_id
    for o in truth:
        g = GroundTruthObject()
        g.id = int(o.id)
        g.class_name = o.class_name
        g.pose.position.x, g.pose.position.y, g.pose.position.z = float(o.x), float(o.y), float(o.z)
        q = g.pose.orientation
        q.x, q.y, q.z, q.w = yaw_quat(o.yaw)
        g.size.x, g.size.y, g.size.z = (float(v) for v in o.size)
        msg.objects.append(g)
    return msg
