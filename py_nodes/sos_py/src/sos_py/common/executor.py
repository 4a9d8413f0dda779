"""Trial-level work (missions, VOP classes, benchmark parts) on Dask, one fresh process per task.

Every command whose work splits into independent tasks submits them here::

    tasks = [Task(key, "sos_py.mission.bench:trial_task", {"seed": 1, ...}), ...]
    with Executor(jobs=2, scheduler=None) as ex:
        for task, result in ex.as_completed(tasks, desc="missions"):
            ...                                   # merged and written as they arrive

A task names a function by ``module:function``; it takes JSON-able keyword arguments and returns
a JSON-able dict. It always runs in a **fresh Python process** (``python -m
sos_py.common.executor IN.json OUT.json``), so nothing of one task (module state, PyBullet, the
C++ tool servers) reaches the next, and a trial reruns alike on its own. Who starts those
processes:

* ``jobs == 1`` and no scheduler: this process, one task after another (no cluster, no Dask);
* ``jobs > 1``: a Dask ``LocalCluster`` of ``jobs`` single-threaded worker processes;
* ``scheduler="tcp://HOST:8786"``: the workers of an external cluster (``dask scheduler`` /
  ``dask worker`` on machines with the workspace built and its devel space sourced; the top
  README says how). Each worker runs the task with its own workspace's ``.venv/bin/python``.

A task that raises returns ``{"error": "Type: message"}`` (its traceback in ``"traceback"``);
a process that dies returns an error naming its exit status and last output lines. Nothing is
retried: the errors a retry could fix (a lost worker) are Dask's to handle, and it does.
"""
from __future__ import annotations

import importlib
import json
import os
import subprocess
import sys
import tempfile
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Iterable, Iterator

# one core per task: BLAS/OpenMP threads of one task must not compete with the next worker's
_ONE_THREAD = {k: "1" for k in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")}


@dataclass
class Task:
    key: str                       # unique within a run: for --resume and the progress lines
    fn: str                        # "module:function", importable where the task runs
    args: dict = field(default_factory=dict)


class ExecutorError(RuntimeError):
    """The cluster cannot be reached or started (the message says which and why)."""


def add_arguments(parser, jobs: int = 1) -> None:
    """``--jobs`` and ``--scheduler``, the same on every command that uses the executor."""
    parser.add_argument("--jobs", type=int, default=jobs,
                        help=f"parallel worker processes on this machine (default {jobs}; 1 = no cluster)")
    parser.add_argument("--scheduler", default=None, metavar="tcp://HOST:8786",
                        help="submit the tasks to this Dask scheduler instead of a local cluster")


def check_arguments(args) -> str | None:
    """A one-line error for bad --jobs/--scheduler, or None."""
    if args.jobs < 1:
        return f"--jobs must be >= 1, got {args.jobs}"
    if args.scheduler is not None and "://" not in args.scheduler:
        return f"--scheduler must be an address like tcp://HOST:8786, got {args.scheduler!r}"
    return None


# ----------------------------------------------------------------------------- one task
def _python() -> str:
    """The workspace's .venv python (a worker started with Debian's python3 still runs tasks
    with the project's packages), else this interpreter."""
    from .config import workspace_root
    try:
        venv = workspace_root() / ".venv" / "bin" / "python"
    except RuntimeError:
        return sys.executable
    return str(venv) if venv.exists() else sys.executable


# Dask's nanny sets MALLOC_TRIM_THRESHOLD_=65536 for its workers; inherited by a task, it
# switches off glibc's dynamic mmap threshold, so every image-sized array is mmapped and
# page-faulted afresh: a mission ran 2.1x slower on a worker than on its own (81 s vs 38 s).
_NOT_INHERITED = ("MALLOC_TRIM_THRESHOLD_",)


def _child_env() -> dict:
    env = dict(os.environ)
    if env.get("DASK_PARENT"):              # only a worker's settings, not the user's own
        for k in _NOT_INHERITED:
            env.pop(k, None)
    for k, v in _ONE_THREAD.items():
        env.setdefault(k, v)
    src = str(Path(__file__).resolve().parents[2])      # .../sos_py/src: importable in the child
    env["PYTHONPATH"] = src + (os.pathsep + env["PYTHONPATH"] if env.get("PYTHONPATH") else "")
    return env


def run_isolated(fn: str, args: dict) -> dict:
    """``fn(**args)`` in a fresh Python process; its result dict, or ``{"error": ...}``, with
    ``task_s``: the process's wall time, start-up included."""
    t0 = time.time()
    res = _run_child(fn, args)
    if isinstance(res, dict):
        res["task_s"] = round(time.time() - t0, 2)
    return res


def _die_with_parent() -> None:
    """In the task process (Linux): SIGTERM when the worker that started it dies, so a stopped
    cluster leaves no mission running."""
    try:
        import ctypes
        import signal
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, int(signal.SIGTERM))   # PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def _run_child(fn: str, args: dict) -> dict:
    with tempfile.TemporaryDirectory(prefix="sos_task_") as d:
        inp, out = Path(d) / "in.json", Path(d) / "out.json"
        inp.write_text(json.dumps({"fn": fn, "args": args}))
        proc = subprocess.run([_python(), "-m", "sos_py.common.executor", str(inp), str(out)],
                              stdin=subprocess.DEVNULL, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                              text=True, env=_child_env(), preexec_fn=_die_with_parent)
        if out.is_file():
            try:
                return json.loads(out.read_text())
            except ValueError as e:
                return {"error": f"the task process wrote unreadable JSON: {e}"}
        tail = [ln for ln in proc.stdout.strip().splitlines() if ln.strip()][-3:]
        return {"error": f"the task process exited with status {proc.returncode} without a result"
                         + (": " + " | ".join(tail) if tail else "")}


def _child_main(inp: str, out: str) -> int:
    """In the fresh process: import and call the task function, write its result or error."""
    job = json.loads(Path(inp).read_text())
    try:
        mod, _, name = job["fn"].partition(":")
        res = getattr(importlib.import_module(mod), name)(**job["args"])
    except Exception as e:  # noqa: BLE001 - reported as the task's result, never lost
        res = {"error": f"{type(e).__name__}: {e}", "traceback": traceback.format_exc(limit=8)}
    tmp = Path(out).with_suffix(".tmp")
    tmp.write_text(json.dumps(res))
    tmp.rename(out)
    return 0


# ----------------------------------------------------------------------------- progress
def interactive() -> bool:
    """Progress bars only on a terminal: CI logs stay short."""
    return sys.stderr.isatty()


def progress(iterable=None, total: int | None = None, desc: str = "", unit: str = "it", **kw):
    """A tqdm bar (count, rate, ETA) on stderr when it is a terminal; silent otherwise."""
    from tqdm import tqdm
    return tqdm(iterable, total=total, desc=desc, unit=unit, disable=not interactive(),
                dynamic_ncols=True, **kw)


def say(bar, line: str) -> None:
    """Print a result line above the bar (plain print when there is no bar)."""
    if getattr(bar, "disable", True):
        print(line, flush=True)
    else:
        bar.write(line)


# ----------------------------------------------------------------------------- the executor
class Executor:
    """Runs Tasks one fresh process each; see the module docstring for where."""

    def __init__(self, jobs: int = 1, scheduler: str | None = None, connect_timeout_s: float = 20.0):
        self.jobs, self.scheduler = max(1, int(jobs)), scheduler
        self.connect_timeout_s = connect_timeout_s
        self.client = self.cluster = None
        self.startup_s = 0.0

    @property
    def where(self) -> str:
        if self.scheduler:
            return f"the Dask cluster at {self.scheduler}"
        return "this process (no cluster)" if self.jobs == 1 else f"a local Dask cluster of {self.jobs} workers"

    def __enter__(self) -> "Executor":
        if self.scheduler is None and self.jobs == 1:
            return self
        t0 = time.time()
        import logging

        from distributed import Client, LocalCluster
        try:
            if self.scheduler:
                self.client = Client(self.scheduler, timeout=f"{self.connect_timeout_s}s")
            else:
                self.cluster = LocalCluster(n_workers=self.jobs, threads_per_worker=1, processes=True,
                                            dashboard_address=None, silence_logs=logging.ERROR)
                self.client = Client(self.cluster)
        except (OSError, TimeoutError) as e:
            self.__exit__(None, None, None)
            raise ExecutorError(f"cannot reach {self.where}: {e}") from None
        self.startup_s = time.time() - t0
        return self

    def __exit__(self, *exc) -> None:
        for c in (self.client, self.cluster):
            if c is not None:
                try:
                    c.close()
                except Exception:  # noqa: BLE001 - closing a dead cluster must not hide the real error
                    pass
        self.client = self.cluster = None

    def n_workers(self) -> int:
        if self.client is None:
            return 1
        return len(self.client.scheduler_info().get("workers", {}))

    def as_completed(self, tasks: Iterable[Task]) -> Iterator[tuple[Task, dict]]:
        """(task, result) as each task finishes (any order)."""
        tasks = list(tasks)
        if self.client is None:
            for t in tasks:
                yield t, run_isolated(t.fn, t.args)
            return
        from distributed import as_completed
        futures = {self.client.submit(run_isolated, t.fn, t.args, key=f"{t.key}-{os.getpid()}-{i}",
                                      pure=False, retries=0): t for i, t in enumerate(tasks)}
        try:
            for fut in as_completed(futures):
                try:
                    res = fut.result()
                except Exception as e:  # noqa: BLE001 - a lost worker: this task's error, not the run's
                    res = {"error": f"{type(e).__name__} on the Dask worker: {e}"}
                yield futures[fut], res
        finally:
            for fut in futures:
                fut.cancel()


def run_tasks(tasks: list[Task], jobs: int = 1, scheduler: str | None = None, desc: str = "tasks",
              on_result=None, describe=None, unit: str = "task") -> dict[str, dict]:
    """Run ``tasks`` with a progress bar; ``on_result(task, result)`` as each one arrives and
    ``describe(task, result)`` gives its printed line. Returns {key: result}."""
    out = {}
    with Executor(jobs, scheduler) as ex, progress(total=len(tasks), desc=desc, unit=unit) as bar:
        for task, res in ex.as_completed(tasks):
            out[task.key] = res
            if on_result is not None:
                on_result(task, res)
            line = describe(task, res) if describe else (
                f"  {task.key}: ERROR {res['error']}" if "error" in res else f"  {task.key}: done")
            if line:
                say(bar, line)
            bar.update(1)
    return out


if __name__ == "__main__":
    sys.exit(_child_main(*sys.argv[1:3]))
