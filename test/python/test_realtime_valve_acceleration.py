"""The real-time model's valve acceleration against the reference model's, both low-passed at
the cut-off (4th-order Butterworth, zero phase, scipy), over the last revolution of In.2 alone
at 700 r/min (the fourth): the issue's measure (Pearson r >= 0.95, NRMSE <= 10 %) is NOT met
over the whole cycle (r 0.89, NRMSE 0.47 with the seat's bounces, RealtimeModelOptions::
seat_bounces; 0.82 and 0.59 with plastic seat impacts: README, "Two models"), and cannot be
against one revolution of the reference: the reference agrees with its own previous revolution
only to r 0.76, NRMSE 0.65 (the valve's bounces on its seat differ from one closing to the next;
the same at rtol 1e-8). Asserted: the real-time model agrees with the reference at least as
well as the reference with itself, and the measured levels are held. Away from the seat's
events (the valve leaving and reaching its seat, and its bounces there, in the reference) the
issue's measure holds (r 0.999, NRMSE 0.067 with the default matched-Verlet scheme at one 50 us
step per sample; plain Verlet gave 0.098 at 25 us and 0.129 at 50 us, its dispersion of the
spring's surge modes), and is asserted.

The issue's spectral measure over the synchronous cycle (the last two revolutions resampled by
cam angle and averaged, their cam harmonics up to the cut-off, all but one of them within 40 dB
of the largest): within 2 dB at the valve-train mode (the reference's largest harmonic from 600
to 850 Hz, 677 Hz: measured +0.2 dB, asserted), and at 160 of the 341 harmonics (85 with plastic
seat impacts), held. Which revolutions are averaged moves that count by tens: the reference's
own cycle-to-cycle scatter."""
import numpy as np
import pytest

from conftest import CONFIG, run_valvetrain

signal = pytest.importorskip("scipy.signal")

SEAT_EVENT_WINDOW_S = 0.5e-3  # either side of each time the reference's valve leaves or reaches its seat
OFF_SEAT_M = 2e-6             # valve lift that counts as off its seat (above its static seat compression)


def valve_signals(tmp_path, model):
    csv = tmp_path / f"{model}.csv"
    run_valvetrain("simulate", CONFIG, "--model", model, "--active", "In.2", "--cam-rpm", 700, "--duration", 0.35,
                   "--out", csv, "--quiet", check=True)
    lines = [l for l in csv.read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    data = np.genfromtxt(lines[1:], delimiter=",")
    column = lambda name: data[:, head.index(name)]  # noqa: E731
    return (column("time_s"), column("In.2.valve_accel_mps2"), column("In.2.valve_disp_m"),
            np.unwrap(column("cam_angle_rad")))


def agreement(a, b):
    return np.corrcoef(a, b)[0, 1], np.sqrt(np.mean((b - a) ** 2) / np.mean(a ** 2))


def test_the_valve_acceleration_below_the_cut_off_holds_what_is_measured(tmp_path):
    t, ref, lift, angle = valve_signals(tmp_path, "reference")
    t_rt, rt, _, angle_rt = valve_signals(tmp_path, "realtime")
    assert np.array_equal(t, t_rt)
    sos = signal.butter(4, 4000.0, fs=20000.0, output="sos")
    last = t > t[-1] - 60 / 700
    a, b = signal.sosfiltfilt(sos, ref)[last], signal.sosfiltfilt(sos, rt)[last]
    r, nrmse = agreement(a, b)
    print(f"In.2 700 r/min valve acceleration below 4 kHz: r {r:.3f}, NRMSE {nrmse:.3f} (issue: 0.95, 0.10)")
    # The reference against its own previous revolution, resampled on the same cam angles.
    previous = np.interp(angle[last] - 2 * np.pi, angle, signal.sosfiltfilt(sos, ref))
    r_self, nrmse_self = agreement(a, previous)
    print(f"  the reference against its previous revolution: r {r_self:.3f}, NRMSE {nrmse_self:.3f}")
    assert r >= r_self and nrmse <= nrmse_self  # measured 0.888 against 0.763, 0.469 against 0.647
    assert r > 0.86 and nrmse < 0.50  # measured 0.888, 0.469: held

    tl = t[last]
    off_seat = lift[last] > OFF_SEAT_M
    events = tl[1:][np.diff(off_seat.astype(int)) != 0]
    assert len(events) >= 2, "the reference's valve neither left nor reached its seat in the cycle"
    away = np.all(np.abs(tl[:, None] - events[None, :]) > SEAT_EVENT_WINDOW_S, axis=1)
    r_away, nrmse_away = agreement(a[away], b[away])
    near = ~away
    share = np.sum(a[near] ** 2) / np.sum(a ** 2)
    print(f"  away from the reference's {len(events)} seat events (+-{SEAT_EVENT_WINDOW_S * 1e3:.1f} ms, "
          f"{100 * away.mean():.0f} % of the cycle): r {r_away:.3f}, NRMSE {nrmse_away:.3f}; "
          f"the events hold {100 * share:.0f} % of the reference's energy")
    assert r_away >= 0.95  # the correlation, away from the seat (measured 0.999)
    assert nrmse_away < 0.09  # measured 0.067 (0.075 before the shaft's support modes): the 10 % met there (plain Verlet: 0.098, 0.129 at 50 us)

    # The spectra over the synchronous cycle: cam harmonics of each model's low-passed signal.
    la, lb = (harmonic_levels_db(signal.sosfiltfilt(sos, x), phi) for x, phi in ((ref, angle), (rt, angle_rt)))
    harmonic_hz = np.arange(1, len(la) + 1) * 700 / 60
    counted = la > la.max() - 40
    within = counted & (np.abs(lb - la) <= 2)
    print(f"  cam harmonics to 4 kHz within 40 dB of the largest: {counted.sum()}, within 2 dB: {within.sum()}")
    for lo, hi in ((0, 500), (500, 1000), (1000, 3000), (3000, 4000)):
        band = counted & (harmonic_hz >= lo) & (harmonic_hz < hi)
        print(f"    {lo}-{hi} Hz: {band.sum()} harmonics, {np.sum(within & band)} within 2 dB, median "
              f"{np.median(lb[band] - la[band]):+.1f} dB")
    mode = np.flatnonzero((harmonic_hz > 600) & (harmonic_hz < 850))
    peak = mode[np.argmax(la[mode])]
    print(f"  valve-train mode (the reference's largest harmonic from 600 to 850 Hz, {harmonic_hz[peak]:.0f} Hz): "
          f"{lb[peak] - la[peak]:+.2f} dB")
    assert abs(lb[peak] - la[peak]) <= 2.0  # the 2 dB at the valve-train mode (measured +0.2 dB)
    assert within.sum() >= 140  # measured 160 of 341: held


def harmonic_levels_db(x, angle, revolutions=2, per_revolution=2048):
    """Cam harmonics 1 .. 342 (to 4 kHz at 700 r/min) of x over its last whole revolutions, x
    resampled on a uniform grid of the cam angle and averaged over them (time-synchronous)."""
    last = np.floor(angle[-1] / (2 * np.pi))
    grid = 2 * np.pi * (last - revolutions) + np.arange(revolutions * per_revolution) * 2 * np.pi / per_revolution
    cycle = np.interp(grid, angle, x).reshape(revolutions, per_revolution).mean(axis=0)
    amplitude = 2 * np.abs(np.fft.rfft(cycle)) / per_revolution
    harmonics = int(4000.0 / (700 / 60))
    return 20 * np.log10(amplitude[1:harmonics + 1] + 1e-30)
