#!/usr/bin/env python3
"""Issue 4's valve-acceleration measure, the real-time model against the reference: both
low-passed at the cut-off (4th-order Butterworth, zero phase), resampled by cam angle over the
revolutions after the first and averaged into one synchronous cycle; Pearson r and NRMSE over
it, the cam harmonics' levels to the cut-off, and where in the cycle the residual lies. The
reference runs at 200 kHz and is low-passed there (its valve rings at 10-18 kHz after each seat
impact, which 20 kHz point samples fold into the band); the real-time model at its own 20 kHz.

The functions are test_realtime_valve_acceleration.py's measure; run as a script, it runs both
models and draws the comparison (the cycle, the landing, the residual, the harmonics):

usage: valve_acceleration_cycle.py VALVETRAIN CONFIG OUT.png [--element In.2] [--active LIST|all]
                                   [--cam-rpm 700] [--revolutions 8] [--cutoff 4000] [--work DIR]
(--active: the elements simulated, default the measured one alone)"""
import argparse
import pathlib
import subprocess
import sys
import tempfile

import numpy as np

FINE_HZ = 200000.0         # the reference's sample rate, and the grid cycles() resamples on
SAMPLE_HZ = 20000.0        # the real-time model's (one step per sample)
PER_REVOLUTION = 4096      # the synchronous cycle's cam-angle grid
OFF_SEAT_M = 2e-6          # valve lift that counts as off its seat (above its static seat compression)

def low_passed(x, sample_hz, cutoff_hz):
    """x through a 4th-order Butterworth low-pass at cutoff_hz, zero phase (NaN read as 0)."""
    from scipy import signal
    return signal.sosfiltfilt(signal.butter(4, cutoff_hz, fs=sample_hz, output="sos"), np.nan_to_num(x))


def agreement(reference, other):
    """Pearson r and the RMS of the difference over the reference's RMS."""
    return np.corrcoef(reference, other)[0, 1], np.sqrt(np.mean((other - reference) ** 2) / np.mean(reference ** 2))


def cycles(x, t, rpm, first, count):
    """x on PER_REVOLUTION cam angles per revolution over revolutions first .. first+count-1
    (the cam turning at a constant rpm), one row per revolution. x band-limited to the cut-off
    and sampled at 5 times it or more: brought to FINE_HZ by polyphase interpolation first, so
    the linear interpolation onto the angle grid adds nothing."""
    from scipy import signal
    fs = 1.0 / (t[1] - t[0])
    up = int(round(FINE_HZ / fs))
    if up > 1:
        x, t = signal.resample_poly(x, up, 1), t[0] + np.arange(len(x) * up) / FINE_HZ
    grid = (first + np.arange(count * PER_REVOLUTION) / PER_REVOLUTION) * (60.0 / rpm)
    return np.interp(grid, t, x).reshape(count, PER_REVOLUTION)


def harmonic_levels_db(cycle, rpm, cutoff_hz):
    """Levels [dB] of the cam harmonics 1 .. up to the cut-off of one synchronous cycle."""
    amplitude = 2 * np.abs(np.fft.rfft(cycle)) / len(cycle)
    return 20 * np.log10(amplitude[1:int(cutoff_hz / (rpm / 60)) + 1] + 1e-30)


def seat_windows(displacement_cycle, rpm):
    """Cam-angle windows [deg] (from, to, name) around the valve's opening (+-0.5 ms of where it
    leaves its seat) and its closing (0.5 ms before it reaches the seat to 2 ms after: the
    landing and its bounces), from one synchronous cycle of the valve's displacement."""
    off = displacement_cycle > OFF_SEAT_M
    top = int(np.argmax(displacement_cycle))
    n = len(off)
    landing = next(i % n for i in range(top, top + n) if not off[i % n])
    opening = next(i % n for i in range(top, top - n, -1) if not off[i % n])
    deg_per_s = rpm / 60.0 * 360.0
    at = lambda i: i / n * 360.0  # noqa: E731
    return ((at(opening) - 0.5e-3 * deg_per_s, at(opening) + 0.5e-3 * deg_per_s, "opening"),
            (at(landing) - 0.5e-3 * deg_per_s, at(landing) + 2e-3 * deg_per_s, "landing and bounces"))


def residual_by_angle(reference_cycle, other_cycle, windows):
    """The share of the squared residual over the cycle within each (from, to, name) window of
    cam angle [deg] (taken modulo 360), and in the rest: a list of (name, share)."""
    deg = np.arange(len(reference_cycle)) / len(reference_cycle) * 360.0
    error = (other_cycle - reference_cycle) ** 2
    rest = np.ones(len(deg), bool)
    out = []
    for lo, hi, name in windows:
        inside = ((deg - lo) % 360.0) < (hi - lo)
        rest &= ~inside
        out.append((name, float(error[inside].sum() / error.sum())))
    return out + [("elsewhere", float(error[rest].sum() / error.sum()))]

def simulate(valvetrain, config, model, element, rpm, revolutions, sample_hz, out, active=None):
    """One run's time, valve acceleration and valve displacement of `element`, with the elements
    `active` ("all", a comma-separated list, or None for `element` alone)."""
    selection = [] if active == "all" else ["--active", active or element]
    p = subprocess.run([valvetrain, "simulate", config, "--model", model, *selection, "--cam-rpm", str(rpm),
                        "--duration", str((revolutions + 0.1) * 60 / rpm), "--sample-rate", str(sample_hz),
                        "--out", str(out), "--quiet"], capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"valve_acceleration_cycle: valvetrain simulate --model {model} failed ({p.returncode}):\n{p.stderr}")
    lines = [line for line in out.read_text().splitlines() if not line.startswith("#")]
    head = lines[0].split(",")
    columns = ("time_s", f"{element}.valve_accel_mps2", f"{element}.valve_disp_m")
    missing = [c for c in columns if c not in head]
    if missing:
        sys.exit(f"valve_acceleration_cycle: {out}: no column {', '.join(missing)} (is {element} an element?)")
    data = np.genfromtxt(lines[1:], delimiter=",")
    return [data[:, head.index(c)] for c in columns]


def plot(path, rpm, cutoff_hz, reference_cycle, realtime_cycle, windows, title):
    """The two synchronous cycles (whole and around the valve's closing, the second of
    `windows`), their difference there, and the cam harmonics' levels with the issue's 2 dB
    band, into a PNG."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    deg = np.arange(len(reference_cycle)) / len(reference_cycle) * 360.0
    r, nrmse = agreement(reference_cycle, realtime_cycle)
    fig, ax = plt.subplots(4, 1, figsize=(11, 13))
    closing = windows[1][:2]
    for a, (lo, hi) in zip(ax[:2], ((0, 360), closing)):
        a.plot(deg, reference_cycle, "k-", lw=1.2, label="reference (200 kHz, low-passed)")
        a.plot(deg, realtime_cycle, "C1--", lw=1.2, label="real-time model (20 kHz, low-passed)")
        a.set_xlim(lo, hi)
        a.set_ylabel("valve acceleration [m/s$^2$]")
        a.grid(alpha=0.3)
    ax[0].set_title(f"{title}: r {r:.3f}, NRMSE {100 * nrmse:.1f} % over the synchronous cycle (issue 4: 0.95, 10 %)")
    ax[0].legend(loc="upper right")
    ax[1].set_title("around the valve's closing")
    ax[2].plot(deg, realtime_cycle - reference_cycle, "C3-", lw=1)
    shares = residual_by_angle(reference_cycle, realtime_cycle, windows)
    ax[2].set_title("real-time minus reference; the residual's share: " +
                    ", ".join(f"{name} {100 * s:.0f} %" for name, s in shares if s >= 0.005))
    ax[2].set_xlim(*closing)
    ax[2].set_xlabel("cam angle [deg]")
    ax[2].set_ylabel("difference [m/s$^2$]")
    ax[2].grid(alpha=0.3)
    la = harmonic_levels_db(reference_cycle, rpm, cutoff_hz)
    lb = harmonic_levels_db(realtime_cycle, rpm, cutoff_hz)
    hz = np.arange(1, len(la) + 1) * rpm / 60
    counted = la > la.max() - 40
    within = counted & (np.abs(lb - la) <= 2)
    ax[3].plot(hz[counted], lb[counted] - la[counted], "C0.", ms=3,
               label=f"{within.sum()} of {counted.sum()} harmonics within 40 dB of the largest are within 2 dB")
    ax[3].axhspan(-2, 2, color="C2", alpha=0.15)
    ax[3].set_xlabel("cam harmonic [Hz]")
    ax[3].set_ylabel("real-time minus reference [dB]")
    ax[3].set_ylim(-8, 8)
    ax[3].legend(loc="upper left")
    ax[3].grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("valvetrain")
    ap.add_argument("config")
    ap.add_argument("out_png")
    ap.add_argument("--element", default="In.2", help="the element measured (default In.2)")
    ap.add_argument("--active", help="the elements simulated: all, or a list (default the measured one alone)")
    ap.add_argument("--cam-rpm", type=float, default=700.0)
    ap.add_argument("--revolutions", type=int, default=8, help="the first settles the start (default 8)")
    ap.add_argument("--cutoff", type=float, default=4000.0, help="the low-pass [Hz] (default 4000, the model's)")
    ap.add_argument("--work", help="where the runs' CSVs go (default a temporary directory)")
    a = ap.parse_args()
    if a.revolutions < 2:
        ap.error("--revolutions must be at least 2 (the first settles the start)")
    if not a.cam_rpm > 0:
        ap.error("--cam-rpm must be positive")
    with tempfile.TemporaryDirectory() as tmp:
        work = pathlib.Path(a.work or tmp)
        work.mkdir(parents=True, exist_ok=True)
        t_ref, acc_ref, disp_ref = simulate(a.valvetrain, a.config, "reference", a.element, a.cam_rpm, a.revolutions,
                                     FINE_HZ, work / "reference.csv", a.active)
        t_rt, acc_rt, _ = simulate(a.valvetrain, a.config, "realtime", a.element, a.cam_rpm, a.revolutions,
                                   SAMPLE_HZ, work / "realtime.csv", a.active)
    n = a.revolutions - 1
    reference_cycle = cycles(low_passed(acc_ref, FINE_HZ, a.cutoff), t_ref, a.cam_rpm, 1, n).mean(axis=0)
    realtime_cycle = cycles(low_passed(acc_rt, SAMPLE_HZ, a.cutoff), t_rt, a.cam_rpm, 1, n).mean(axis=0)
    windows = seat_windows(cycles(disp_ref, t_ref, a.cam_rpm, 1, n).mean(axis=0), a.cam_rpm)
    r, nrmse = agreement(reference_cycle, realtime_cycle)
    title = f"{a.element} at {a.cam_rpm:g} r/min" + (f" ({a.active} active)" if a.active else "")
    print(f"{title}, revolutions 2-{a.revolutions}: r {r:.3f}, NRMSE {nrmse:.3f}")
    for (name, share), (lo, hi) in zip(residual_by_angle(reference_cycle, realtime_cycle, windows),
                                       [w[:2] for w in windows] + [(None, None)]):
        where = f" ({lo % 360:.1f}-{hi % 360:.1f} deg)" if lo is not None else ""
        print(f"  {name}{where}: {100 * share:.0f} % of the residual")
    plot(a.out_png, a.cam_rpm, a.cutoff, reference_cycle, realtime_cycle, windows, title)
    print(f"wrote {a.out_png}")


if __name__ == "__main__":
    main()
