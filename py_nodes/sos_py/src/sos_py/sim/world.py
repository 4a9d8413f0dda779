"""The simulated world: a TurtleBot 2 with a Kinect in an arena, rendered with PyBullet.

PyBullet runs in DIRECT mode with TinyRenderer (no GUI, no GPU) for the objects and the
furniture; the floor, walls and ceiling are rendered exactly by homography warps (planes.py)
and composited by depth. The base is kinematic (diff drive + 2-D contacts, kinematics.py).
Frames: world = odom at start; the camera is ``optical_from_base(mast_height, tilt)``.
"""
from __future__ import annotations

import logging
import math
import time
from dataclasses import dataclass

import cv2
import numpy as np

from sos_py.common.clock import ns_of_s, seconds_of_ns
from sos_py.common.camera import PinholeCamera, kinect, optical_from_base

from . import kinematics, meshes, sensor, textures
from ._pybullet import connect_direct
from ._pybullet import pybullet as p
from .arena import Arena, Furniture, PlacedObject
from .kinematics import BaseModel, OdomNoise
from .meshes import Part
from .objects import get_class
from .camera_model import CameraMotion, KinectRealism, frame_key
from .sensor import KinectModel

log = logging.getLogger("sos_py.sim")

# segmentation labels for what is not an object (objects carry their id > 0)
SEG_NOTHING, SEG_FLOOR, SEG_WALL, SEG_FURNITURE = 0, -1, -2, -3
NEAR, FAR = 0.02, 30.0
LIGHT_DIR = np.array([0.35, 0.25, 1.0]) / np.linalg.norm([0.35, 0.25, 1.0])
AMBIENT, DIFFUSE = 0.68, 0.34  # a room lit from everywhere: side faces are not dark


@dataclass
class Frame:
    """One rendered Kinect frame. depth is what the sensor reports (float32 m, NaN where there
    is no return); true_depth is the noiseless optical z (inf where nothing was hit)."""
    rgb: np.ndarray            # HxWx3 uint8
    depth: np.ndarray          # HxW float32, m, NaN = no return
    true_depth: np.ndarray     # HxW float32, m
    seg: np.ndarray            # HxW int32: object id > 0, 0 nothing, -1 floor, -2 wall, -3 furniture
    camera: PinholeCamera
    T_world_optical: np.ndarray
    T_world_base: np.ndarray
    stamp: float               # s, simulation time
    distortion: tuple = (0.0,) * 5  # plumb_bob D of rgb/depth/seg (camera_info.D); K is camera's

    def cloud(self) -> np.ndarray:
        """Organized XYZ (HxWx3 float32, optical frame) of the reported depth."""
        return sensor.organized_cloud(self.depth, self.camera)

    def cloud_xyzrgb(self) -> np.ndarray:
        """Organized XYZRGB structured array (PCL PointXYZRGB layout) of the reported depth."""
        return sensor.xyzrgb_cloud(self.depth, self.rgb, self.camera)

    def object_mask(self, oid: int) -> np.ndarray:
        return self.seg == oid


@dataclass
class TruthObject:
    id: int
    class_name: str
    x: float
    y: float
    z: float            # of the object frame origin (on the floor)
    yaw: float
    size: tuple         # bounding box (x, y, z) in the object frame, m
    role: str


@dataclass
class StepResult:
    pose: tuple
    v: float            # executed linear speed (0 after a contact)
    w: float
    bumped: str | None  # name of what the base touched
    ignored: bool = False


def _furniture_parts(f: Furniture) -> list[Part]:
    sx, sy, sz = f.size
    wood = ("solid", {"color": (0.55, 0.38, 0.22), "grain": 10})
    dark = ("solid", {"color": (0.35, 0.25, 0.18), "grain": 8})
    grey = ("solid", {"color": (0.6, 0.6, 0.62), "grain": 6})
    cloth = ("solid", {"color": (0.25, 0.3, 0.45), "grain": 14})
    if f.kind == "table":
        t = 0.04
        parts = [Part("box", (sx, sy, t), (0, 0, sz - t / 2), tex={"*": wood})]
        for dx in (-1, 1):
            for dy in (-1, 1):
                parts.append(Part("box", (0.05, 0.05, sz - t),
                                  (dx * (sx / 2 - 0.05), dy * (sy / 2 - 0.05), (sz - t) / 2),
                                  tex={"*": dark}))
        return parts
    if f.kind == "chair":
        parts = [Part("box", (sx, sy, 0.04), (0, 0, 0.45), tex={"*": wood}),
                 Part("box", (0.04, sy, 0.45), (-sx / 2 + 0.02, 0, 0.695), tex={"*": wood})]
        for dx in (-1, 1):
            for dy in (-1, 1):
                parts.append(Part("box", (0.035, 0.035, 0.43),
                                  (dx * (sx / 2 - 0.03), dy * (sy / 2 - 0.03), 0.215),
                                  tex={"*": dark}))
        return parts
    if f.kind == "sofa":
        return [Part("box", (sx, sy, 0.42), (0, 0, 0.21), tex={"*": cloth}),
                Part("box", (0.2, sy, sz - 0.42), (-sx / 2 + 0.1, 0, 0.42 + (sz - 0.42) / 2),
                     tex={"*": cloth}),
                Part("box", (sx, 0.18, 0.2), (0, sy / 2 - 0.09, 0.52), tex={"*": cloth}),
                Part("box", (sx, 0.18, 0.2), (0, -sy / 2 + 0.09, 0.52), tex={"*": cloth})]
    if f.kind == "shelf":
        parts = [Part("box", (sx, 0.02, sz), (0, sy / 2 - 0.01, sz / 2), tex={"*": wood}),
                 Part("box", (sx, 0.02, sz), (0, -sy / 2 + 0.01, sz / 2), tex={"*": wood}),
                 Part("box", (0.01, sy, sz), (-sx / 2 + 0.005, 0, sz / 2), tex={"*": dark})]
        for k in range(5):
            parts.append(Part("box", (sx, sy, 0.02), (0, 0, 0.05 + k * (sz - 0.1) / 4),
                              tex={"*": wood}))
        return parts
    # cabinet: a box with a plinth
    return [Part("box", (sx, sy, sz - 0.08), (0, 0, 0.08 + (sz - 0.08) / 2),
                 tex={"*": grey, "+x": ("stripes", {"colors": [(0.62, 0.62, 0.64)] * 9
                                                     + [(0.3, 0.3, 0.3)], "width": 8,
                                                     "vertical": True})}),
            Part("box", (sx - 0.04, sy - 0.04, 0.08), (0, 0, 0.04), tex={"*": dark})]


def _quat(yaw: float):
    return (0.0, 0.0, math.sin(yaw / 2), math.cos(yaw / 2))


class World:
    """An arena loaded into its own PyBullet DIRECT client, with a kinematic TurtleBot."""

    def __init__(self, arena: Arena, camera: PinholeCamera | None = None,
                 base: BaseModel | None = None, kinect_model: KinectModel | None = None,
                 odom_noise: OdomNoise | None = None, seed: int = 0, rgb_noise: float = 2.0,
                 sensor: KinectRealism | None = None):
        arena.validate()
        self.rgb_noise = float(rgb_noise)  # ideal camera: sigma of its pixel noise, 0-255 units
        # the realistic Kinect (kinect.yaml realism) or, when not enabled, the ideal camera
        self.sensor = sensor if sensor is not None else KinectRealism.from_yaml()
        self.seed = int(seed)
        self._kinect_cams: dict = {}
        self.sensor_ms = 0.0     # CPU ms the realistic camera (and highlights) took on the last frame
        self._lighting = None
        if self.sensor.enabled:   # rooms lit like rooms go with the realistic camera
            from . import lighting
            self._lighting = lighting.RoomLighting.from_yaml()
            self._lamps = lighting.lamps(arena.bounds, arena.wall_height, self._lighting,
                                         textures.stable_seed("lamps", arena.seed))
        self.arena = arena
        self.camera = camera or kinect()
        self.base = base or BaseModel.from_yaml()
        self.kinect = kinect_model or KinectModel.from_yaml()
        self.odom_noise = odom_noise if odom_noise is not None else OdomNoise()
        self.rng = np.random.default_rng(seed)     # odometry noise; sensor noise is per frame time
        self.time_ns = 0               # the clock, on ROS stamps' nanosecond grid (common.clock)
        self.time = 0.0
        self._pb = connect_direct()
        self._vis_cache: dict[str, tuple[int, int]] = {}
        self._bodies: dict[int, int] = {}         # object id -> body uid
        self._objects: dict[int, PlacedObject] = {}
        self._seg_lut: dict[int, int] = {}        # body uid -> seg label
        for f in arena.furniture:
            self._add_furniture(f)
        for o in arena.objects:
            self.add_object(o.class_name, o.x, o.y, o.yaw, role=o.role, oid=o.id)
        self._obstacles = arena.obstacles()
        self._planes = self._build_planes()
        self._shadows_dirty = False
        self.set_robot_pose(*arena.robot_start)
        self.T_base_optical = optical_from_base(self.base.mast_height, self.base.tilt_deg,
                                                self.base.camera_x)

    # ---- scene ---------------------------------------------------------------------------
    def close(self) -> None:
        if self._pb is not None:
            self._pb.disconnect()
            self._pb = None

    def __del__(self):
        try:
            self.close()
        except Exception:  # noqa: BLE001 - interpreter shutdown
            pass

    def _visual(self, key: str, parts, seed: int) -> tuple[int, int]:
        if key not in self._vis_cache:
            obj_path, png_path = _mesh_assets(key, parts, seed)
            vs = self._pb.createVisualShape(p.GEOM_MESH, fileName=str(obj_path))
            tex = self._pb.loadTexture(str(png_path))
            if vs < 0 or tex < 0:
                raise RuntimeError(f"PyBullet could not load {obj_path} / {png_path}")
            self._vis_cache[key] = (vs, tex)
        return self._vis_cache[key]

    def _body(self, vs: int, tex: int, x: float, y: float, yaw: float) -> int:
        uid = self._pb.createMultiBody(0.0, -1, vs, basePosition=[x, y, 0.0],
                                       baseOrientation=_quat(yaw))
        self._pb.changeVisualShape(uid, -1, textureUniqueId=tex, rgbaColor=[1, 1, 1, 1])
        return uid

    def _add_furniture(self, f: Furniture) -> None:
        parts = _furniture_parts(f)
        key = f"furniture_{f.kind}_{textures.stable_seed(repr(parts)):08x}"
        vs, tex = self._visual(key, parts, textures.stable_seed(f.kind))
        uid = self._body(vs, tex, f.x, f.y, f.yaw)
        self._seg_lut[uid] = SEG_FURNITURE

    def add_object(self, class_name: str, x: float, y: float, yaw: float = 0.0,
                   role: str = "clutter", oid: int | None = None) -> int:
        """Put an object of ``class_name`` on the floor; returns its id."""
        cls = get_class(class_name)
        if oid is None:
            oid = max(self._objects, default=0) + 1
        if oid in self._objects:
            raise ValueError(f"object id {oid} already exists")
        obj_path, png_path = cls.assets()
        key = f"object_{class_name}"
        if key not in self._vis_cache:
            vs = self._pb.createVisualShape(p.GEOM_MESH, fileName=str(obj_path))
            tex = self._pb.loadTexture(str(png_path))
            if vs < 0 or tex < 0:
                raise RuntimeError(f"PyBullet could not load {obj_path} / {png_path}")
            self._vis_cache[key] = (vs, tex)
        vs, tex = self._vis_cache[key]
        uid = self._body(vs, tex, x, y, yaw)
        self._bodies[oid] = uid
        self._objects[oid] = PlacedObject(oid, class_name, float(x), float(y), float(yaw), role)
        self._seg_lut[uid] = oid
        self._shadows_dirty = True
        return oid

    def move_object(self, oid: int, x: float, y: float, yaw: float) -> None:
        o = self._objects[oid]
        o.x, o.y, o.yaw = float(x), float(y), float(yaw)
        self._pb.resetBasePositionAndOrientation(self._bodies[oid], [x, y, 0.0], _quat(yaw))
        self._shadows_dirty = True

    def remove_object(self, oid: int) -> None:
        uid = self._bodies.pop(oid)
        self._objects.pop(oid)
        self._seg_lut.pop(uid, None)
        self._pb.removeBody(uid)
        self._shadows_dirty = True

    def object_truth(self) -> list[TruthObject]:
        out = []
        for oid, o in sorted(self._objects.items()):
            out.append(TruthObject(oid, o.class_name, o.x, o.y, 0.0, o.yaw,
                                   get_class(o.class_name).size, o.role))
        return out

    def _build_planes(self):
        from .planes import TexturedPlane
        a = self.arena
        x0, y0, x1, y1 = a.bounds
        W, H = a.room
        tile, metres = textures.floor_tile(a.floor_type, textures.stable_seed("floor", a.seed),
                                           room_like=self._lighting is not None)
        floor = TexturedPlane(np.array([x0, y0, 0.0]), np.array([1.0, 0, 0]), np.array([0, 1.0, 0]),
                              W, H, tile, metres / tile.shape[1], SEG_FLOOR,
                              shade=AMBIENT + DIFFUSE * LIGHT_DIR[2],
                              lightmap=self._floor_lightmap())
        wall_tex = textures.wall_texture(textures.stable_seed("wall", a.seed), 256, 640)
        wh = a.wall_height
        mpp = wh / wall_tex.shape[0]
        planes = [floor]
        corners = [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]
        for i in range(4):
            (ax, ay), (bx, by) = corners[i], corners[(i + 1) % 4]
            L = math.hypot(bx - ax, by - ay)
            e_u = np.array([(bx - ax) / L, (by - ay) / L, 0.0])
            inward = np.array([-e_u[1], e_u[0], 0.0])
            shade = AMBIENT + DIFFUSE * max(0.0, float(inward @ LIGHT_DIR))
            planes.append(TexturedPlane(np.array([ax, ay, wh]), e_u, np.array([0, 0, -1.0]), L, wh,
                                        wall_tex, mpp, SEG_WALL, shade=shade, max_level=2))
        ceil_tex = textures.solid(64, 64, (0.95, 0.95, 0.93), np.random.default_rng(a.seed), 2)
        planes.append(TexturedPlane(np.array([x0, y0, wh]), np.array([1.0, 0, 0]),
                                    np.array([0, 1.0, 0]), W, H, ceil_tex, 0.05, SEG_WALL,
                                    shade=0.8, max_level=1))
        from .planes import PlaneRenderer
        return PlaneRenderer(planes)

    def _floor_lightmap(self, m_per_px: float = 0.02) -> np.ndarray:
        """Soft contact shadows under objects and furniture and a gentle light gradient; with
        the realistic camera, the lamps' pools of light and soft shadows (lighting.py)."""
        if self._lighting is not None:
            return self._lamp_lightmap(m_per_px)
        a = self.arena
        x0, y0, _, _ = a.bounds
        W, H = a.room
        w, h = int(W / m_per_px), int(H / m_per_px)
        rng = np.random.default_rng(textures.stable_seed("light", a.seed))
        lm = np.ones((h, w), np.float32)
        lm *= (1.0 + 0.08 * textures.smooth_noise(h, w, 120, rng)).astype(np.float32)
        occl = np.zeros((h, w), np.float32)

        def blob(x, y, yaw, hx, hy, strength):
            c = ((x - x0) / m_per_px, (y - y0) / m_per_px)
            box = cv2.boxPoints((c, (2 * hx / m_per_px, 2 * hy / m_per_px), math.degrees(yaw)))
            cv2.fillConvexPoly(occl, np.round(box).astype(np.int32), strength)

        for f in a.furniture:
            blob(f.x, f.y, f.yaw, f.size[0] / 2, f.size[1] / 2, 0.35 if f.kind != "table" else 0.2)
        occl_f = cv2.GaussianBlur(occl, (0, 0), 0.15 / m_per_px)
        occl[:] = 0
        for o in self._objects.values():
            sx, sy, _ = get_class(o.class_name).size
            blob(o.x, o.y, o.yaw, sx / 2 + 0.01, sy / 2 + 0.01, 0.45)
        occl_o = cv2.GaussianBlur(occl, (0, 0), 1.0)
        lm *= (1.0 - np.maximum(occl_f, occl_o))
        return lm

    def _lamp_lightmap(self, m_per_px: float) -> np.ndarray:
        from . import lighting
        casters = [(f.x, f.y, f.yaw, f.size[0], f.size[1], f.size[2], 0.35 if f.kind == "table" else 0.8)
                   for f in self.arena.furniture]
        for o in self._objects.values():
            sx, sy, sz = get_class(o.class_name).size
            casters.append((o.x, o.y, o.yaw, sx + 0.01, sy + 0.01, sz, 0.8))
        return lighting.floor_light(self.arena.bounds, self._lamps, casters, self._lighting, m_per_px)

    def _highlights(self, rgb: np.ndarray, seg: np.ndarray, cam: PinholeCamera, T: np.ndarray) -> None:
        """Add the lamps' highlights to the floor's pixels of ``rgb`` in place (glossy floors)."""
        from . import lighting
        strength, shininess = self._lighting.gloss.get(self.arena.floor_type, (0.0, 1.0))
        hl = lighting.floor_highlights(cam, T, self._lamps, strength, shininess)
        if hl is not None:
            cv2.add(rgb, hl, dst=rgb, mask=(seg == SEG_FLOOR).view(np.uint8))

    # ---- robot ---------------------------------------------------------------------------
    def set_robot_pose(self, x: float, y: float, yaw: float, reset_odom: bool = True) -> None:
        """Teleport the robot (truth); by default odometry is reset to the same pose."""
        if not all(math.isfinite(v) for v in (x, y, yaw)):
            raise ValueError(f"robot pose must be finite, got {(x, y, yaw)}")
        self._pose = (float(x), float(y), kinematics.wrap_angle(float(yaw)))
        if reset_odom:
            self._odom = self._pose
        self._vel = (0.0, 0.0)

    def robot_pose(self) -> tuple[float, float, float]:
        """True (x, y, yaw) in the world frame."""
        return self._pose

    def odom_pose(self) -> tuple[float, float, float]:
        """Dead-reckoned (x, y, yaw) in the odom frame (= world at start), with drift."""
        return self._odom

    def velocity(self) -> tuple[float, float]:
        """Executed (v, w) of the last step."""
        return self._vel

    def step(self, v: float, w: float, dt: float) -> StepResult:
        """Drive with (v m/s, w rad/s) for dt s (clamped to the base limits); stops on contact.

        A NaN/inf command is ignored (the base stops) with a warning. Time advances by dt.
        """
        if not (math.isfinite(dt) and dt >= 0):
            raise ValueError(f"dt must be finite and >= 0, got {dt}")
        ignored = False
        if not (math.isfinite(v) and math.isfinite(w)):
            log.warning("ignoring non-finite velocity command v=%s w=%s", v, w)
            v, w, ignored = 0.0, 0.0, True
        v, w = kinematics.clamp_command(v, w, self.base.max_linear, self.base.max_angular)
        pose, dist, turned, hit = kinematics.move_with_contacts(
            self._pose, v, w, dt, self.base.radius, self._obstacles)
        self._pose = pose
        self._odom = kinematics.odom_update(self._odom, dist, turned, self.odom_noise, self.rng)
        self.time_ns += ns_of_s(dt)
        self.time = seconds_of_ns(self.time_ns)
        if hit is not None:
            self._vel = (0.0, 0.0)
        else:
            self._vel = (v, w)
        return StepResult(pose, self._vel[0], self._vel[1], hit.name if hit else None, ignored)

    def T_world_base(self) -> np.ndarray:
        return kinematics.pose_matrix(*self._pose)

    def T_world_optical(self) -> np.ndarray:
        return self.T_world_base() @ self.T_base_optical

    # ---- rendering -----------------------------------------------------------------------
    def render(self, T_world_optical: np.ndarray | None = None,
               camera: PinholeCamera | None = None, noise: bool = True,
               motion: CameraMotion | None = None) -> Frame:
        """Render the Kinect at the robot's camera (or at ``T_world_optical``).

        With ``self.sensor.enabled`` (kinect.yaml realism) the frame goes through the realistic
        Kinect (kinect_camera.py), moving with ``motion`` (default: the base's last executed
        velocity at the robot's camera, none at a given pose); otherwise, and with
        ``noise=False``, the ideal camera. ``noise=False`` gives the noiseless pinhole frame.
        """
        cam = camera or self.camera
        T = self.T_world_optical() if T_world_optical is None else np.asarray(T_world_optical)
        rgb, z, seg = self._render_pinhole(cam, T)
        t0 = time.thread_time()
        if self._lighting is not None:
            self._highlights(rgb, seg, cam, T)
        if noise and self.sensor.enabled:
            if motion is None:
                motion = (CameraMotion.of_base(*self._vel, self.T_base_optical)
                          if T_world_optical is None else CameraMotion())
            sf = self._kinect_camera(cam).process(rgb, z, seg, self.time, motion, self._materials())
            self.sensor_ms = 1000.0 * (time.thread_time() - t0)   # highlights + camera model
            return Frame(sf.rgb, sf.depth, sf.true_depth, sf.seg, cam, T, self.T_world_base(),
                         self.time, tuple(float(v) for v in self.sensor.D))
        self.sensor_ms = 0.0
        # sensor noise drawn from the frame's time, not from a shared stream: a frame is the same
        # whoever renders it and however many frames were rendered before (the lockstep ports
        # render on demand, the simulator node every tick)
        rng = np.random.default_rng([self.seed, frame_key(self.time)])
        if noise and self.rgb_noise > 0:
            rgb = cv2.add(rgb, self._rgb_noise_sample(rgb.shape, rng), dtype=cv2.CV_8U)
        depth = sensor.kinect_depth(z, self.kinect, rng) if noise else np.where(
            (z >= self.kinect.depth_min) & (z <= self.kinect.depth_max), z, np.nan).astype(np.float32)
        return Frame(rgb, depth, z, seg, cam, T, self.T_world_base(), self.time)

    def _render_pinhole(self, cam: PinholeCamera, T: np.ndarray):
        """The ideal pinhole frame: planes by homography, objects and furniture by TinyRenderer,
        composited by depth. Returns (rgb uint8, optical z float32 with inf = nothing, labels)."""
        view = sensor.gl_list(sensor.gl_view(T))
        proj = sensor.gl_list(sensor.gl_projection(cam, NEAR, FAR))
        _, _, rgba, dbuf, segb = self._pb.getCameraImage(
            cam.width, cam.height, view, proj, renderer=p.ER_TINY_RENDERER, shadow=0,
            lightDirection=list(LIGHT_DIR * 10.0), lightColor=[1, 1, 1],
            lightAmbientCoeff=AMBIENT, lightDiffuseCoeff=DIFFUSE, lightSpecularCoeff=0.05)
        rgba = np.asarray(rgba, np.uint8).reshape(cam.height, cam.width, 4)
        z_obj = sensor.depth_from_buffer(np.asarray(dbuf, np.float32).reshape(cam.height, cam.width),
                                         NEAR, FAR)
        segb = np.asarray(segb, np.int32).reshape(cam.height, cam.width)
        if self._shadows_dirty:  # objects moved: redo their contact shadows on the floor
            self._planes.planes[0].lightmap = self._floor_lightmap()
            self._shadows_dirty = False
        rgb, z, seg = self._planes.render(cam, T)
        front = z_obj < z
        rgb[front] = rgba[..., :3][front]
        z[front] = z_obj[front]
        if self._seg_lut:
            lut_keys = np.fromiter(self._seg_lut.keys(), int)
            lut = np.zeros(int(lut_keys.max()) + 2, np.int32)
            for uid, lab in self._seg_lut.items():
                lut[uid] = lab
            sb = segb[front]
            ok = (sb >= 0) & (sb < len(lut))
            labs = np.zeros(sb.shape, np.int32)
            labs[ok] = lut[sb[ok]]
            seg[front] = labs
        return rgb, z, seg

    def _kinect_camera(self, cam: PinholeCamera):
        """The realistic Kinect of this world for ``cam`` (one per resolution, made on first use)."""
        from .kinect_camera import KinectCamera
        if cam not in self._kinect_cams:
            self._kinect_cams[cam] = KinectCamera(cam, self.sensor, self.kinect.depth_min,
                                                  self.kinect.depth_max, self.seed, self.kinect.rate)
        return self._kinect_cams[cam]

    def _materials(self) -> dict:
        """IR (albedo, gloss) per segmentation label: the floor's type, walls, furniture, objects."""
        d = self.sensor.depth
        lut = {SEG_FLOOR: d.material(textures.FLOOR_MATERIAL[self.arena.floor_type]),
               SEG_WALL: d.material("matte"), SEG_FURNITURE: d.material("varnished")}
        for oid, o in self._objects.items():
            lut[oid] = d.material(get_class(o.class_name).material)
        return lut

    def _rgb_noise_sample(self, shape, rng) -> np.ndarray:
        """Pixel noise for one frame: a random window of a few pre-drawn noise images (a fresh
        Gaussian draw per frame would cost more than the rest of the colour pipeline)."""
        H, W, C = shape
        bank = getattr(self, "_noise_bank", None)
        if bank is None or bank.shape[1] < H + 32 or bank.shape[2] < W + 32:
            bank = np.empty((4, H + 32, W + 32, C), np.int16)
            for b in bank:
                cv2.randn(b, 0, self.rgb_noise)
            self._noise_bank = bank
        k, dy, dx = rng.integers(0, 4), rng.integers(0, 32), rng.integers(0, 32)
        return bank[k, dy:dy + H, dx:dx + W]

    def topview(self, m_per_px: float = 0.02, labels: bool = True) -> np.ndarray:
        """A labelled map of the arena (RGB), x to the right, y up; for pictures and reports."""
        from .topview import draw_topview
        return draw_topview(self.arena, self.object_truth(), self._pose, m_per_px, labels)


_MESH_CACHE: dict[str, tuple] = {}


def _mesh_assets(key: str, parts, seed: int):
    if key in _MESH_CACHE:
        return _MESH_CACHE[key]
    d = textures.cache_dir() / "furniture"
    obj, png = d / f"{key}.obj", d / f"{key}.png"
    if not (obj.exists() and png.exists()):
        text, atlas = meshes.build_mesh(parts, seed, atlas_px=512)
        d.mkdir(parents=True, exist_ok=True)
        textures.write_png(png, atlas)
        tmp = obj.with_suffix(".tmp")
        tmp.write_text(text)
        tmp.replace(obj)
    _MESH_CACHE[key] = (obj, png)
    return obj, png


# ---- training views ----------------------------------------------------------------------
_STAGES: dict[tuple, World] = {}
STAGE_MAX_DISTANCE = 14.0  # m; the camera must stay inside the stage room


def _stage(floor_type: str, realistic: bool | None = None) -> World:
    """An empty 30 x 30 m room per floor type and camera (``realistic`` None: kinect.yaml's
    realism), reused by every render_object_view call."""
    sensor = KinectRealism.from_yaml(realistic)
    key = (floor_type, sensor.enabled)
    if key not in _STAGES:
        from .arena import empty_arena
        _STAGES[key] = World(empty_arena(room=(30.0, 30.0), origin=(-15.0, -15.0),
                                         floor_type=floor_type), seed=0, sensor=sensor)
    return _STAGES[key]


def camera_pose_looking(target, distance: float, azimuth: float, height: float,
                        tilt_deg: float | None = None) -> np.ndarray:
    """T_world_optical of a camera at horizontal ``distance`` from ``target`` (x, y, z) in the
    direction ``azimuth`` (rad, world), ``height`` above the floor, facing the target; pitched
    down by ``tilt_deg`` or, when None, aimed at the target."""
    tx, ty, tz = target
    cx, cy = tx + distance * math.cos(azimuth), ty + distance * math.sin(azimuth)
    yaw = azimuth + math.pi
    tilt = math.degrees(math.atan2(height - tz, distance)) if tilt_deg is None else tilt_deg
    T_base = kinematics.pose_matrix(cx, cy, yaw)
    return T_base @ optical_from_base(height, tilt, 0.0)


def render_object_view(class_name: str, distance: float, azimuth_deg: float,
                       camera_height: float | None = None, tilt_deg: float | None = None,
                       yaw_deg: float = 0.0, resolution=(640, 480), look_at: bool = False,
                       floor_type: str | None = None, noise: bool = True,
                       realistic: bool | None = None) -> Frame:
    """One object alone on the floor seen from ``distance`` m (horizontal, camera to object
    centre) at ``azimuth_deg`` in the *object* frame (0 = facing its front/label, 90 = its +y
    side). The camera is at ``camera_height`` (default the mast) with the robot's tilt, or aimed
    at the object when ``look_at``. The object's id in ``Frame.seg`` is 1. ``realistic``
    chooses the camera (None: kinect.yaml's realism); the realistic one is static here.
    """
    cls = get_class(class_name)
    if not (math.isfinite(distance) and 0 < distance <= STAGE_MAX_DISTANCE):
        raise ValueError(f"distance must be in (0, {STAGE_MAX_DISTANCE}] m, got {distance}")
    if floor_type is not None and floor_type not in textures.FLOOR_TYPES:
        raise ValueError(f"unknown floor type '{floor_type}'; known: "
                         f"{', '.join(textures.FLOOR_TYPES)}")
    st = _stage(floor_type or "wood", realistic)
    yaw = math.radians(yaw_deg)
    held = list(st._objects.values())
    # views of one object from many sides: keep it on the stage, so its shadows in the floor's
    # light map (4 s with the lamps of a 30 m room) are made once
    if not (len(held) == 1 and held[0].id == 1 and held[0].class_name == class_name
            and held[0].yaw == yaw):
        for oid in list(st._objects):
            st.remove_object(oid)
        st.add_object(class_name, 0.0, 0.0, yaw, oid=1)
    h = st.base.mast_height if camera_height is None else float(camera_height)
    tilt = None if look_at else (st.base.tilt_deg if tilt_deg is None else float(tilt_deg))
    target = (0.0, 0.0, cls.size[2] / 2)
    T = camera_pose_looking(target, distance, yaw + math.radians(azimuth_deg), h, tilt)
    w, hh = int(resolution[0]), int(resolution[1])
    base_cam = st.camera
    cam = PinholeCamera(w, hh, base_cam.fx * w / base_cam.width, base_cam.fy * hh / base_cam.height,
                        (base_cam.cx + 0.5) * w / base_cam.width - 0.5,
                        (base_cam.cy + 0.5) * hh / base_cam.height - 0.5)
    return st.render(T, cam, noise=noise)
