"""./sos train vop and ./sos bench vop plumbing: batches, the near tool adapter, the CLIs."""
import json
import stat
import sys

import numpy as np
import pytest

from sos_py.vop import bench, train
from sos_py.vop.backends import NearToolRecognizer
from sos_py.vop.vop import Vop


class _Batch:
    """Recognises views whose angle is in the first half-turn, counting its calls."""

    def __init__(self):
        self.calls = 0

    def __call__(self, view):
        raise AssertionError("per-view call while a batch is offered")

    def batch(self, views):
        self.calls += 1
        return [a < 180.0 for a, _ in views]


def test_build_vop_uses_batches_and_places_trials_in_their_cells():
    rec = _Batch()
    v = train.build_vop("half", lambda a, d, rng: (a, d), rec, angle_bin_deg=90.0, r_step=0.25,
                        r_limit=1.25, trials_per_cell=5, smooth=0.0, seed=3)
    assert rec.calls == 2  # one per ring
    assert v.n.sum() == 4 * 2 * 5
    # prior Beta(1,1): 5/5 -> 6/7, 0/5 -> 1/7
    np.testing.assert_allclose(v.p[:, 0], [6 / 7, 6 / 7, 1 / 7, 1 / 7])


def test_near_tool_adapter_reads_per_sample_predictions(tmp_path, monkeypatch):
    # a stand-in for sos_near_bench: odd-numbered views are 'recognised'
    monkeypatch.setenv("SOS_CPP_BIN", str(tmp_path))
    tool = tmp_path / "sos_near_bench"
    tool.write_text(f"""#!{sys.executable}
import json, os, sys
a = dict(zip(sys.argv[1::2], sys.argv[2::2]))
work = os.path.dirname(a["--json"])
open(os.path.join(work, "argv.txt"), "w").write(" ".join(sys.argv[1:]))
mug = os.path.join(a["--data"], "mug")
open(os.path.join(work, "listing.txt"), "w").write(" ".join(sorted(
    os.path.relpath(os.path.join(d, f), mug) for d, _, fs in os.walk(mug) for f in fs)))
rows = []
for c in sorted(os.listdir(a["--data"])):
    for f in sorted(os.listdir(os.path.join(a["--data"], c))):
        i = int(f[1:6])
        rows.append({{"sample": c + "/" + f, "label": c, "predicted": c if i % 2 else "other"}})
json.dump({{"samples": rows}}, open(a["--json"], "w"))
""")
    tool.chmod(tool.stat().st_mode | stat.S_IEXEC)
    rec = NearToolRecognizer("mug", str(tmp_path), tmp_path / "work")
    view = (np.zeros((3, 3), np.float32), np.zeros((3, 3), np.uint8), np.eye(4))
    # a view without depth (None) is a failure and is not sent to the tool; a list is an
    # approach, written as a sequence folder and registered over all its frames
    assert rec.batch([view, [view, None, view], None, view]) == [False, True, False, True]
    listing = (tmp_path / "work" / "listing.txt").read_text().split()
    assert listing == ["s00001/frame_0.pcd", "s00001/frame_1.pcd", "v00000.pcd", "v00003.pcd"]
    assert "--frames 2" in (tmp_path / "work" / "argv.txt").read_text()
    assert not (tmp_path / "work" / "views").exists()  # the batch's PCDs are removed


def test_train_and_bench_commands_with_synthetic_backend(tmp_path, capsys):
    out = tmp_path / "vops"
    rc = train.main(["--backend", "synthetic", "--classes", "slim,symmetric", "--out", str(out),
                     "--angle-bin", "30", "--r-limit", "1.25", "--trials", "2", "--png"])
    assert rc == 0
    assert Vop.load(out / "slim.json").provenance["backend"] == "synthetic"
    assert (out / "symmetric.png").exists() and (out / "_index.json").exists()
    js = tmp_path / "bench.json"
    rc = bench.main(["--backend", "synthetic", "--vops", str(out), "--trials", "5", "--json", str(js)])
    assert rc == 0
    r = json.loads(js.read_text())
    assert set(r["per_class"]) == {"slim", "symmetric"}
    assert 0.0 <= r["overall"]["approach"]["vop_accuracy"] <= 1.0
    assert r["per_class"]["slim"]["trials"] == 5
    assert "not the target figure" in capsys.readouterr().out


def test_train_on_two_workers_gives_the_vops_of_one(tmp_path):
    args = ["--backend", "synthetic", "--classes", "slim,symmetric,cuboid", "--angle-bin", "30",
            "--r-limit", "1.25", "--trials", "2"]
    assert train.main(args + ["--out", str(tmp_path / "one")]) == 0
    assert train.main(args + ["--out", str(tmp_path / "two"), "--jobs", "2"]) == 0
    for c in ("slim", "symmetric", "cuboid"):
        a, b = Vop.load(tmp_path / "one" / f"{c}.json"), Vop.load(tmp_path / "two" / f"{c}.json")
        assert a.p.tolist() == b.p.tolist() and a.n.tolist() == b.n.tolist()


def test_commands_report_bad_input_without_traceback(tmp_path, capsys):
    assert train.main(["--backend", "synthetic", "--classes", "nope", "--out", str(tmp_path)]) == 1
    assert "unknown class(es) nope; the synthetic backend knows slim" in capsys.readouterr().err
    assert bench.main(["--backend", "synthetic", "--vops", str(tmp_path / "none")]) == 1
    assert "does not exist" in capsys.readouterr().err
    with pytest.raises(SystemExit):
        train.main(["--backend", "bogus"])


def test_bench_yaw_belief_is_a_wrapped_gaussian_the_planner_averages_over():
    bins, w = bench.yaw_belief(355.0, 20.0)
    assert w.sum() == pytest.approx(1.0)
    assert w[bins == 350.0][0] == pytest.approx(w[bins == 0.0][0])   # wraps across 0/360
    assert w[bins == 0.0][0] > w[bins == 30.0][0] > w[bins == 180.0][0]
    # a VOP good only within 15 deg of the object's front: with the estimate alone the planner
    # stands in front of it; the belief lowers the potential it expects there
    p = np.full((24, 4), 0.05)
    p[[0, 23], :] = 0.95
    vop = Vop("front", 15.0, np.array([0.75, 1.0, 1.25, 1.5, 1.75]), p)
    spec = bench.GridSpec(0.05, 90, 90, -2.25, -2.25)
    params = bench.ViewpointParams()
    point = bench.choose_viewpoint(vop, 0.0, 1.0, params, spec)
    blurred = bench.choose_viewpoint(vop, 0.0, 1.0, params, spec, yaw_sigma_deg=30.0)
    assert abs(np.degrees(np.arctan2(point.pose[1], point.pose[0]))) < 20.0
    assert blurred.potential < point.potential
