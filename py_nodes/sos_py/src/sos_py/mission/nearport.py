"""The mission's near recognizer on the C++ one (sos_cpp ``sos_near_classify --serve``): PCL
floor-plane removal, Euclidean clustering, the cluster nearest the expected position, ICP
registration of the approach frames, PFHRGB bag of words + SVM (002 III-C-1, 001 III-E) -- what
the ``near_recognizer`` node does with an ROI, on the simulator's frames.

No ground truth: each frame's points within ``crop_m`` (horizontally) of the blob's estimated
map position, floor included, are written as a PCD in the camera optical frame with the camera
pose in VIEWPOINT (as the training views of ``sos_py.near.views``); the tool removes the floor
and takes the cluster nearest the position, within ``roi_m`` (far positions are 20-40 cm off).
One tool process per port keeps the model loaded."""
from __future__ import annotations

import json
import os
import shutil
import subprocess
import tempfile
import weakref
from pathlib import Path

import numpy as np

from .model import Recognition
from .simports import PortError

TOOL = "sos_near_classify"


class NearPortError(PortError):
    """The C++ recognizer is not built, its model is missing or broken, or the tool failed."""


def default_model() -> Path:
    """$SOS_NEAR_MODEL, else the committed library model (cpp_nodes/sos_cpp/models/near_library)."""
    env = os.environ.get("SOS_NEAR_MODEL")
    if env:
        return Path(env)
    from sos_py.common.config import workspace_root
    return workspace_root() / "cpp_nodes" / "sos_cpp" / "models" / "near_library"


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
    """``recognize(frames, xy) -> Recognition`` with ``frames`` = [(sim Frame, T_map_optical)]."""

    def __init__(self, model_dir=None, crop_m: float = 0.7, roi_m: float = 0.45,
                 max_z: float = 0.8, min_points: int = 200, threads: int = 1):
        from sos_py.near.tools import ToolError, tool_path
        try:
            tool = tool_path(TOOL)
        except ToolError as e:
            raise NearPortError(str(e)) from None
        self.model = Path(model_dir) if model_dir else default_model()
        if not (self.model / "classifier.yaml").is_file() or not (self.model / "vocabulary.yaml").is_file():
            raise NearPortError(f"no near recognizer model in {self.model} (vocabulary.yaml + classifier.yaml; "
                                f"./sos train near, or set SOS_NEAR_MODEL)")
        self.crop_m, self.roi_m, self.max_z, self.min_points = crop_m, roi_m, max_z, min_points
        self.tool = str(tool)
        self.work = Path(tempfile.mkdtemp(prefix="sos_nearport_"))
        # stderr to a file: PCL's warnings (e.g. ICP on a few points) must not fill a pipe
        self._stderr = open(self.work / "stderr.log", "w+")
        self.proc = subprocess.Popen([self.tool, "--model", str(self.model), "--serve",
                                      "--threads", str(int(threads))],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE, stderr=self._stderr,
                                     text=True, bufsize=1)
        self._finalizer = weakref.finalize(self, _shutdown, self.proc, self._stderr, str(self.work))
        self.classes: list[str] = []
        self.ms: list[float] = []          # tool time per recognition (segmentation to SVM)
        # a request without frames: answered with an error once the model is loaded, or the
        # tool exits with the model's problem
        ans = self._ask("0,0,0,1")
        if "error" not in ans:
            raise NearPortError(f"{TOOL}: unexpected answer to a probe: {ans}")

    def _ask(self, line: str) -> dict:
        try:
            self.proc.stdin.write(line + "\n")
            self.proc.stdin.flush()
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

    def crop(self, frame, T_map_optical, xy):
        """Optical-frame points and colours within ``crop_m`` of ``xy`` (map frame, horizontal),
        below ``max_z``, floor included; and how many of them stand above the floor near ``xy``."""
        cloud = frame.cloud().reshape(-1, 3)
        rgb = frame.rgb.reshape(-1, 3)
        T = np.asarray(T_map_optical, float)
        ok = np.isfinite(cloud).all(axis=1)
        c, col = cloud[ok], rgb[ok]
        W = c @ T[:3, :3].T + T[:3, 3]
        d = np.hypot(W[:, 0] - xy[0], W[:, 1] - xy[1])
        sel = (d <= self.crop_m) & (W[:, 2] < self.max_z)
        above = int(((d <= self.roi_m) & (W[:, 2] > 0.015) & (W[:, 2] < self.max_z)).sum())
        return c[sel], col[sel], above

    def recognize(self, frames, xy) -> Recognition:
        from sos_py.near.pcd import write_pcd
        files, above = [], 0
        for k, (frame, T) in enumerate(frames):
            pts, col, n_above = self.crop(frame, T, xy)
            above += n_above
            if len(pts) < self.min_points:
                continue                   # the position is out of view in this frame
            path = self.work / f"frame_{k}.pcd"
            write_pcd(path, pts, col, T)
            files.append(str(path))
        where = f"({xy[0]:.2f}, {xy[1]:.2f})"
        if not files:
            return Recognition(None, 0.0, {}, 0, len(frames), None,
                               f"no depth within {self.crop_m:.2f} m of {where} in {len(frames)} frame(s)")
        try:
            ans = self._ask(f"{xy[0]:.4f},{xy[1]:.4f},0,{self.roi_m} " + " ".join(files))
        finally:
            for f in files:
                Path(f).unlink(missing_ok=True)
        if "error" in ans:
            raise NearPortError(f"{TOOL}: {ans['error']}")
        self.classes = ans.get("classes", self.classes)
        if ans.get("ms") is not None:
            self.ms.append(float(ans["ms"]))
        if ans.get("predicted") is None:
            # nothing clustered there: say how many above-floor returns there were (0 = empty)
            return Recognition(None, 0.0, {}, above if ans.get("n_points", 0) == 0 else int(ans["n_points"]),
                               len(frames), None, ans.get("message", "no object") + f" ({above} returns above "
                               f"the floor within {self.roi_m:.2f} m)")
        probs = {c: float(p) for c, p in zip(self.classes, ans["probabilities"])}
        cen = ans["centroid"]
        return Recognition(ans["predicted"], float(ans["probability"]), probs, int(ans["n_points"]),
                           int(ans["frames_used"]), (float(cen[0]), float(cen[1])))

    def close(self) -> None:
        self._finalizer()
