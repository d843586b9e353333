#!/usr/bin/env python3
"""Calibrates the rocker pedestal stiffness so that the overall valve-train mode of the
default element is the seed's measured 735 Hz (Guo et al., Figure 8). This is the only value
calibrated to the seed; it is found by bisection with `valvetrain modes --json` and written
back into the configuration's `pedestal_stiffness_N_m:` line.

usage: calibrate_overall_mode.py CONFIG [--target-hz 735] [--valvetrain build/devel/bin/valvetrain]
"""
import argparse
import json
import os
import re
import subprocess
import tempfile

LINE = re.compile(r"^(\s*pedestal_stiffness_N_m:\s*)([0-9.eE+-]+)(.*)$", re.M)


def overall_hz(valvetrain, text, k):
    with tempfile.NamedTemporaryFile("w", suffix=".yaml", delete=False) as f:
        f.write(LINE.sub(lambda m: f"{m.group(1)}{k:.6g}{m.group(3)}", text, count=1))
    try:
        out = subprocess.run([valvetrain, "modes", f.name, "--json", "--active", "In.1"],
                             check=True, capture_output=True, text=True).stdout
    finally:
        os.unlink(f.name)
    return json.loads(out)["valve_trains"]["In.1"]["overall_mode_hz"]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("config")
    ap.add_argument("--target-hz", type=float, default=735.0)
    ap.add_argument("--valvetrain", default="build/devel/bin/valvetrain")
    a = ap.parse_args()
    text = open(a.config).read()
    lo, hi = 1e6, 1e9
    for _ in range(60):
        mid = (lo * hi) ** 0.5
        if overall_hz(a.valvetrain, text, mid) < a.target_hz:
            lo = mid
        else:
            hi = mid
        if hi / lo < 1.0001:
            break
    k = float(f"{hi:.3g}")
    f = overall_hz(a.valvetrain, text, k)
    print(f"pedestal_stiffness_N_m = {k:.3g} N/m -> overall mode {f:.1f} Hz (target {a.target_hz:g})")
    new = LINE.sub(lambda m: f"{m.group(1)}{k:.3g}{m.group(3)}", text, count=1)
    with open(a.config + ".partial", "w") as out:
        out.write(new)
    os.replace(a.config + ".partial", a.config)


if __name__ == "__main__":
    main()
