#!/usr/bin/env python3
"""Work-precision plot of the real-time model against its cut-off frequency, from the
"cutoff" object of bench/results.json (make bench, bench_cutoff): real-time factor with eight
elements against the normal-force error of In.2 at 700 r/min.

usage: plot_work_precision.py [bench/results.json] [bench/work_precision.png]"""
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import matplotlib.ticker  # noqa: E402


def main(results, png):
    rows = [r for r in json.load(open(results))["cutoff"]["rows"] if "unstable" not in r]
    rtf = [r["real_time_factor_8_elements"] for r in rows]
    err = [100 * r["force_rms_error_in2_700rpm"] for r in rows]
    fig, ax = plt.subplots(figsize=(6, 4))
    ax.loglog(err, rtf, "o-")
    # The errors span less than a decade: plain numbers on both axes, not powers of ten.
    for axis in (ax.xaxis, ax.yaxis):
        axis.set_major_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
        axis.set_minor_formatter(matplotlib.ticker.FormatStrFormatter("%g"))
    ax.tick_params(axis="x", which="minor", labelsize=7)
    for i, (r, x, y) in enumerate(zip(rows, err, rtf)):  # labels above and below in turn: neighbours sit close
        ax.annotate(f"{r['cutoff_hz'] / 1000:g} kHz", (x, y), textcoords="offset points",
                    xytext=(5, 5 if i % 2 == 0 else -13))
    ax.axhline(20, color="r", lw=0.8, ls="--", label="bar: real-time factor 20")
    ax.set_xlabel("normal-force error, In.2 at 700 r/min [% of peak, RMS]")
    ax.set_ylabel("real-time factor, 8 elements at 1100 r/min")
    ax.set_title("real-time model: cost against error by cut-off")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper right", bbox_to_anchor=(1.0, 0.9))
    fig.tight_layout()
    fig.savefig(png, dpi=110)
    print(f"wrote {png}")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "bench/results.json",
         sys.argv[2] if len(sys.argv) > 2 else "bench/work_precision.png")
