#!/usr/bin/env python3
"""Counts test cases in the JUnit XML files under a results folder and prints the closing
line "N passed, N failed[, N skipped]"; lists every failing case. An expected result file
that is missing (a test binary that did not run, a runner that crashed) counts as a failure, and
so does one that holds no test case (rostest reports SUCCESS for a test script that crashed
before its tests: found when one did).
Exit 1 if any failed or errored, or if no test ran at all.

usage: test_summary.py RESULTS_DIR [EXPECTED_FILE_NAME ...]"""
import pathlib
import sys
import xml.etree.ElementTree as ET


def main(root, expected):
    passed = failed = skipped = 0
    failures = []
    files = sorted(pathlib.Path(root).rglob("*.xml"))
    present = {f.name for f in files}
    for name in expected:
        if name not in present:
            failed += 1
            failures.append(f"{name}: no result file (the test did not run)")
    for f in files:
        try:
            tree = ET.parse(f)
        except ET.ParseError as e:
            failed += 1
            failures.append(f"{f.name}: unreadable result file ({e})")
            continue
        cases = list(tree.iter("testcase"))
        if f.name in expected and not cases:
            failed += 1
            failures.append(f"{f.name}: no test case in it (did the test script crash before its tests?)")
        for case in cases:
            name = f"{case.get('classname', '')}.{case.get('name', '')}"
            if case.find("failure") is not None or case.find("error") is not None:
                failed += 1
                failures.append(f"{f.name}: {name}")
            elif case.find("skipped") is not None:
                skipped += 1
            else:
                passed += 1
    for line in failures:
        print(f"FAILED {line}")
    tail = f", {skipped} skipped" if skipped else ""
    print(f"{passed} passed, {failed} failed{tail}")
    if passed + failed == 0:
        print("no test ran", file=sys.stderr)
        return 1
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "build/test_results", sys.argv[2:]))
