#!/usr/bin/env python3
"""What the real-time model leaves out above its cut-off: the valve acceleration and the cam
normal force of In.2 at 700 r/min, reference against real-time model, as power spectra
(averaged Hann-windowed periodograms of one cam revolution each, after the first), with the
cut-off marked; prints the share of the reference's power above the cut-off. The reference is
sampled at 200 kHz, above its contacts' and valve's modes (6-18 kHz): at the real-time model's
20 kHz they would fold below 10 kHz; the real-time model at its own 20 kHz (one step a sample).

usage: plot_cutoff_spectrum.py VALVETRAIN CONFIG OUT.png [--cutoff-hz 4000]"""
import subprocess
import sys
import tempfile
from pathlib import Path

import matplotlib
import numpy as np

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

RATE = {"reference": 200000.0, "realtime": 20000.0}
RPM = 700.0


def run(valvetrain, config, model, out, cutoff):
    args = [valvetrain, "simulate", config, "--model", model, "--cam-rpm", str(RPM), "--active", "In.2",
            "--duration", "0.6", "--sample-rate", str(RATE[model]), "--out", str(out), "--quiet"]
    if model == "realtime":
        args += ["--cutoff-hz", str(cutoff)]
    subprocess.run(args, check=True)
    lines = [l for l in open(out) if not l.startswith("#")]
    head = lines[0].strip().split(",")
    data = np.array([[float(x) for x in l.split(",")] for l in lines[1:]])
    return {h: data[:, i] for i, h in enumerate(head)}


def spectrum(x, rate):
    """Power spectral density [unit^2/Hz], so that the two sample rates compare."""
    period_samples = int(round(rate * 60.0 / RPM))
    segs = [x[k:k + period_samples] for k in range(period_samples, len(x) - period_samples + 1, period_samples)]
    w = np.hanning(period_samples)
    p = np.mean([np.abs(np.fft.rfft((s - s.mean()) * w)) ** 2 for s in segs], axis=0) / (rate * np.sum(w ** 2))
    return np.fft.rfftfreq(period_samples, 1 / rate), p


def main(valvetrain, config, png, cutoff):
    with tempfile.TemporaryDirectory() as d:
        ref = run(valvetrain, config, "reference", Path(d) / "ref.csv", cutoff)
        rt = run(valvetrain, config, "realtime", Path(d) / "rt.csv", cutoff)
    fig, axes = plt.subplots(2, 1, figsize=(8, 6.5), sharex=True)
    for ax, col, label in zip(axes, ["In.2.valve_accel_mps2", "In.2.normal_force_N"],
                              ["valve acceleration", "cam normal force"]):
        f, p_ref = spectrum(ref[col], RATE["reference"])
        f_rt, p_rt = spectrum(rt[col], RATE["realtime"])
        above = p_ref[f > cutoff].sum() / p_ref.sum()
        print(f"{label}: {100 * above:.2f} % of the reference's power lies above {cutoff:g} Hz")
        ax.semilogy(f, p_ref, lw=0.8, label="reference (sampled at 200 kHz)")
        ax.semilogy(f_rt, p_rt, lw=0.8, label=f"real-time ({cutoff / 1000:g} kHz cut-off, its 20 kHz steps)")
        ax.axvline(cutoff, color="k", ls="--", lw=0.8)
        ax.set_ylabel(f"{label}\npower spectral density")
        ax.set_title(f"{label}: {100 * above:.1f} % of the reference's power above the cut-off", fontsize=9)
        ax.grid(True, alpha=0.3)
        ax.legend(fontsize=8)
    axes[-1].set_xlabel("frequency [Hz] (In.2 alone, 700 r/min, averaged over cam revolutions)")
    axes[-1].set_xlim(0, 25000)
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print(f"wrote {png}")


if __name__ == "__main__":
    cut = 4000.0
    if "--cutoff-hz" in sys.argv:
        cut = float(sys.argv[sys.argv.index("--cutoff-hz") + 1])
    main(sys.argv[1], sys.argv[2], sys.argv[3], cut)
