#!/usr/bin/env python3
"""The merge step of `valvetrain sweep` (also after the points were run elsewhere: GNU
parallel, a Slurm array): from DIR/points/cam_rpm_*.csv (one `valvetrain simulate` run per
speed) and DIR/modes.json, per element and speed over the last revolution: peak cam normal
force, minimum film thickness, peak bending deflection and peak angular deviation at the cam,
whether the tappet leaves the cam during the lift (valve float), whether the valve bounces on
its seat, and the seating velocity; written to DIR/sweep.json, with a Campbell diagram, a
waterfall of the valve acceleration spectra and those quantities against speed as PNGs.

usage: sweep_report.py DIR [--no-plots]"""
import json
import math
import pathlib
import re
import sys

import numpy as np

LIFTING_M = 1e-3  # "during the lift": kinematic lift above 1 mm (ramps and lash excluded)
BOUNCE_M = 10e-6  # a valve back off its seat by more than this after seating has bounced


def load(path):
    lines = [l for l in path.read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    data = np.genfromtxt(lines[1:], delimiter=",", ndmin=2)
    return {h: data[:, i] for i, h in enumerate(head)}


def element_metrics(c, e, k, width_m, limit):
    g = lambda q: c[f"{e}.{q}"][k]  # noqa: E731
    lift, fn, film = g("lift_kin_m"), g("normal_force_N"), g("film_thickness_m")
    seat, vdisp, vvel = g("seat_force_N"), g("valve_disp_m"), g("valve_vel_m_s")
    lifting = lift > LIFTING_M
    out = {
        "peak_normal_force_N": float(np.max(fn)),
        "min_film_thickness_m": float(np.nanmin(film)) if np.isfinite(film).any() else None,
        "peak_bending_deflection_m": float(np.max(np.hypot(g("deflection_normal_m"), g("deflection_tangential_m")))),
        "peak_angular_deviation_rad": float(np.max(np.abs(g("angular_deviation_rad")))),
        "tappet_leaves_cam": bool(np.any(lifting & (fn <= 0.0))),
    }
    # The lubrication margin: the shaft's slope tilts the line contact across the lobe's width,
    # thinning the film at one edge. The measure: the largest tilt against the smallest
    # film of the revolution; and the same at each instant of the loaded contact.
    slope = np.abs(g("bending_slope_rad"))
    loaded = np.isfinite(film) & (fn > 0.1 * np.max(fn))
    tilt_m = float(np.max(slope) * width_m)
    out["peak_tilt_across_lobe_m"] = tilt_m
    out["tilt_over_min_film"] = tilt_m / out["min_film_thickness_m"] if out["min_film_thickness_m"] else None
    out["tilt_over_film_same_instant"] = float(np.max(slope[loaded] * width_m / film[loaded])) if loaded.any() else None
    out["lubrication_flag"] = out["tilt_over_min_film"] is not None and out["tilt_over_min_film"] > limit
    # Seating: the first sample, after the lift, with the seat loaded again or the valve through
    # its seat (the real-time model takes a bounce's impulse within a step, without loading the
    # seat).
    after = np.flatnonzero(lifting)
    seated = np.flatnonzero((np.arange(len(seat)) > (after[-1] if len(after) else -1)) & ((seat > 0.0) | (vdisp <= 0.0)))
    if len(after) and len(seated):
        i = seated[0]
        out["seating_velocity_m_s"] = float(abs(vvel[max(i - 1, 0)]))
        out["valve_bounces"] = bool(np.any(vdisp[i:] > BOUNCE_M))
    else:
        out["seating_velocity_m_s"] = None
        out["valve_bounces"] = None
    return out


def main(d, plots=True):
    d = pathlib.Path(d)
    points = sorted((float(re.search(r"cam_rpm_([0-9.]+)\.csv", p.name).group(1)), p) for p in (d / "points").glob("*.csv"))
    if not points:
        sys.exit(f"sweep_report: no points in {d / 'points'}")
    modes = json.loads((d / "modes.json").read_text())
    engine = json.loads((d / "engine.json").read_text())
    speeds, per = [], {}
    spectra = []
    for rpm, path in points:
        c = load(path)
        t = c["time_s"]
        k = t > t[-1] - 60.0 / rpm
        elements = sorted({h.rsplit(".", 1)[0] for h in c if h.endswith(".lift_kin_m")})
        speeds.append(rpm)
        for e in elements:
            per.setdefault(e, []).append(element_metrics(c, e, k, engine["cam_width_m"][e], engine["lubrication_limit"]))
        x = c[f"{elements[0]}.valve_accel_mps2"][t > 60.0 / rpm] if (t > 60.0 / rpm).sum() > 64 else c[f"{elements[0]}.valve_accel_mps2"]
        w = np.hanning(len(x))
        f = np.fft.rfftfreq(len(x), d=1 / 20000.0)
        spectra.append((f, 2 * np.abs(np.fft.rfft((x - x.mean()) * w)) / w.sum()))
    first = lambda e, key: next((s for s, m in zip(speeds, per[e]) if m[key]), None)  # noqa: E731
    summary = {e: {"valve_float_from_cam_rpm": first(e, "tappet_leaves_cam"),
                   "first_seat_bounce_at_cam_rpm": first(e, "valve_bounces"),
                   "lubrication_flag_at_cam_rpm": [s for s, m in zip(speeds, per[e]) if m["lubrication_flag"]]}
               for e in per}
    result = {"cam_rpm": speeds, "elements": per, "summary": summary,
              "definitions": {"window": "the last revolution of each run",
                              "tappet_leaves_cam": f"normal force zero while the kinematic lift is above {LIFTING_M * 1e3:g} mm",
                              "valve_bounces": f"the valve back off its seat by more than {BOUNCE_M * 1e6:g} um after it first seats",
                              "seating_velocity_m_s": "the valve's speed one sample before it is back on its seat",
                              "tilt_over_min_film": "max |bending slope| x lobe width / minimum film of the revolution",
                              "tilt_over_film_same_instant": "max of |slope| x width / film while the load is above 10 % "
                                                             "of its peak",
                              "lubrication_flag": f"tilt_over_min_film above {engine['lubrication_limit']:g}"},
              "natural_frequencies_hz": modes["system"]["frequencies_hz"], "modes_config_sha256": modes["config_sha256"]}
    (d / "sweep.json").write_text(json.dumps(result, indent=1) + "\n")
    for e, s in summary.items():
        print(f"{e}: valve float from {s['valve_float_from_cam_rpm'] or 'no speed swept'}, seat bounce from "
              f"{s['first_seat_bounce_at_cam_rpm'] or 'no speed swept'} r/min, lubrication margin exceeded at "
              f"{len(s['lubrication_flag_at_cam_rpm'])} of {len(speeds)} speeds")
    if plots:
        plot(d, speeds, per, spectra, modes)


def plot(d, speeds, per, spectra, modes):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rpm = np.array(speeds)
    # Campbell: the natural frequencies against cam speed, with the cam orders as rays.
    fig, ax = plt.subplots(figsize=(9, 6))
    top = 4000.0
    for f in modes["system"]["frequencies_hz"]:
        if f < top:
            ax.axhline(f, color="tab:blue", lw=0.6)
    span = np.array([0, rpm.max() * 1.05])
    for order in range(1, 401):
        if order % 10 == 0 or order <= 10:
            ax.plot(span, order * span / 60, color="tab:gray", lw=0.4 if order % 10 else 0.8)
            if order % 10 == 0 and order * span[1] / 60 < top:
                ax.annotate(str(order), (span[1], order * span[1] / 60), fontsize=6, color="tab:gray")
    ax.set(xlim=span, ylim=(0, top), xlabel="cam speed [r/min]", ylabel="frequency [Hz]",
           title="Campbell diagram: linearised natural frequencies (blue) and cam orders (grey, every 10th labelled)")
    for s in speeds:
        ax.axvline(s, color="tab:red", lw=0.3, ls=":")
    fig.tight_layout()
    fig.savefig(d / "campbell.png", dpi=110)
    plt.close(fig)
    # Waterfall: the valve acceleration spectra against speed.
    fig, ax = plt.subplots(figsize=(9, 6))
    for i, (s, (f, a)) in enumerate(zip(speeds, spectra)):
        keep = f < top
        offset = i * 0.3
        ax.plot(f[keep], offset + np.log10(a[keep] + 1e-3) * 0.1, "k", lw=0.5)
        ax.annotate(f"{s:.0f}", (top, offset), fontsize=7)
    ax.set(xlabel="frequency [Hz]", ylabel="cam speed (offset), log amplitude",
           title=f"waterfall: valve acceleration spectra of {next(iter(per))}, one line per speed [r/min]")
    ax.set_yticks([])
    fig.tight_layout()
    fig.savefig(d / "waterfall.png", dpi=110)
    plt.close(fig)
    # Against speed.
    keys = [("peak_normal_force_N", "peak cam normal force [N]", 1), ("min_film_thickness_m", "minimum film [um]", 1e6),
            ("peak_bending_deflection_m", "peak bending at the cam [um]", 1e6),
            ("peak_angular_deviation_rad", "peak angular deviation [mrad]", 1e3),
            ("seating_velocity_m_s", "seating velocity [m/s]", 1),
            ("tilt_over_film_same_instant", "tilt across the lobe / film", 1)]
    fig, axes = plt.subplots(len(keys), 1, figsize=(9, 13), sharex=True)
    for ax, (key, label, scale) in zip(axes, keys):
        for e, ms in per.items():
            v = [np.nan if m[key] is None else m[key] * scale for m in ms]
            floats = [m["tappet_leaves_cam"] for m in ms]
            line, = ax.plot(rpm, v, marker=".", lw=0.8, label=e)
            ax.plot(rpm[np.array(floats)], np.array(v)[np.array(floats)], "x", color=line.get_color())
        ax.set_ylabel(label, fontsize=8)
        ax.grid(alpha=0.3)
    axes[0].legend(fontsize=7, ncol=8)
    axes[0].set_title("against cam speed (x: the tappet leaves the cam during the lift)")
    axes[-1].set_xlabel("cam speed [r/min]")
    fig.tight_layout()
    fig.savefig(d / "versus_speed.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    main(sys.argv[1], "--no-plots" not in sys.argv[2:])
