#!/usr/bin/env python3
"""Issue 4's valve-acceleration measure over its whole matrix: 700, 900 and 1100 r/min, In.2
alone and all eight elements (each element measured), the real-time model against the
reference over the synchronous cycle (valve_acceleration_cycle.py's measure: both low-passed at
the cut-off, revolutions 2..N by cam angle). Writes a markdown table and prints each case.

usage: valve_acceleration_matrix.py VALVETRAIN CONFIG OUT.md [--realtime-args "..."]
                                    [--revolutions 6] [--work DIR] [--reuse-reference]
(--realtime-args: extra `valvetrain simulate` arguments for the real-time model, such as
"--landing-cutoff-hz 20000"; --reuse-reference: take the reference CSVs already in --work where
they were run from the same engine file)"""
import argparse
import hashlib
import pathlib
import shlex
import subprocess
import sys
import tempfile

import numpy as np

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
import valve_acceleration_cycle as measure  # noqa: E402

SPEEDS = (700, 900, 1100)
ALONE = "In.2"
TARGET_R, TARGET_NRMSE = 0.95, 0.10


def run(valvetrain, config, model, rpm, revolutions, sample_hz, active, out, extra):
    selection = [] if active == "all" else ["--active", active]
    try:
        p = subprocess.run([valvetrain, "simulate", config, "--model", model, *selection, "--cam-rpm", str(rpm),
                            "--duration", str((revolutions + 0.1) * 60 / rpm), "--sample-rate", str(sample_hz),
                            "--out", str(out), "--quiet", *extra], capture_output=True, text=True)
    except OSError as err:
        sys.exit(f"valve_acceleration_matrix: cannot run {valvetrain}: {err.strerror}")
    if p.returncode != 0:
        sys.exit(f"valve_acceleration_matrix: valvetrain simulate --model {model} at {rpm} r/min failed "
                 f"({p.returncode}):\n{p.stderr}")


def columns(csv, names):
    lines = [line for line in csv.read_text().splitlines() if not line.startswith("#")]
    head = lines[0].split(",")
    missing = [n for n in names if n not in head]
    if missing:
        sys.exit(f"valve_acceleration_matrix: {csv}: no column {', '.join(missing)}")
    if len(lines) < 3:
        sys.exit(f"valve_acceleration_matrix: {csv}: fewer than two samples")
    return np.genfromtxt(lines[1:], delimiter=",", usecols=[head.index(n) for n in names]).T


def cycle(csv, element, rpm, revolutions, sample_hz, cutoff_hz):
    t, a = columns(csv, ["time_s", f"{element}.valve_accel_mps2"])
    return measure.cycles(measure.low_passed(a, sample_hz, cutoff_hz), t, rpm, 1, revolutions - 1).mean(axis=0)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("valvetrain")
    ap.add_argument("config")
    ap.add_argument("out_md")
    ap.add_argument("--realtime-args", default="", help="extra arguments for the real-time model's runs")
    ap.add_argument("--revolutions", type=int, default=6, help="the first settles the start (default 6)")
    ap.add_argument("--cutoff", type=float, default=4000.0, help="the low-pass [Hz] (default 4000, the model's)")
    ap.add_argument("--work", help="where the runs' CSVs go (default a temporary directory)")
    ap.add_argument("--reuse-reference", action="store_true", help="reference CSVs already in --work are taken")
    a = ap.parse_args()
    if a.revolutions < 2:
        ap.error("--revolutions must be at least 2 (the first settles the start)")
    if a.reuse_reference and not a.work:
        ap.error("--reuse-reference needs --work (where the reference CSVs are)")
    out = pathlib.Path(a.out_md)
    if not out.parent.is_dir():
        ap.error(f"{a.out_md}: its directory {out.parent} does not exist")
    extra = shlex.split(a.realtime_args)
    try:
        config_sha = hashlib.sha256(pathlib.Path(a.config).read_bytes()).hexdigest()
    except OSError as err:
        sys.exit(f"valve_acceleration_matrix: {a.config}: {err.strerror}")
    rows = []
    with tempfile.TemporaryDirectory() as tmp:
        work = pathlib.Path(a.work or tmp)
        work.mkdir(parents=True, exist_ok=True)
        for rpm in SPEEDS:
            for active in (ALONE, "all"):
                ref = work / f"reference_{rpm}_{active}_{a.revolutions}.csv"
                if not (a.reuse_reference and made_from(ref, config_sha)):
                    print(f"{rpm} r/min, {active}: reference model...", flush=True)
                    run(a.valvetrain, a.config, "reference", rpm, a.revolutions, measure.FINE_HZ, active, ref, [])
                rt = work / f"realtime_{rpm}_{active}_{a.revolutions}.csv"
                run(a.valvetrain, a.config, "realtime", rpm, a.revolutions, measure.SAMPLE_HZ, active, rt, extra)
                elements = [ALONE] if active != "all" else [
                    h[: -len(".valve_accel_mps2")] for h in columns_header(rt) if h.endswith(".valve_accel_mps2")]
                if not elements:
                    sys.exit(f"valve_acceleration_matrix: {rt}: no valve acceleration column")
                for e in elements:
                    r, nrmse = measure.agreement(cycle(ref, e, rpm, a.revolutions, measure.FINE_HZ, a.cutoff),
                                                 cycle(rt, e, rpm, a.revolutions, measure.SAMPLE_HZ, a.cutoff))
                    rows.append((rpm, "alone" if active != "all" else "all eight", e, r, nrmse))
                    print(f"  {rpm} r/min, {rows[-1][1]}, {e}: r {r:.3f}, NRMSE {100 * nrmse:.1f} %", flush=True)
    r_all = np.array([row[3] for row in rows])
    n_all = np.array([row[4] for row in rows])
    summary = (f"r >= {TARGET_R} in {np.sum(r_all >= TARGET_R)} of {len(rows)} cases, NRMSE <= "
               f"{100 * TARGET_NRMSE:.0f} % in {np.sum(n_all <= TARGET_NRMSE)}; NRMSE median {100 * np.median(n_all):.1f} %, "
               f"worst {100 * n_all.max():.1f} % ({rows[int(np.argmax(n_all))][2]} at {rows[int(np.argmax(n_all))][0]} r/min, "
               f"{rows[int(np.argmax(n_all))][1]})")
    print(summary)
    lines = [f"# The valve acceleration over issue 4's matrix",
             "",
             f"`scripts/valve_acceleration_matrix.py`, `{a.config}`, realtime arguments: "
             f"`{a.realtime_args or '(defaults)'}`; revolutions 2-{a.revolutions} averaged by cam angle, both models "
             f"low-passed at {a.cutoff:.0f} Hz (the reference at 200 kHz, the real-time model at its 20 kHz).",
             "", summary, "",
             "| speed | elements | element | r | NRMSE |", "|---|---|---|---|---|"]
    lines += [f"| {rpm} r/min | {active} | {e} | {r:.3f} | {100 * n:.1f} % |" for rpm, active, e, r, n in rows]
    partial = out.with_name(out.name + ".partial")  # whole or not at all
    try:
        partial.write_text("\n".join(lines) + "\n")
        partial.replace(out)
    except OSError as err:
        partial.unlink(missing_ok=True)
        sys.exit(f"valve_acceleration_matrix: cannot write {out}: {err.strerror}")
    print(f"wrote {a.out_md}")


def made_from(csv, config_sha):
    """Whether csv is a finished run of the engine file whose SHA-256 is config_sha."""
    if not csv.exists():
        return False
    with open(csv) as f:
        for line in f:
            if not line.startswith("#"):
                break
            if line.startswith("# config_sha256:"):
                return line.split(":", 1)[1].strip() == config_sha
    return False


def columns_header(csv):
    with open(csv) as f:
        for line in f:
            if not line.startswith("#"):
                return line.strip().split(",")
    return []


if __name__ == "__main__":
    main()
