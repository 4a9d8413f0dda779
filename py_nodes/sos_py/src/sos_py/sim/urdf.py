"""Read fixed-joint chains from a plain URDF, to check the robot description against robot.yaml."""
from __future__ import annotations

import math
import xml.etree.ElementTree as ET

import numpy as np


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y),
                              math.sin(y))
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx


def joint_chain(urdf_xml: str, root: str, link: str) -> list[dict]:
    """Joints from ``root`` down to ``link``, root first: dicts with name, type, parent, child,
    xyz and rpy of the joint origin (ValueError if the XML is bad or the link is not below root)."""
    try:
        robot = ET.fromstring(urdf_xml)
    except ET.ParseError as e:
        raise ValueError(f"robot description is not valid XML: {e}") from None
    joints = {}
    for j in robot.findall("joint"):
        child, parent = j.find("child"), j.find("parent")
        if child is not None and parent is not None:
            joints[child.get("link")] = j
    chain = []
    cur = link
    while cur != root:
        j = joints.get(cur)
        if j is None:
            raise ValueError(f"link '{link}' is not below '{root}' in the robot description")
        o = j.find("origin")
        xyz = [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()]
        rpy = [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()]
        parent = j.find("parent").get("link")
        chain.append({"name": j.get("name"), "type": j.get("type"), "parent": parent,
                      "child": cur, "xyz": xyz, "rpy": rpy})
        cur = parent
    return chain[::-1]


def link_transform(urdf_xml: str, root: str, link: str) -> np.ndarray:
    """4x4 pose of ``link`` in ``root`` at zero joint angles (ValueError if not connected)."""
    T = np.eye(4)
    for j in joint_chain(urdf_xml, root, link):
        A = np.eye(4)
        A[:3, :3] = _rpy(*j["rpy"])
        A[:3, 3] = j["xyz"]
        T = T @ A
    return T


def joints(urdf_xml: str) -> list[dict]:
    """Every joint of the description: name, type, parent, child, xyz, rpy and axis (what
    robot_state_publisher turns into tf: fixed joints on /tf_static, the others on /tf)."""
    try:
        robot = ET.fromstring(urdf_xml)
    except ET.ParseError as e:
        raise ValueError(f"robot description is not valid XML: {e}") from None
    out = []
    for j in robot.findall("joint"):
        child, parent = j.find("child"), j.find("parent")
        if child is None or parent is None:
            raise ValueError(f"joint '{j.get('name')}' has no parent or child link")
        o, ax = j.find("origin"), j.find("axis")
        out.append({"name": j.get("name"), "type": j.get("type"), "parent": parent.get("link"),
                    "child": child.get("link"),
                    "xyz": [float(v) for v in (o.get("xyz", "0 0 0") if o is not None else "0 0 0").split()],
                    "rpy": [float(v) for v in (o.get("rpy", "0 0 0") if o is not None else "0 0 0").split()],
                    "axis": [float(v) for v in (ax.get("xyz", "1 0 0") if ax is not None else "1 0 0").split()]})
    return out
