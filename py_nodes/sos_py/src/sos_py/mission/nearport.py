"""The mission's near recognizer on the C++ one (sos_cpp ``sos_near_classify --serve``): the
``near_recognizer`` node's NearPipeline (crop around the target, PCL floor-plane removal,
Euclidean clusters of small objects, the one nearest the expected position, ICP over the
approach frames, PFHRGB bag of words + SVM over every model class; 002 III-C-1, 001 III-E) with
the node's parameters (``config/near_recognizer.yaml``), on the simulator's frames.

No ground truth and no processing here: each frame goes whole through the pipe (x y z in the
camera optical frame, colours, the camera pose in the map frame), and the answer is
read by ``sos_py.near.answer.recognition``, as the executive reads the node's. One tool process
per port keeps the model loaded."""
from __future__ import annotations

import json
import shutil
import subprocess
import tempfile
import weakref
from pathlib import Path

import numpy as np

from sos_py.near.answer import recognition

from .model import Recognition
from .simports import PortError

TOOL = "sos_near_classify"


class NearPortError(PortError):
    """The C++ recognizer is not built, its model is missing or broken, or the tool failed."""


def default_model() -> Path:
    """$SOS_NEAR_MODEL, else the catalogue's model when objects were enrolled, else the committed
    library model (cpp_nodes/sos_cpp/models/near_library): ``models.resolve_near``."""
    from .models import resolve_near
    return resolve_near().path


def pose_text(T) -> str:
    """A 4 x 4 pose as the tool reads a frame's: "tx ty tz qw qx qy qz" at full precision (as a
    node gets it from tf; a PCD's VIEWPOINT would round it to 6 and 8 decimals)."""
    from sos_py.near.pcd import rotation_to_quaternion
    T = np.asarray(T, float)
    return " ".join(repr(float(v)) for v in (*T[:3, 3], *rotation_to_quaternion(T[:3, :3])))


def _shutdown(proc, stderr, work):
    try:
        if proc.poll() is None:
            proc.stdin.write("\n")
            proc.stdin.close()
            proc.wait(timeout=5)
    except Exception:  # noqa: BLE001 - at exit a dead tool is fine; kill what is left
        if proc.poll() is None:
            proc.kill()
    stderr.close()
    shutil.rmtree(work, ignore_errors=True)


class NearPort:
    """``recognize(frames, xy) -> Recognition``; ``frames`` = [(cloud_sensor H x W x 3 float32,
    rgb H x W x 3 uint8, T_map_sensor 4 x 4)], or [(sim Frame, T_map_optical)].

    ``params``: a near_recognizer.yaml (default: the sos_cpp package's, found by the tool)."""

    def __init__(self, model_dir=None, params=None, threads: int = 1):
        from sos_py.near.tools import ToolError, tool_path
        try:
            tool = tool_path(TOOL)
        except ToolError as e:
            raise NearPortError(str(e)) from None
        self.model = Path(model_dir) if model_dir else default_model()
        if not (self.model / "classifier.yaml").is_file() or not (self.model / "vocabulary.yaml").is_file():
            raise NearPortError(f"no near recognizer model in {self.model} (vocabulary.yaml + classifier.yaml; "
                                f"./sos train near, or set SOS_NEAR_MODEL)")
        self.tool = str(tool)
        self.work = Path(tempfile.mkdtemp(prefix="sos_nearport_"))
        # stderr to a file: PCL's warnings (e.g. ICP on a few points) must not fill a pipe
        self._stderr = open(self.work / "stderr.log", "w+")
        cmd = [self.tool, "--model", str(self.model), "--serve", "--threads", str(int(threads))]
        if params is not None:
            cmd += ["--params", str(params)]
        self.proc = subprocess.Popen(cmd, stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr,
                                     text=True, bufsize=1)
        self._finalizer = weakref.finalize(self, _shutdown, self.proc, self._stderr, str(self.work))
        self.classes: list[str] = []
        self.ms: list[float] = []          # tool time per recognition (crop to SVM)
        # a request without frames: answered with an error once the model and the parameters
        # are loaded, or the tool exits with their problem
        ans = self._ask("0,0,0")
        if "error" not in ans:
            raise NearPortError(f"{TOOL}: unexpected answer to a probe: {ans}")

    def _ask(self, line: str, payload: bytes = b"") -> dict:
        try:
            self.proc.stdin.write(line + "\n")
            self.proc.stdin.flush()
            if payload:
                self.proc.stdin.buffer.write(payload)
                self.proc.stdin.buffer.flush()
            out = self.proc.stdout.readline()
            while out and not out.startswith("{"):   # a library's chatter, not an answer
                out = self.proc.stdout.readline()
        except (BrokenPipeError, OSError):
            out = ""
        if not out:
            self.proc.wait(timeout=5)
            self._stderr.seek(0)
            err = [ln for ln in self._stderr.read().splitlines() if ln.strip() and not ln.startswith("[pcl")]
            raise NearPortError(err[-1] if err else f"{TOOL} exited with status {self.proc.returncode}")
        try:
            return json.loads(out)
        except ValueError:
            raise NearPortError(f"{TOOL}: unreadable answer {out[:80]!r}") from None

    def recognize(self, frames, xy) -> Recognition:
        parts = []
        for fr in frames:
            cloud, rgb, T = (fr[0].cloud(), fr[0].rgb, fr[1]) if len(fr) == 2 else fr
            xyz = np.ascontiguousarray(cloud, np.float32).reshape(-1, 3)
            col = np.ascontiguousarray(rgb, np.uint8).reshape(-1, 3)
            if len(xyz) != len(col):
                raise NearPortError(f"a frame of {len(xyz)} points has {len(col)} colours")
            h, w = cloud.shape[:2] if np.ndim(cloud) == 3 else (1, len(xyz))
            parts += [f"{w} {h} {pose_text(T)}\n".encode(), xyz.tobytes(), col.tobytes()]
        ans = self._ask(f"{xy[0]:.4f},{xy[1]:.4f},0 @{len(frames)}", b"".join(parts))
        if ans.get("status") == "error":
            raise NearPortError(f"{TOOL}: {ans['error']}")
        self.classes = ans.get("classes", self.classes)
        if ans.get("ms") is not None:
            self.ms.append(float(ans["ms"]))
        return recognition(ans["status"], self.classes, ans.get("probabilities", []), ans.get("n_points", 0),
                           ans.get("n_returns", 0), ans.get("frames_used", 0), len(frames), ans.get("centroid"),
                           ans.get("message", ""))

    def close(self) -> None:
        self._finalizer()
