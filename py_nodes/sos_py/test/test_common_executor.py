"""Tier 1: the trial executor (fresh process per task, Dask LocalCluster) and --params files."""
import os
import textwrap

import pytest

from sos_py.common.config import ConfigError, load_params, section
from sos_py.common.executor import Executor, Task, run_isolated, run_tasks


@pytest.fixture
def taskmod(tmp_path, monkeypatch):
    """A task module importable in the task processes (through PYTHONPATH, which they inherit)."""
    (tmp_path / "sos_task_probe.py").write_text(textwrap.dedent("""
        import os
        CALLS = 0

        def count(x):
            global CALLS
            CALLS += 1
            return {"x": x, "calls": CALLS, "pid": os.getpid()}

        def env(name):
            return {"value": os.environ.get(name)}

        def fail(msg):
            raise ValueError(msg)

        def die():
            print("about to die")
            os._exit(7)
    """))
    monkeypatch.setenv("PYTHONPATH", str(tmp_path) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    return "sos_task_probe"


def test_each_task_runs_in_a_fresh_process(taskmod):
    a, b = run_isolated(f"{taskmod}:count", {"x": 1}), run_isolated(f"{taskmod}:count", {"x": 2})
    assert (a["x"], a["calls"], b["x"], b["calls"]) == (1, 1, 2, 1)   # module state never carried over
    assert a["pid"] != b["pid"] != os.getpid()
    assert a["task_s"] > 0


def test_errors_and_dead_processes_are_results(taskmod):
    r = run_isolated(f"{taskmod}:fail", {"msg": "bad key 'x'"})
    assert r["error"] == "ValueError: bad key 'x'" and "Traceback" in r["traceback"]
    r = run_isolated(f"{taskmod}:die", {})
    assert "status 7" in r["error"] and "about to die" in r["error"]
    assert "ModuleNotFoundError" in run_isolated("no_such_module_xyz:f", {})["error"]


def test_local_cluster_runs_every_task_once_on_two_workers(taskmod):
    tasks = [Task(f"t{i}", f"{taskmod}:count", {"x": i}) for i in range(4)]
    seen = []
    with Executor(jobs=2) as ex:
        assert ex.n_workers() == 2 and "2 workers" in ex.where
        for task, res in ex.as_completed(tasks):
            seen.append((task.key, res["x"], res["calls"], res["pid"]))
    assert sorted(k for k, *_ in seen) == ["t0", "t1", "t2", "t3"]
    assert all(f"t{x}" == k and calls == 1 for k, x, calls, _ in seen)
    assert len({pid for *_, pid in seen}) == 4


def test_a_task_on_a_worker_keeps_glibcs_own_malloc_thresholds(taskmod):
    # Dask's nanny sets MALLOC_TRIM_THRESHOLD_ for its workers; a task inheriting it ran 2x slower
    with Executor(jobs=2) as ex:
        (_, res), = ex.as_completed([Task("e", f"{taskmod}:env", {"name": "MALLOC_TRIM_THRESHOLD_"})])
    assert res["value"] is None


def test_run_tasks_without_cluster_reports_each_result(taskmod, capsys):
    got = []
    out = run_tasks([Task("a", f"{taskmod}:count", {"x": 5}), Task("b", f"{taskmod}:fail", {"msg": "no"})],
                    on_result=lambda t, r: got.append(t.key))
    assert sorted(got) == ["a", "b"] and out["a"]["x"] == 5 and "error" in out["b"]
    assert "b: ERROR ValueError: no" in capsys.readouterr().out


@pytest.mark.parametrize("text, words", [
    ("mission:\n  budget_mm: 10\n", ["unknown key 'mission.budget_mm'", "did you mean 'budget_m'", "ct_points"]),
    ("navigaton:\n  timeout: 3\n", ["unknown section 'navigaton'", "navigation"]),
    ("floor:\n  tracks:\n    max_cornerz: 3\n", ["floor.tracks.max_cornerz", "max_corners"]),
    ("mission:\n  budget_m: fast\n", ["'mission.budget_m' must be a float"]),
    ("mission:\n  budget_m: -5\n", ["budget_m = -5.0 is outside"]),
    ("vop:\n  viewpoints:\n    high_rel: 2.0\n", ["section 'vop'", "high_rel"]),
    ("navigation:\n  plan: 3\n", ["'navigation.plan' must be a mapping"]),
    ("- a list\n", ["must hold a mapping"]),
])
def test_bad_params_name_the_file_and_the_key(tmp_path, text, words):
    f = tmp_path / "p.yaml"
    f.write_text(text)
    with pytest.raises(ConfigError) as e:
        load_params(f)
    assert str(f) in str(e.value)
    for w in words:
        assert w in str(e.value)


def test_params_override_only_what_they_name(tmp_path):
    f = tmp_path / "p.yaml"
    f.write_text("mission:\n  budget_m: 5\nfloor:\n  tracks:\n    max_corners: 300\nplanner:\n  horizon: 3\n")
    notes = []
    over = load_params(f, used=("mission", "floor"), warn=notes.append)
    assert section("mission", over)["budget_m"] == 5 and section("mission", over)["ct_points"] == 400
    fl = section("floor", over)
    assert fl["tracks"]["max_corners"] == 300 and fl["tracks"]["min_tracks"] == 15
    assert notes == [f"note: {f}: section 'planner' is not read by this command"]
    assert section("mission")["budget_m"] == 60.0


def _free_port() -> int:
    import socket
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def test_an_external_scheduler_runs_the_same_tasks(taskmod):
    """`dask scheduler` + `dask worker` (here on the loopback address), as the README starts them."""
    import subprocess
    import sys
    import time

    addr = f"tcp://127.0.0.1:{_free_port()}"
    port = addr.rsplit(":", 1)[1]
    quiet = {"stdout": subprocess.DEVNULL, "stderr": subprocess.DEVNULL}
    procs = [subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_scheduler", "--host", "127.0.0.1",
                               "--port", port, "--dashboard-address", "127.0.0.1:0"], **quiet)]
    try:
        time.sleep(2.0)
        procs.append(subprocess.Popen([sys.executable, "-m", "distributed.cli.dask_worker", addr, "--nworkers", "2",
                                       "--nthreads", "1", "--host", "127.0.0.1", "--no-dashboard"], **quiet))
        with Executor(scheduler=addr) as ex:
            for _ in range(60):
                if ex.n_workers() == 2:
                    break
                time.sleep(0.5)
            assert ex.n_workers() == 2 and addr in ex.where
            got = {t.key: r for t, r in ex.as_completed([Task(f"t{i}", f"{taskmod}:count", {"x": i})
                                                         for i in range(3)])}
        assert {k: (r["x"], r["calls"]) for k, r in got.items()} == {"t0": (0, 1), "t1": (1, 1), "t2": (2, 1)}
    finally:
        for p in reversed(procs):
            p.terminate()
            p.wait(timeout=30)


def test_an_unreachable_scheduler_is_a_clear_error():
    from sos_py.common.executor import ExecutorError
    with pytest.raises(ExecutorError, match="cannot reach the Dask cluster at tcp://127.0.0.1"):
        with Executor(scheduler=f"tcp://127.0.0.1:{_free_port()}", connect_timeout_s=2):
            pass


def test_a_task_process_ends_with_the_worker_that_started_it(tmp_path, taskmod):
    """A stopped cluster (or a killed bench) must leave no mission running."""
    import signal
    import subprocess
    import sys
    import time

    (tmp_path / "sos_task_sleeper.py").write_text(
        "import os, time\n\ndef sleep(pidfile):\n    open(pidfile, 'w').write(str(os.getpid()))\n"
        "    time.sleep(60)\n    return {}\n")
    pidfile = tmp_path / "child.pid"
    code = ("from sos_py.common.executor import run_isolated; "
            f"run_isolated('sos_task_sleeper:sleep', {{'pidfile': {str(pidfile)!r}}})")
    parent = subprocess.Popen([sys.executable, "-c", code])
    for _ in range(100):
        if pidfile.exists() and pidfile.read_text():
            break
        time.sleep(0.1)
    child = int(pidfile.read_text())
    parent.send_signal(signal.SIGKILL)
    parent.wait()
    for _ in range(50):
        try:
            os.kill(child, 0)
        except ProcessLookupError:
            return
        time.sleep(0.1)
    os.kill(child, signal.SIGKILL)
    raise AssertionError("the task process outlived its parent")
