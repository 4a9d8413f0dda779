"""Tier 1: the ./sos dispatcher and the test-result counter behind 'N passed, M failed'."""
import importlib

from sos_py.cli import testing
from sos_py.cli.__main__ import COMMANDS, main, usage


def test_help_lists_every_command(capsys):
    assert main(["help"]) == 0
    out = capsys.readouterr().out
    for verb, name in COMMANDS:
        assert (f"{verb} {name}" if name else verb) in out


def test_unknown_command_and_missing_name_are_errors(capsys):
    assert main(["fly"]) == 2
    assert "unknown command 'fly'" in capsys.readouterr().err
    assert main(["bench"]) == 2
    assert "name what to bench" in capsys.readouterr().err
    assert main(["bench", "nothing"]) == 2


def test_every_listed_module_is_importable_or_reported():
    # A table entry whose module is missing must be a known gap, not a typo in a module name.
    for (verb, name), (module, _) in COMMANDS.items():
        try:
            importlib.import_module(module)
        except ModuleNotFoundError as e:
            assert e.name and module.startswith(e.name), f"{verb} {name}: {module} imports missing {e.name}"


def test_usage_mentions_setup_test_demo():
    text = usage()
    assert "setup" in text and "test" in text and "demo" in text


def _suite(path, cases):
    body = "".join(
        f'<testcase classname="c" name="{n}">' + {"ok": "", "fail": "<failure>x</failure>",
                                                  "error": "<error>x</error>", "skip": "<skipped/>"}[k]
        + "</testcase>" for n, k in cases)
    path.write_text(f'<testsuite tests="{len(cases)}">{body}</testsuite>')


def test_counter_sums_every_junit_file(tmp_path):
    (tmp_path / "a").mkdir()
    _suite(tmp_path / "a" / "one.xml", [("x", "ok"), ("y", "fail"), ("z", "skip")])
    _suite(tmp_path / "two.xml", [("p", "ok"), ("q", "error")])
    (tmp_path / "broken.xml").write_text("<testsuite")
    passed, failed, skipped, names = testing.count(str(tmp_path))
    assert (passed, failed, skipped) == (2, 3, 1)
    assert any("broken.xml" in n for n in names)


def test_summary_line_and_exit_code(tmp_path, capsys):
    _suite(tmp_path / "ok.xml", [("a", "ok"), ("b", "ok")])
    assert testing.main(["summary", str(tmp_path)]) == 0
    assert capsys.readouterr().out.strip().splitlines()[-1] == "2 passed, 0 failed"
    _suite(tmp_path / "bad.xml", [("c", "fail")])
    assert testing.main(["summary", str(tmp_path)]) == 1
    assert capsys.readouterr().out.strip().splitlines()[-1] == "2 passed, 1 failed"


def test_summary_shows_why_a_case_failed(tmp_path, capsys):
    (tmp_path / "r.xml").write_text(
        '<testsuite tests="1"><testcase classname="c" name="t"><error type="CaptureError" '
        'message="bag has no /odom">Traceback\n  line 1\nCaptureError: bag has no /odom'
        '</error></testcase></testsuite>')
    assert testing.main(["summary", str(tmp_path)]) == 1
    out = capsys.readouterr().out.splitlines()
    assert out[0] == "FAILED tmp_path_name/c.t".replace("tmp_path_name", tmp_path.name)
    assert "    CaptureError: bag has no /odom" in out and "    bag has no /odom" in out


def test_no_tests_at_all_is_a_failure(tmp_path):
    assert testing.main(["summary", str(tmp_path)]) == 1


def test_lint_result_file_round_trips(tmp_path):
    log = tmp_path / "lint.log"
    log.write_text("E1 bad <thing> & more")
    testing.write_junit(str(tmp_path / "r" / "lint.xml"), "lint", True, str(log))
    assert testing.count(str(tmp_path / "r"))[:2] == (0, 1)
