"""Tier 3 (short simulated missions): ./sos bench mission on a Dask LocalCluster against one
process, its fail-fast start-up, --resume, and the demo's seed checks."""
import json
import subprocess
import sys

import pytest

from sos_py.mission import bench, demo

# two cheap trials: greedy (no decision graph, whose anytime search reads the wall clock) and
# a 2 m budget, ~10 s each on an idle machine
ARGS = ["--seeds", "1", "--trials", "2", "--strategies", "greedy", "--budget-m", "2"]
VARIES = {"wall_s", "task_s", "wall_s_mean", "wall_s_total", "task_s_sum", "concurrency", "speedup_over",
          "jobs", "workers"}


def _comparable(x):
    if isinstance(x, dict):
        return {k: _comparable(v) for k, v in x.items() if k not in VARIES}
    if isinstance(x, list):
        return [_comparable(v) for v in x]
    return x


def test_two_workers_merge_to_what_one_process_gives(tmp_path):
    one, two = tmp_path / "one.json", tmp_path / "two.json"
    assert bench.main(ARGS + ["--jobs", "1", "--json", str(one)]) == 0
    assert bench.main(ARGS + ["--jobs", "2", "--json", str(two), "--compare", str(one)]) == 0
    a, b = json.loads(one.read_text()), json.loads(two.read_text())
    assert b["speedup_over"]["speedup"] == round(a["wall_s_total"] / b["wall_s_total"], 2)
    assert b["workers"] == 2 and a["workers"] == 1 and not b["partial"]
    assert [(t["seed"], t["trial"]) for t in b["trials"]] == [(1, 0), (1, 1)]
    assert all("error" not in t for t in a["trials"])
    assert _comparable(a) == _comparable(b)
    # a resume of the finished run has nothing left to do; with other settings it refuses
    assert bench.main(ARGS + ["--jobs", "1", "--resume", str(one)]) == 0
    assert _comparable(json.loads(one.read_text())) == _comparable(a)
    assert bench.main(ARGS[:-1] + ["3", "--resume", str(one)]) == 2


# Wall time is the bench's to show (README: exit 2 in ~2.5 s); here: refused before any trial.
def test_a_bad_mission_key_ends_the_bench_before_the_first_trial(tmp_path):
    params = tmp_path / "mine.yaml"
    params.write_text("mission:\n  budget_m: 5.0\n  ep_treshold: 0.3\n")
    p = subprocess.run([sys.executable, "-m", "sos_py.cli", "bench", "mission", "--seeds", "1-8", "--trials", "2",
                        "--params", str(params), "--json", str(tmp_path / "out.json")],
                       capture_output=True, text=True, timeout=120)
    assert p.returncode == 2
    assert str(params) in p.stderr and "mission.ep_treshold" in p.stderr and "ep_threshold" in p.stderr
    assert not (tmp_path / "out.json").exists()


def _workspace_with(tmp_path, line: str, instead: str):
    """A copy of the workspace's parameter files with one line of config/mission.yaml changed."""
    import shutil

    from sos_py.common.config import workspace_root
    root = tmp_path / "ws"
    shutil.copytree(workspace_root() / "catkin_ws_config", root / "catkin_ws_config")
    shutil.copytree(workspace_root() / "py_nodes" / "sos_py" / "config", root / "py_nodes" / "sos_py" / "config")
    f = root / "py_nodes" / "sos_py" / "config" / "mission.yaml"
    text = f.read_text()
    assert line in text
    f.write_text(text.replace(line, instead))
    (root / "sos").write_text("")
    return root, f


@pytest.mark.parametrize("command", [["bench", "mission", "--seeds", "1-8", "--trials", "2"], ["demo", "--seed", "1"]])
@pytest.mark.parametrize("line, instead, words", [
    ("  budget_m: 60.0", "  budget_mm: 60.0", ["budget_mm", "did you mean 'budget_m'"]),
    ("  ep_threshold: 0.2 ", "  ep_threshold: 1.5 ", ["ep_threshold = 1.5"]),
])
def test_a_bad_key_in_the_package_mission_yaml_ends_bench_and_demo_before_a_trial(tmp_path, command, line, instead,
                                                                           words):
    import os
    root, f = _workspace_with(tmp_path, line, instead)
    p = subprocess.run([sys.executable, "-m", "sos_py.cli"] + command + ["--json", str(tmp_path / "out.json")]
                       * (command[0] == "bench") + ["--out", str(tmp_path / "run")] * (command[0] == "demo"),
                       capture_output=True, text=True, timeout=120, env=dict(os.environ, SOS_ROOT=str(root)))
    assert p.returncode == 2, p.stderr
    assert str(f) in p.stderr and all(w in p.stderr for w in words), p.stderr
    assert not (tmp_path / "out.json").exists() and not (tmp_path / "run" / "report.json").exists()


def test_mission_params_load_names_its_file(tmp_path):
    from sos_py.common.config import ConfigError
    from sos_py.mission.model import MissionInputError, MissionParams
    assert MissionParams.load().strategy == "full"
    with pytest.raises(ConfigError, match="cannot read mission parameter file .*nowhere.yaml"):
        MissionParams.load(tmp_path / "nowhere.yaml")
    bad = tmp_path / "bad.yaml"
    bad.write_text("mission:\n  strategy: full\n  budget_mm: 5\n")
    with pytest.raises(MissionInputError, match=f"{bad}: unknown mission parameter.*budget_mm"):
        MissionParams.load(bad)
    bad.write_text("strategy: full\n")
    with pytest.raises(ConfigError, match="no 'mission' mapping"):
        MissionParams.load(bad)


@pytest.mark.parametrize("argv, words", [
    (["--seed", "-1"], ["seed -1", "seed must be >= 0"]),
    (["--seed", "2", "--trial", "1000"], ["trial 1000"]),
])
def test_demo_rejects_bad_seeds_as_given(argv, words, capsys):
    assert demo.main(argv) == 2
    err = capsys.readouterr().err
    assert all(w in err for w in words) and "-1000" not in err


def test_trial_seeds_are_distinct_and_the_bench_refuses_negative_seeds(tmp_path, capsys):
    assert demo.trial_seed(0, 999) < demo.trial_seed(1, 0) == 1000
    assert bench.main(["--seeds", "-1", "--json", str(tmp_path / "x.json")]) == 2
    assert "seeds >= 0" in capsys.readouterr().err


def test_a_failed_trial_makes_the_bench_exit_1(tmp_path, capsys):
    import argparse
    trials = [{"strategy": "greedy", "seed": 1, "trial": 0, "error": "PortError: the tool died"}]
    out = {"trials": trials, "summary": bench.summarize(trials, ["greedy"]), "wall_s_total": 3.0,
           "workers": 1, "task_s_sum": 3.0}
    assert bench._finish(argparse.Namespace(compare=None, agree=None), tmp_path / "o.json", out, 1) == 1
    assert "1 of 1 trials failed" in capsys.readouterr().err
    assert json.loads((tmp_path / "o.json").read_text())["summary"]["greedy"] == {"trials": 0, "errors": 1}


def test_fallbacks_are_named_and_a_broken_vop_is_an_error(tmp_path):
    from sos_py.mission.models import ModelMissing, fallbacks, load_vops
    (tmp_path / "cup.json").write_text("{not json")
    notes = fallbacks(["cup", "mug"], vop_directory=tmp_path)
    assert notes == [f"no trained VOP of mug in {tmp_path}: planning with an interim VOP from its shape "
                     "(./sos train vop)"]
    with pytest.raises(ModelMissing, match=f"VOP of cup: cannot load {tmp_path / 'cup.json'}"):
        load_vops(["cup"], tmp_path)
    vops, src = load_vops(["mug"], tmp_path)
    assert src == {"mug": "interim (shape metadata)"}
    assert fallbacks(["cup", "mug"]) == []          # the committed VOPs and far model


def _trial(path, found, strategy="full", seed=2, trial=0):
    return {"strategy": strategy, "seed": seed, "trial": trial, "path_length_m": path,
            "found": [{"query": q, "x": x, "y": y, "x_odom": x, "y_odom": y} for q, x, y in found]}


@pytest.mark.parametrize("ros, agree", [
    (_trial(15.2, [("a", 1.0, 2.0), ("b", 3.0, 1.0)]), True),
    (_trial(16.2, [("a", 1.0, 2.0), ("b", 3.0, 1.0)]), False),     # path 6.6 % longer
    (_trial(15.0, [("a", 1.0, 2.0)]), False),                      # one query fewer
    (_trial(15.0, [("a", 1.0, 2.06), ("b", 3.0, 1.0)]), False),    # 6 cm off
])
def test_agreement_of_two_runs_trial_by_trial(ros, agree):
    sim = _trial(15.0, [("a", 1.0, 2.0), ("b", 3.0, 1.02)])
    ag = bench.agreement([ros], [sim, _trial(9.0, [], seed=3)])
    assert ag["trials"] == 1 and ag["rows"][0]["agree"] is agree


@pytest.mark.parametrize("extra", [["--perception", "true_ids"], ["--far-model", "x.npz"]])
def test_the_ros_stack_refuses_in_process_only_options(extra, tmp_path, capsys):
    assert bench.main(["--stack", "ros", "--json", str(tmp_path / "r.json")] + extra) == 2
    assert "--stack ros" in capsys.readouterr().err


def test_first_difference_counts_time_from_each_missions_start():
    ros = [[0.0, 0.0, "detect", "start"], [14.4, 0.88, "detect", "far"], [15.0, 0.9, "recognize", "x"]]
    sim = [[0.1, 0.0, "detect", "start"], [14.5, 0.88, "detect", "far"], [15.1, 0.9, "recognize", "y"]]
    d = bench.first_difference(ros, sim)
    assert d["index"] == 2 and d["event"][3] == "x"
    assert bench.first_difference(ros[:2], sim[:2]) is None
