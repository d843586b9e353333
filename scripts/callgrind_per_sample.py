#!/usr/bin/env python3
"""Instructions per sample from a callgrind run of `bench_models --callgrind-loop` (make bench),
into the "instructions" object of bench/results.json: a figure that does not move with the
machine's load, beside the real-time factors that do.

usage: callgrind_per_sample.py CALLGRIND_OUT SAMPLES bench/results.json"""
import json
import os
import sys


def main(callgrind_out, samples, results):
    total = None
    with open(callgrind_out) as f:
        for line in f:
            if line.startswith("summary:"):
                total = int(line.split()[1])
    if total is None:
        sys.exit(f"{callgrind_out}: no 'summary:' line (did callgrind run to the end?)")
    if total == 0:
        sys.exit(f"{callgrind_out}: nothing counted (the --toggle-collect function name no longer matches)")
    try:
        with open(results) as f:
            all_objects = json.load(f)
    except (OSError, ValueError):
        all_objects = {}
    per_sample = total / samples
    all_objects["instructions"] = {
        "realtime_per_sample": per_sample,
        "samples": samples,
        "scenario": "default engine, eight elements, 1100 r/min, 20 kHz samples, the shaft's nodes and the "
                    "elements' details at the 1 kHz state rate (the first samples after the quasi-static start)",
        "tool": "valgrind --tool=callgrind, instructions (Ir) in bench_models' callgrind_sample_loop",
    }
    tmp = results + ".partial"
    with open(tmp, "w") as f:
        json.dump(all_objects, f, indent=2)
        f.write("\n")
    os.replace(tmp, results)
    print(f"real-time model: {per_sample / 1000:.1f} k instructions per sample ({samples} samples, callgrind)")
    print(f"wrote {results} (object \"instructions\")")


if __name__ == "__main__":
    if len(sys.argv) != 4:
        sys.exit(__doc__)
    main(sys.argv[1], int(sys.argv[2]), sys.argv[3])
