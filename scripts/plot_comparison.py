#!/usr/bin/env python3
"""Plots of a `valvetrain compare` report (called by the tool; everything is also in
report.json and the CSV files): per channel, the synchronous averages against cam angle with
their cycle-to-cycle band, the Welch spectra with the matched peaks marked, the order
spectra below order 20 and the coherence per order.

usage: plot_comparison.py REPORT_DIR"""
import json
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def table(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    return {n: data[n] for n in data.dtype.names}


def main(d):
    d = pathlib.Path(d)
    report = json.loads((d / "report.json").read_text())
    for ch in report["channels"]:
        name, m = ch["name"], ch["metrics"]
        a = table(d / f"{name}_average.csv")
        has_lift = np.isfinite(a["cam_lift_mm"]).any()
        if has_lift:
            fig, (ax, lift) = plt.subplots(2, 1, figsize=(10, 6), sharex=True, gridspec_kw={"height_ratios": [3, 1]})
            lift.plot(a["cam_angle_deg"], a["cam_lift_mm"], "tab:blue", lw=1)
            lift.set_ylabel("cam lift [mm]")
            lift.set_xlabel("cam angle [deg] (0: cylinder 1 firing TDC)")
            lift.grid(alpha=0.3)
        else:
            fig, ax = plt.subplots(figsize=(10, 4.5))
        for key, colour, label in (("measured", "k", "measured"), ("simulated", "tab:red", "simulated")):
            ax.plot(a["cam_angle_deg"], a[key], colour, lw=1, label=f"{label} ({ch[key]['cycles']} cycles)")
            ax.fill_between(a["cam_angle_deg"], a[key] - a[f"{key}_std"], a[key] + a[f"{key}_std"], color=colour,
                            alpha=0.15, lw=0)
        if not has_lift:
            ax.set_xlabel("cam angle [deg] (0: cylinder 1 firing TDC)")
        ax.set_ylabel("valve acceleration [m/s$^2$]")
        ax.set_xlim(0, 360)
        ax.set_title(f"{name}: synchronous averages at {ch['mean_speed_rpm']:.0f} r/min, band: cycle-to-cycle std\n"
                     f"r {m['pearson_r']:.3f}, NRMSE {m['nrmse']:.3f}, Sprague-Geers M {m['sprague_geers_magnitude']:+.3f} "
                     f"P {m['sprague_geers_phase']:.3f} C {m['sprague_geers_comprehensive']:.3f}, "
                     f"shift {m['shift_deg']:+.2f} deg: {ch['verdict']}", fontsize=9)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(d / f"{name}_average.png", dpi=120)
        plt.close(fig)

        p = table(d / f"{name}_psd.csv")
        fig, ax = plt.subplots(figsize=(10, 4.5))
        ax.semilogy(p["measured_frequency_hz"], p["measured_psd"], "k", lw=0.8, label="measured")
        ax.semilogy(p["simulated_frequency_hz"], p["simulated_psd"], "tab:red", lw=0.8, label="simulated")
        for peak in ch["psd_peaks_hz"]:
            f = peak["measured"]["frequency"]
            matched = peak["simulated"] is not None
            ax.axvline(f, color="tab:green" if matched else "tab:gray", ls="--", lw=0.8)
            text = f"{f:.0f} Hz" + (f" / {peak['simulated']['frequency']:.0f}" if matched else " (unmatched)")
            ax.annotate(text, (f, peak["measured"]["value"]), fontsize=7, rotation=90, va="bottom")
        ax.set_xlim(0, 5000)
        ax.set_xlabel("frequency [Hz]")
        ax.set_ylabel("PSD [(m/s$^2$)$^2$/Hz]")
        w = report["welch"]
        ax.set_title(f"{name}: Welch PSD ({w['window']} window, {w['segment']} samples, {100 * w['overlap']:.0f} % overlap);"
                     " green: peaks matched within 3 %", fontsize=9)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, which="both")
        fig.tight_layout()
        fig.savefig(d / f"{name}_psd.png", dpi=120)
        plt.close(fig)

        o = table(d / f"{name}_orders.csv")
        k = (o["order"] >= 1) & (o["order"] <= 20)
        fig, (ax, coh) = plt.subplots(2, 1, figsize=(10, 6.5), gridspec_kw={"height_ratios": [3, 2]})
        ax.bar(o["order"][k] - 0.2, o["measured_amplitude"][k], 0.4, color="k", label="measured")
        ax.bar(o["order"][k] + 0.2, o["simulated_amplitude"][k], 0.4, color="tab:red", label="simulated")
        ax.set_xticks(range(1, 21))
        ax.set_xlabel("cam order")
        ax.set_ylabel("amplitude [m/s$^2$]")
        ax.set_title(f"{name}: order spectrum of the synchronous averages", fontsize=9)
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3, axis="y")
        # Coherence up to the orders of the spectrum plot's 5 kHz, the valve-train mode marked.
        top = 5000.0 / (ch["mean_speed_rpm"] / 60.0)
        c = (o["order"] >= 1) & (o["order"] <= top)
        coh.plot(o["order"][c], o["coherence"][c], "k.", ms=3, label="measured cycles with the simulation")
        coh.plot(o["order"][c], o["simulated_periodicity"][c], "r.", ms=2, alpha=0.5,
                 label="simulated cycles with their average")
        coh.axhline(1.0 / max(ch["measured"]["cycles"], 1), color="tab:gray", ls=":", lw=0.8, label="noise (1/cycles)")
        mode = ch["valve_train_mode"]["measured"]
        if mode:
            coh.axvline(mode["order"], color="tab:green", ls="--", lw=0.8, label="valve-train mode")
        coh.set_ylim(0, 1.05)
        coh.set_xlabel("cam order")
        coh.set_ylabel("coherence")
        coh.legend(fontsize=7, loc="lower left")
        coh.grid(alpha=0.3)
        fig.tight_layout()
        fig.savefig(d / f"{name}_orders.png", dpi=120)
        plt.close(fig)


if __name__ == "__main__":
    main(sys.argv[1])
