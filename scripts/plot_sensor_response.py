#!/usr/bin/python3
"""Each virtual sensor's frequency response (valvetrain sensors --response DIR) as a PNG: gain and
phase against frequency, the configured dynamics beside the discrete chain that emulates it.
Usage: plot_sensor_response.py RESPONSE_DIR OUT_DIR"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

src, out = pathlib.Path(sys.argv[1]), pathlib.Path(sys.argv[2])
out.mkdir(parents=True, exist_ok=True)
for csv in sorted(src.glob("*.csv")):
    title = csv.read_text().splitlines()[0].lstrip("# ")
    d = np.genfromtxt(csv, delimiter=",", skip_header=1, names=True)
    fig, (g, p) = plt.subplots(2, 1, figsize=(7, 5.5), sharex=True)
    g.semilogx(d["frequency_hz"], d["configured_gain_db"], label="configured (analog)")
    g.semilogx(d["frequency_hz"], d["chain_gain_db"], "--", label="emulating chain (20 kHz grid)")
    g.set_ylabel("gain [dB]")
    g.grid(True, which="both", alpha=0.3)
    g.legend(loc="lower left", fontsize=8)
    p.semilogx(d["frequency_hz"], d["configured_phase_deg"])
    p.semilogx(d["frequency_hz"], d["chain_phase_deg"], "--")
    p.set_ylabel("phase [deg] (latency included)")
    p.set_xlabel("frequency [Hz]")
    p.grid(True, which="both", alpha=0.3)
    band = min(0.3 * 20000, d["frequency_hz"][-1])  # the chain is specified to 0.3 x the 20 kHz grid
    for ax in (g, p):
        ax.axvline(band, color="grey", lw=0.8, ls=":")
    g.text(band, g.get_ylim()[0], " specified to here", fontsize=7, color="grey", va="bottom")
    fig.suptitle(title.replace("; ", "\n", 1), fontsize=8)
    fig.tight_layout()
    fig.savefig(out / (csv.stem + ".png"), dpi=90)
    plt.close(fig)
    print(f"wrote {out / (csv.stem + '.png')}")
