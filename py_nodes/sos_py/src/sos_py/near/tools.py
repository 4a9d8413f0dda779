"""Locate and run the C++ tools of sos_cpp (sos_clusters, sos_near_train, sos_near_bench)."""
from __future__ import annotations

import json
import os
import subprocess
from pathlib import Path

from sos_py.common.config import workspace_root


class ToolError(RuntimeError):
    """A C++ tool is missing or failed; the message is one sentence for the user."""


def tool_path(name: str) -> Path:
    """``$SOS_CPP_BIN/name`` if set, else ``<workspace>/devel/lib/sos_cpp/name``, else
    ``lib/sos_cpp/name`` of a sourced workspace (CMAKE_PREFIX_PATH: devel or install space)."""
    env = os.environ.get("SOS_CPP_BIN")
    candidates = [Path(env) / name] if env else []
    try:
        candidates.append(workspace_root() / "devel" / "lib" / "sos_cpp" / name)
    except RuntimeError:
        pass
    candidates += [Path(p) / "lib" / "sos_cpp" / name
                   for p in os.environ.get("CMAKE_PREFIX_PATH", "").split(os.pathsep) if p]
    for c in candidates:
        if c.is_file() and os.access(c, os.X_OK):
            return c
    where = ", ".join(str(c) for c in candidates) or "devel/lib/sos_cpp"
    raise ToolError(f"the C++ tool {name} is not built (looked in {where}); run ./sos setup")


def run_tool(name: str, args: list[str], json_out: Path | None = None,
             quiet: bool = False) -> dict | None:
    """Run a tool; return the JSON it wrote to ``json_out`` (if given). Raises ToolError with the
    tool's own error line when it fails."""
    cmd = [str(tool_path(name))] + [str(a) for a in args]
    if json_out is not None:
        cmd += ["--json", str(json_out)]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if proc.returncode != 0:
        lines = [ln for ln in proc.stderr.strip().splitlines() if ln.strip()]
        # the tool's own sentence (it names the file), not a library's chatter before it
        own = [ln for ln in lines if ln.startswith(f"{name}:")]
        msg = (own or lines or [f"{name} exited with status {proc.returncode}"])[0]
        raise ToolError(msg)
    if not quiet and proc.stdout.strip() and json_out is None:
        print(proc.stdout.strip())
    if json_out is not None:
        with open(json_out) as f:
            return json.load(f)
    return None
