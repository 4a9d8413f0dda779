"""Helpers for ``./sos test``: JUnit files for lint steps and the closing ``N passed, M failed`` line.

Every tier writes JUnit XML under build/test_results (pytest, gtest, rostest, lint), so one
count covers them all and ``catkin_test_results`` sees the same files.
"""
from __future__ import annotations

import sys
import xml.etree.ElementTree as ET
from pathlib import Path
from xml.sax.saxutils import escape


def write_junit(path: str, name: str, failed: bool, log_path: str) -> None:
    log = Path(log_path).read_text(errors="replace") if Path(log_path).exists() else ""
    body = f'<failure message="{name} failed">{escape(log[-20000:])}</failure>' if failed else ""
    Path(path).parent.mkdir(parents=True, exist_ok=True)
    Path(path).write_text(
        f'<?xml version="1.0" encoding="utf-8"?>\n<testsuite name="{name}" tests="1" '
        f'failures="{int(failed)}" errors="0"><testcase classname="lint" name="{name}">{body}'
        f"</testcase></testsuite>\n")


def _reason(case: ET.Element, lines: int = 12) -> str:
    """The last lines of a failed case's message and text (CI shows only the log's tail)."""
    el = case.find("failure")
    el = case.find("error") if el is None else el
    text = "\n".join(t for t in (el.get("message", ""), (el.text or "").strip()) if t)
    return "\n".join(text.splitlines()[-lines:])


def count(results_dir: str, reasons: list[str] | None = None) -> tuple[int, int, int, list[str]]:
    """(passed, failed, skipped, names of failed cases) over every JUnit file below results_dir;
    with ``reasons`` given, the tail of each failure's message is appended to it, in order."""
    passed = failed = skipped = 0
    failures: list[str] = []
    for f in sorted(Path(results_dir).rglob("*.xml")):
        try:
            root = ET.parse(f).getroot()
        except ET.ParseError:
            failed += 1
            failures.append(f"{f.name} (unreadable result file)")
            if reasons is not None:
                reasons.append("")
            continue
        cases = root.iter("testcase")
        n_cases = 0
        for case in cases:
            n_cases += 1
            if case.find("failure") is not None or case.find("error") is not None:
                failed += 1
                failures.append(f"{f.parent.name}/{case.get('classname', '')}.{case.get('name', '')}")
                if reasons is not None:
                    reasons.append(_reason(case))
            elif case.find("skipped") is not None:
                skipped += 1
            else:
                passed += 1
        if n_cases == 0 and (int(root.get("failures", 0) or 0) or int(root.get("errors", 0) or 0)):
            failed += 1  # a suite that failed before running any case (e.g. rostest could not start)
            failures.append(f"{f.name} (suite error)")
            if reasons is not None:
                reasons.append("")
    return passed, failed, skipped, failures


def main(argv: list[str]) -> int:
    if argv[:1] == ["junit"] and len(argv) == 5:
        write_junit(argv[1], argv[2], argv[3] != "0", argv[4])
        return 0
    if argv[:1] == ["summary"] and len(argv) == 2:
        reasons: list[str] = []
        passed, failed, skipped, failures = count(argv[1], reasons)
        for name, why in zip(failures, reasons):
            print(f"FAILED {name}")
            for line in why.splitlines():
                print(f"    {line}")
        line = f"{passed} passed, {failed} failed"
        print(line + (f", {skipped} skipped" if skipped else ""))
        return 1 if failed or passed == 0 else 0
    print("usage: testing junit OUT NAME STATUS LOG | testing summary DIR", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
