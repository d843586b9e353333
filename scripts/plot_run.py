#!/usr/bin/env python3
"""Plots a `valvetrain simulate` CSV against cam angle: valve lift, valve acceleration, cam
normal force and film thickness per element, over the last full cam revolution.

usage: plot_run.py RUN.csv OUT.png [--elements In.2,Ex.2]
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402


def read_csv(path):
    meta = {}
    with open(path) as f:
        lines = f.readlines()
    body = [ln for ln in lines if not ln.startswith("#")]
    for ln in lines:
        if ln.startswith("# ") and ":" in ln:
            k, v = ln[2:].split(":", 1)
            meta[k.strip()] = v.strip()
    header = body[0].strip().split(",")
    data = np.genfromtxt(body[1:], delimiter=",")
    data = np.atleast_2d(data)
    return meta, {name: data[:, i] for i, name in enumerate(header)}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("png")
    ap.add_argument("--elements")
    a = ap.parse_args()
    meta, cols = read_csv(a.csv)
    names = sorted({c.split(".lift_kin_m")[0] for c in cols if c.endswith(".lift_kin_m")},
                   key=lambda n: (n[:2], n))
    if a.elements:
        names = [n for n in a.elements.split(",") if n in names]
    if not names:
        sys.exit(f"{a.csv}: no element columns found")
    t, theta, w = cols["time_s"], cols["cam_angle_rad"], cols["cam_speed_rad_s"]
    period = 2 * np.pi / np.mean(w)
    sel = t >= max(t[-1] - period, t[0])
    order = np.argsort(theta[sel])
    deg = np.degrees(theta[sel])[order]
    panels = [("valve_disp_m", 1e3, "valve lift [mm]"),
              ("valve_accel_mps2", 1.0, "valve acceleration [m/s²]"),
              ("normal_force_N", 1.0, "cam normal force [N]"),
              ("film_thickness_m", 1e6, "film thickness [µm]")]
    fig, axes = plt.subplots(len(panels), 1, figsize=(11, 10), sharex=True)
    for ax, (suffix, scale, label) in zip(axes, panels):
        for n in names:
            ax.plot(deg, cols[f"{n}.{suffix}"][sel][order] * scale, label=n, lw=1)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(ncol=8, fontsize=8, loc="upper right")
    axes[-1].set_xlabel("cam angle at the input end [deg] (0 = cylinder 1 firing TDC)")
    axes[-1].set_xlim(0, 360)
    rpm = np.mean(w) * 30 / np.pi
    fig.suptitle(f"{meta.get('engine', '')} — {rpm:.0f} r/min cam — model: {meta.get('model', '?')}",
                 fontsize=11)
    fig.tight_layout()
    fig.savefig(a.png + ".partial.png", dpi=110)
    import os
    os.replace(a.png + ".partial.png", a.png)
    print(f"  wrote {a.png}")


if __name__ == "__main__":
    main()
