#!/usr/bin/env python3
"""The layer rule of DESIGN.md, checked on the source tree: which headers each layer may not
include. Writes a JUnit file (one case per layer) and exits 1 on any violation."""
import argparse
import pathlib
import re
import sys
import xml.etree.ElementTree as ET

# layer folder -> forbidden include patterns (regex on the included path)
FORBIDDEN = {
    "model": [r"^ros/", r"^rosbag/", r"^sundials/", r"^cvode/", r"^arkode/", r"^nvector/",
              r"^sunmatrix/", r"^sunlinsol/", r"^yaml-cpp/", r"^std_msgs/", r"^nlohmann/",
              r"^valvetrain_hil/(config|solver|ros|runtime|can|output|analysis)/",
              r"^(fstream|iostream|cstdio|stdio\.h)$", r"^valvetrain_hil/[A-Z]\w*\.h$", r"\.\./"],
    "config": [r"^ros/", r"^rosbag/", r"^sundials/", r"^cvode/", r"^arkode/", r"^nvector/",
               r"^sunmatrix/", r"^sunlinsol/", r"^std_msgs/", r"\.\./",
               r"^valvetrain_hil/(solver|ros|runtime|can)/", r"^valvetrain_hil/[A-Z]\w*\.h$"],
    "solver": [r"^ros/", r"^rosbag/", r"^yaml-cpp/", r"^std_msgs/", r"\.\./",
               r"^valvetrain_hil/(config|ros|runtime|can)/"],
    "analysis": [r"^ros/", r"^rosbag/", r"^sundials/", r"^yaml-cpp/",
                 r"^valvetrain_hil/(ros|runtime|can)/", r"^valvetrain_hil/[A-Z]\w*\.h$"],
    "sensors": [r"^ros/", r"^rosbag/", r"^sundials/", r"^yaml-cpp/",
                r"^valvetrain_hil/(config|solver|ros|runtime|can|output|analysis)/", r"^valvetrain_hil/[A-Z]\w*\.h$"],
    "output": [r"^ros/", r"^rosbag/", r"^sundials/", r"^yaml-cpp/",
               r"^valvetrain_hil/(ros|runtime|can|config)/", r"^valvetrain_hil/[A-Z]\w*\.h$"],
    "runtime": [r"^ros/", r"^rosbag/", r"^std_msgs/", r"^yaml-cpp/", r"^valvetrain_hil/ros/",
                r"^valvetrain_hil/[A-Z]\w*\.h$", r"\.\./"],
    "can": [r"^ros/", r"^rosbag/", r"^valvetrain_hil/(model|ros|runtime)/"],
    "ros": [r"^sundials/", r"^cvode/"],
}
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]')


def violations(root, layer, patterns):
    files = list((root / "src" / layer).glob("**/*")) + \
        list((root / "include" / "valvetrain_hil" / layer).glob("**/*"))
    for f in files:
        if f.suffix not in (".h", ".hpp", ".cpp", ".cc"):
            continue
        for n, line in enumerate(f.read_text().splitlines(), 1):
            m = INCLUDE.match(line)
            if m and any(re.search(p, m.group(1)) for p in patterns):
                yield f"{f.relative_to(root)}:{n}: layer '{layer}' may not include <{m.group(1)}>"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("root")
    ap.add_argument("--junit")
    a = ap.parse_args()
    root = pathlib.Path(a.root)
    suite = ET.Element("testsuite", name="layers")
    bad = 0
    for layer, patterns in FORBIDDEN.items():
        case = ET.SubElement(suite, "testcase", classname="layers", name=layer)
        found = list(violations(root, layer, patterns))
        if found:
            bad += len(found)
            ET.SubElement(case, "failure", message="\n".join(found))
            print("\n".join(found))
    suite.set("tests", str(len(FORBIDDEN)))
    suite.set("errors", "0")
    suite.set("failures", str(sum(1 for c in suite if c.find("failure") is not None)))
    if a.junit:
        pathlib.Path(a.junit).parent.mkdir(parents=True, exist_ok=True)
        ET.ElementTree(suite).write(a.junit)
    print(f"layers: {bad} violation(s)")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
