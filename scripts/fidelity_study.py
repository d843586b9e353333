#!/usr/bin/env python3
"""The real-time model's peaks against the reference's over many cam revolutions, with their
uncertainty. With eight elements neither model repeats its peaks exactly from one revolution to
the next (the reference's by up to 6 %, the real-time model's by up to 11 %: its opening impacts
move by how its 50 us steps fall on them), so a peak compared over the three revolutions of the
fidelity test (test_realtime_fidelity.py) is a draw from that scatter. The reference is sampled
at 200 kHz (--reference-sample-rate): its peaks are crests of 10-18 kHz ringing and impacts,
which its 20 kHz samples catch anywhere on their flanks (that read as a scatter of up to 9 %
before). Here the peaks of each revolution after the first are averaged over many, and each element's error
(mean real-time peak over mean reference peak, minus one) comes with its standard error from the
two models' scatter over the revolutions. An error within its target by less than two standard
errors is not told apart from it.

Quantities: peak cam normal force (issue 4's target 3 %), peak bending deflection along the
tappet axis (5 %), peak angular deviation (5 %), and the film's RMS over the samples where both
models report one (5 %). Writes DIR/fidelity.json, DIR/README.md (a table per speed) and
DIR/fidelity.png. The reference runs take about a minute per simulated 0.2 s on this machine;
--reuse-reference takes them from an earlier run in DIR when the engine file and the run agree
(its config_sha256, speed and duration; pass it only when the reference model is unchanged).
The runs' CSVs (tens of MB each) go to --work (default OUT_DIR/runs).

usage: fidelity_study.py VALVETRAIN CONFIG OUT_DIR [--revolutions 12] [--cam-rpm 700,900,1100]
                         [--active all|In.2,...] [--work DIR] [--reuse-reference]
                         [--realtime-args "..."] [--reference-sample-rate 200000]"""
import argparse
import json
import pathlib
import shlex
import subprocess
import sys
import time

import numpy as np

QUANTITIES = (  # (key, CSV field, issue 4's target)
    ("force", "normal_force_N", 0.03),
    ("bending", "deflection_normal_m", 0.05),
    ("angle", "angular_deviation_rad", 0.05),
)
TITLES = {"force": "peak cam normal force", "bending": "peak bending deflection (tappet axis)",
          "angle": "peak angular deviation"}
FILM_TARGET = 0.05


def read_csv(path):
    """The columns of a `valvetrain simulate` CSV by name, and its '# key: value' header."""
    meta, head, skip = {}, None, 0
    with open(path) as f:
        for skip, line in enumerate(f, start=1):
            if line.startswith("#"):
                key, _, value = line[1:].partition(":")
                meta[key.strip()] = value.strip()
                continue
            head = line.strip().split(",")
            break
    if head is None:
        sys.exit(f"{path}: no header line (a '# ...' block and then the column names were expected)")
    data = np.loadtxt(path, delimiter=",", skiprows=skip, ndmin=2)
    if data.shape[1] != len(head):
        sys.exit(f"{path}: {data.shape[1]} columns of data under {len(head)} names")
    return {h: data[:, i] for i, h in enumerate(head)}, meta


def simulate(valvetrain, config, model, rpm, duration, active, out, extra=()):
    args = [valvetrain, "simulate", config, "--model", model, "--cam-rpm", str(rpm), "--duration", repr(duration),
            "--out", str(out), "--quiet", *extra]
    if active != "all":
        args += ["--active", active]
    t0 = time.monotonic()
    run = subprocess.run(args, capture_output=True, text=True)
    if run.returncode != 0:
        sys.exit(f"{' '.join(args)} failed ({run.returncode}):\n{run.stderr}")
    return time.monotonic() - t0


def build_of(meta):
    """The '(git ...)' revision in a CSV header's first line, or None."""
    for key in meta:
        if key.startswith("valvetrain_hil ") and "(git " in key:
            return key.split("(git ", 1)[1].rstrip(")")
    return None


def engine_hash_and_build(valvetrain, config, work):
    """The engine file's hash as `valvetrain simulate` records it (a 1 ms kinematic run), and the
    build's revision."""
    probe = work / "probe.csv"
    simulate(valvetrain, config, "kinematic", 1000, 1e-3, "all", probe)
    meta = read_csv(probe)[1]
    return meta.get("config_sha256"), build_of(meta)


def peak_ratio(ref_peaks, rt_peaks):
    """Mean real-time peak over mean reference peak, minus one, and its standard error (first
    order in the two means' standard errors, the revolutions taken as independent draws)."""
    a, b = np.asarray(ref_peaks), np.asarray(rt_peaks)
    ma, mb = a.mean(), b.mean()
    ratio = mb / ma
    rel2 = (a.var(ddof=1) / len(a)) / ma ** 2 + (b.var(ddof=1) / len(b)) / mb ** 2
    return ratio - 1, ratio * np.sqrt(rel2)


def on_grid(ref, rt, names):
    """The reference's columns at the real-time run's sample times: the reference may be sampled
    a whole number of times finer (its peaks are read there, the film on the common grid)."""
    t, t_rt = ref["time_s"], rt["time_s"]
    step = int(round((t_rt[1] - t_rt[0]) / (t[1] - t[0]))) if len(t) > 1 and len(t_rt) > 1 else 1
    first = int(np.argmin(np.abs(t - t_rt[0])))
    coarse = {h: x[first::step] for h, x in ref.items()}
    n = min(len(coarse["time_s"]), len(t_rt))
    # The last sample of a duration may fall on one grid and not the other.
    if step < 1 or abs(len(coarse["time_s"]) - len(t_rt)) > 1 or np.max(np.abs(coarse["time_s"][:n] - t_rt[:n])) > 1e-9:
        sys.exit(f"{names[0]} and {names[1]}: their sample times differ ({len(t)} and {len(t_rt)} samples; "
                 "the same --cam-rpm and --duration expected, the reference's sample rate a whole multiple of "
                 "the real-time run's)")
    return {h: x[:n] for h, x in coarse.items()}, {h: x[:n] for h, x in rt.items()}


def compare(ref, rt, period, revolutions, names=("reference", "real-time run")):
    ref_on_grid, rt = on_grid(ref, rt, names)
    t = rt["time_s"]
    windows = [(t > n * period) & (t <= (n + 1) * period) for n in range(1, revolutions)]
    windows_ref = [(ref["time_s"] > n * period) & (ref["time_s"] <= (n + 1) * period) for n in range(1, revolutions)]
    settled = t > period
    elements = [h[: -len(".normal_force_N")] for h in ref if h.endswith(".normal_force_N")]
    out = {}
    for e in elements:
        row = {}
        for key, field, _ in QUANTITIES:
            pa = [float(np.nanmax(np.abs(ref[f"{e}.{field}"][w]))) for w in windows_ref]
            pb = [float(np.nanmax(np.abs(rt[f"{e}.{field}"][w]))) for w in windows]
            err, sem = peak_ratio(pa, pb)
            row[key] = {"error": float(err), "standard_error": float(sem),
                        "reference_spread": float((max(pa) - min(pa)) / np.mean(pa)),
                        "reference_peaks": pa, "realtime_peaks": pb}
        fa, fb = ref_on_grid[f"{e}.film_thickness_m"][settled], rt[f"{e}.film_thickness_m"][settled]
        both = ~np.isnan(fa) & ~np.isnan(fb)
        row["film_rms"] = {"error": float(np.sqrt(np.mean(fb[both] ** 2) / np.mean(fa[both] ** 2)) - 1)}
        out[e] = row
    return out


def summary(per_element):
    """Worst element per quantity, and how many elements' errors are within the target, beyond
    it, or not told apart from it (within two standard errors of it)."""
    s = {}
    for key, _, target in QUANTITIES:
        errs = {e: r[key] for e, r in per_element.items()}
        worst = max(errs, key=lambda e: abs(errs[e]["error"]))
        within = sum(abs(v["error"]) + 2 * v["standard_error"] <= target for v in errs.values())
        beyond = sum(abs(v["error"]) - 2 * v["standard_error"] > target for v in errs.values())
        s[key] = {"target": target, "worst_element": worst, "worst_error": errs[worst]["error"],
                  "worst_standard_error": errs[worst]["standard_error"],
                  "mean_abs_error": float(np.mean([abs(v["error"]) for v in errs.values()])),
                  "within": within, "beyond": beyond, "undecided": len(errs) - within - beyond}
    films = {e: r["film_rms"]["error"] for e, r in per_element.items()}
    worst = max(films, key=lambda e: abs(films[e]))
    s["film_rms"] = {"target": FILM_TARGET, "worst_element": worst, "worst_error": films[worst]}
    return s


def write_readme(path, study):
    lines = ["# The real-time model's peaks over many revolutions", "",
             f"`make fidelity` (scripts/fidelity_study.py): {study['revolutions'] - 1} revolutions after the first, "
             f"elements {study['active']}, `{study['config']}`; realtime arguments: "
             f"`{study['realtime_args'] or '(defaults)'}`; the reference sampled at "
             f"{study.get('reference_sample_rate_hz', 20000) / 1000:g} kHz, the real-time model at its 20 kHz steps. "
             "Each error is the mean real-time peak over the mean "
             "reference peak, minus one, +- its standard error from the two models' scatter over the revolutions; "
             "\"spread\" is the reference's own peak range over its revolutions.", ""]
    for rpm, case in study["speeds"].items():
        lines += [f"## {rpm} r/min", "",
                  "| element | peak force | spread | peak bending | spread | peak angle | spread | film RMS |",
                  "|---|---|---|---|---|---|---|---|"]
        for e, r in case["elements"].items():
            cells = [f"{100 * r[k]['error']:+.1f} +- {100 * r[k]['standard_error']:.1f} % | "
                     f"{100 * r[k]['reference_spread']:.0f} %" for k, _, _ in QUANTITIES]
            lines.append(f"| {e} | " + " | ".join(cells) + f" | {100 * r['film_rms']['error']:+.1f} % |")
        s = case["summary"]
        lines += ["", "Against issue 4's targets (within: the error and two standard errors inside the target; "
                  "beyond: outside it by more than two standard errors): " + "; ".join(
                      f"{k} {100 * s[k]['target']:.0f} %: {s[k]['within']} within, {s[k]['beyond']} beyond, "
                      f"{s[k]['undecided']} not told apart (worst {s[k]['worst_element']} "
                      f"{100 * s[k]['worst_error']:+.1f} +- {100 * s[k]['worst_standard_error']:.1f} %)"
                      for k, _, _ in QUANTITIES) +
                  f"; film RMS worst {s['film_rms']['worst_element']} {100 * s['film_rms']['worst_error']:+.1f} %.", ""]
    path.write_text("\n".join(lines))


def plot(path, study):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(QUANTITIES), figsize=(13, 4.2), sharey=False)
    speeds = list(study["speeds"])
    for ax, (key, field, target) in zip(axes, QUANTITIES):
        for i, rpm in enumerate(speeds):
            els = list(study["speeds"][rpm]["elements"])
            x = np.arange(len(els)) + (i - (len(speeds) - 1) / 2) * 0.22
            err = [100 * study["speeds"][rpm]["elements"][e][key]["error"] for e in els]
            sem = [200 * study["speeds"][rpm]["elements"][e][key]["standard_error"] for e in els]
            ax.errorbar(x, err, yerr=sem, fmt="o", ms=4, capsize=2, label=f"{rpm} r/min")
        ax.axhspan(-100 * target, 100 * target, color="0.9", zorder=0, label=f"target +-{100 * target:.0f} %")
        ax.axhline(0, color="0.5", lw=0.8)
        ax.set_xticks(np.arange(len(els)))
        ax.set_xticklabels(els, rotation=45)
        ax.set_title(TITLES[key])
        ax.set_ylabel("real-time over reference - 1 [%]")
    axes[0].legend(fontsize=8)
    fig.suptitle(f"Real-time model against the reference: peaks averaged over {study['revolutions'] - 1} revolutions "
                 "(bars: two standard errors)")
    fig.tight_layout()
    fig.savefig(path, dpi=110)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("valvetrain")
    ap.add_argument("config")
    ap.add_argument("out_dir", type=pathlib.Path)
    ap.add_argument("--revolutions", type=int, default=12, help="cam revolutions per run; the first is not counted")
    ap.add_argument("--cam-rpm", default="700,900,1100")
    ap.add_argument("--active", default="all")
    ap.add_argument("--work", type=pathlib.Path, help="where the runs' CSVs go (default OUT_DIR/runs)")
    ap.add_argument("--reuse-reference", action="store_true")
    ap.add_argument("--realtime-args", default="", help="further arguments of the real-time runs, one string")
    ap.add_argument("--reference-sample-rate", type=int, default=200000,
                    help="the reference runs' sample rate [Hz] (default 200000: above its 10-18 kHz ringing, whose "
                         "crests 20 kHz samples miss; a whole multiple of the real-time runs' 20000)")
    a = ap.parse_args()
    if a.revolutions < 3:
        ap.error("--revolutions: at least 3 (two after the first, for a standard error)")
    try:
        speeds = [int(s) for s in a.cam_rpm.split(",")]
    except ValueError:
        ap.error(f"--cam-rpm: comma-separated whole r/min expected, got {a.cam_rpm!r}")
    a.out_dir.mkdir(parents=True, exist_ok=True)
    work = a.work or a.out_dir / "runs"
    work.mkdir(parents=True, exist_ok=True)
    sha, build = engine_hash_and_build(a.valvetrain, a.config, work)
    study = {"config": a.config, "config_sha256": sha, "revolutions": a.revolutions, "active": a.active,
             "realtime_args": a.realtime_args, "reference_sample_rate_hz": a.reference_sample_rate, "speeds": {}}
    for rpm in speeds:
        period = 60.0 / rpm
        duration = a.revolutions * period
        tag = f"{rpm}_{a.revolutions}_{a.active.replace(',', '+')}"
        ref_csv = work / f"reference_{tag}_{a.reference_sample_rate}Hz.csv"
        rt_csv = work / f"realtime_{tag}.csv"
        reuse = False
        if a.reuse_reference and ref_csv.exists():
            meta = read_csv(ref_csv)[1]
            reuse = sha is not None and meta.get("config_sha256") == sha
            if not reuse:
                print(f"{ref_csv}: not made from this engine file (its config_sha256), run again")
        if reuse:
            print(f"{rpm} r/min: the reference from {ref_csv}", flush=True)
            made_by = build_of(meta)
            if made_by != build or made_by is None or made_by.endswith("-dirty"):
                # The engine file is the same, but the reference model's code may not be (a
                # revision with uncommitted changes, or none, tells nothing about it).
                print(f"  note: made by git {made_by or '(not recorded)'}, this build is git {build or '(not recorded)'}: "
                      "if the reference model's code may differ, run without --reuse-reference", flush=True)
        else:
            print(f"{rpm} r/min: reference model, {a.revolutions} revolutions ({duration:.3f} s simulated; "
                  f"a few minutes)...", flush=True)
            # Under another name until complete: an interrupted run leaves nothing to reuse.
            partial = ref_csv.with_suffix(".partial.csv")
            wall = simulate(a.valvetrain, a.config, "reference", rpm, duration, a.active, partial,
                            ["--sample-rate", str(a.reference_sample_rate)])
            partial.rename(ref_csv)
            print(f"  {wall:.0f} s", flush=True)
        wall = simulate(a.valvetrain, a.config, "realtime", rpm, duration, a.active, rt_csv,
                        shlex.split(a.realtime_args))
        print(f"{rpm} r/min: real-time model, {wall:.1f} s", flush=True)
        ref, rt = read_csv(ref_csv)[0], read_csv(rt_csv)[0]
        elements = compare(ref, rt, period, a.revolutions, (str(ref_csv), str(rt_csv)))
        study["speeds"][str(rpm)] = {"elements": elements, "summary": summary(elements)}
        s = study["speeds"][str(rpm)]["summary"]
        print("  " + ", ".join(f"{k} worst {s[k]['worst_element']} {100 * s[k]['worst_error']:+.1f} +- "
                               f"{100 * s[k]['worst_standard_error']:.1f} % ({s[k]['within']} within, "
                               f"{s[k]['beyond']} beyond {100 * s[k]['target']:.0f} %)" for k, _, _ in QUANTITIES) +
              f", film RMS worst {100 * s['film_rms']['worst_error']:+.1f} %", flush=True)
    tmp = a.out_dir / "fidelity.json.partial"
    tmp.write_text(json.dumps(study, indent=1) + "\n")
    tmp.rename(a.out_dir / "fidelity.json")
    write_readme(a.out_dir / "README.md", study)
    plot(a.out_dir / "fidelity.png", study)
    print(f"wrote {a.out_dir / 'fidelity.json'}, README.md, fidelity.png")


if __name__ == "__main__":
    main()
