"""The real-time model's valve acceleration against the reference model's, both low-passed at
the cut-off (4th-order Butterworth, zero phase, scipy), In.2 alone at 700 r/min over eight
revolutions, the issue's measures over the synchronous cam cycle (revolutions 2-8 resampled by
cam angle and averaged) and over the last revolution alone.

The reference is run at 200 kHz and low-passed there, then taken on the 20 kHz grid: its valve
rings at 10-18 kHz after each seat impact, and 20 kHz point samples of that fold it into the
band below 4 kHz (a 16 kHz ringing reads as 4 kHz), differently from one revolution to the next
as the samples fall on the cycle (at 700 r/min they repeat every seven revolutions). Through 20
kHz samples the reference agreed with its own previous revolution only to r 0.78, NRMSE 0.63,
which earlier sessions took for the reference not repeating itself; low-passed before it is
sampled it repeats to r 0.99999, NRMSE 0.004 (asserted). The real-time model's output is its
own steps (50 us), its modes below 5 kHz and its seat impacts, each sample the valve's mean
acceleration over the step either side of it (test_realtime_model: EachSamplesValveAccelerationIsTheValvesMeanAccelerationAroundIt).

Measured: over the synchronous cycle r 0.988 (the issue's 0.95 met, asserted), NRMSE 0.158 (the
issue's 10 % not met, held; 0.171 when a sample took the acceleration after a base switch
rather than the mean either side of it); the last revolution alone r 0.965, NRMSE 0.274 (the
real-time model's seat events move by how its steps fall on them: its revolutions against the
reference's cycle NRMSE 0.16-0.27); against the 20 kHz point samples r 0.90, NRMSE 0.45.
Most of what is left is the valve's closing (the residual's energy: 89 % from 0.5 ms before the
reference's valve reaches its seat to 2 ms after, 191.3-201.8 deg; 4 % at the opening; printed):
the valve's landing at 193.3 deg and its bounces, the real-time model's first bounce 39 um high
against the reference's 31, its last landing at 195.7 deg against 196.6).
Away from those seat events the issue's measure holds (r 0.999, NRMSE 0.068, asserted).
With the opt-in landing base (--landing-cutoff-hz 20000: the valve lands on the whole chain,
sub-stepped, its pushrod's contacts unilateral; README, "The landing base") r 0.997, NRMSE
0.086: the issue's measure, asserted (0.126 when its samples were point samples of its modes
below 10 kHz: its 30-50 us seat pulses caught or missed by the 20 kHz samples; 0.080 with its
pushrod's contacts held closed).
Spectra over the synchronous cycle: within 2 dB at the valve-train mode (+0.48 dB, asserted)
and at 302 of the 338 cam harmonics within 40 dB of the largest: to 3 kHz at 256 of 256
(asserted), 3-4 kHz at 46 of 82, median +1.3 dB (held); with the landing base 301 of 338."""
import sys

import numpy as np
import pytest

from conftest import CONFIG, SOURCE_DIR, run_valvetrain

signal = pytest.importorskip("scipy.signal")
sys.path.insert(0, str(SOURCE_DIR / "scripts"))
import valve_acceleration_cycle as measure  # noqa: E402  the measure's functions (make fidelity draws it)

RPM = 700
REVOLUTIONS = 8               # the first settles the start; 2-8 make the synchronous cycle
DURATION_S = 0.7              # the eight and a little
SAMPLE_HZ = 20000.0           # the real-time model's output grid (one step per sample)
REFERENCE_HZ = 200000.0       # the reference's, above its valve's ringing (10-18 kHz)
CUTOFF_HZ = 4000.0
SEAT_EVENT_WINDOW_S = 0.5e-3  # either side of each time the reference's valve leaves or reaches its seat
OFF_SEAT_M = 2e-6             # valve lift that counts as off its seat (above its static seat compression)


def simulate(tmp_path, model, sample_hz, *extra):
    csv = tmp_path / f"{model}{len(extra)}.csv"
    run_valvetrain("simulate", CONFIG, "--model", model, "--active", "In.2", "--cam-rpm", RPM,
                   "--duration", DURATION_S, "--sample-rate", sample_hz, "--out", csv,
                   "--quiet", *extra, check=True)
    lines = [l for l in csv.read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    data = np.genfromtxt(lines[1:], delimiter=",")
    return {name: data[:, head.index(name)] for name in ("time_s", "In.2.valve_accel_mps2", "In.2.valve_disp_m")}


def low_passed(x, sample_hz):
    return measure.low_passed(x, sample_hz, CUTOFF_HZ)


agreement = measure.agreement


def cycles(x, t, first, count):
    return measure.cycles(x, t, RPM, first, count)


def test_the_valve_acceleration_below_the_cut_off_against_the_reference(tmp_path):
    ref = simulate(tmp_path, "reference", REFERENCE_HZ)
    rt = simulate(tmp_path, "realtime", SAMPLE_HZ)
    a_fine = low_passed(ref["In.2.valve_accel_mps2"], REFERENCE_HZ)
    a = a_fine[::10]
    t = rt["time_s"]
    assert np.allclose(ref["time_s"][::10], t, atol=1e-12, rtol=0), "the two models' sample grids differ"
    b = low_passed(rt["In.2.valve_accel_mps2"], SAMPLE_HZ)

    # The reference repeats itself once low-passed before it is sampled; through 20 kHz point
    # samples it does not (its ringing folded into the band), printed beside.
    point = low_passed(ref["In.2.valve_accel_mps2"][::10], SAMPLE_HZ)
    own = cycles(a_fine, ref["time_s"], REVOLUTIONS - 2, 2)
    own_point = cycles(point, t, REVOLUTIONS - 2, 2)
    r_self, nrmse_self = agreement(own[1], own[0])
    r_point, nrmse_point = agreement(own_point[1], own_point[0])
    print(f"In.2 {RPM} r/min, the reference's last revolution against its previous: r {r_self:.5f}, NRMSE "
          f"{nrmse_self:.4f} (through 20 kHz point samples: r {r_point:.3f}, NRMSE {nrmse_point:.3f})")
    assert r_self > 0.9999 and nrmse_self < 0.02  # measured 0.99999, 0.004

    # The measure over the synchronous cycle, and over the last revolution alone.
    cycle_a = cycles(a_fine, ref["time_s"], 1, REVOLUTIONS - 1).mean(axis=0)
    per_revolution_b = cycles(b, t, 1, REVOLUTIONS - 1)
    r, nrmse = agreement(cycle_a, per_revolution_b.mean(axis=0))
    each = [agreement(cycle_a, x)[1] for x in per_revolution_b]
    last = t > t[-1] - 60 / RPM
    r_last, nrmse_last = agreement(a[last], b[last])
    r_point_last, nrmse_point_last = agreement(point[last], b[last])
    print(f"  valve acceleration below {CUTOFF_HZ:.0f} Hz over the synchronous cycle (revolutions 2-{REVOLUTIONS}): "
          f"r {r:.3f}, NRMSE {nrmse:.3f} (issue: 0.95, 0.10); each real-time revolution against it: NRMSE "
          f"{min(each):.3f}-{max(each):.3f}")
    print(f"  the last revolution alone: r {r_last:.3f}, NRMSE {nrmse_last:.3f} (against the reference's 20 kHz "
          f"point samples: r {r_point_last:.3f}, NRMSE {nrmse_point_last:.3f})")
    assert r >= 0.95  # the correlation over the synchronous cycle (measured 0.988)
    # Held: the 10 % is not met (measured 0.158; the last revolution alone r 0.965, NRMSE 0.274).
    assert nrmse < 0.19 and r_last > 0.94 and nrmse_last < 0.33

    # Away from the reference's seat events (its valve leaving and reaching the seat).
    tl = t[last]
    off_seat = ref["In.2.valve_disp_m"][::10][last] > OFF_SEAT_M
    events = tl[1:][np.diff(off_seat.astype(int)) != 0]
    assert len(events) >= 2, "the reference's valve neither left nor reached its seat in the cycle"
    away = np.all(np.abs(tl[:, None] - events[None, :]) > SEAT_EVENT_WINDOW_S, axis=1)
    r_away, nrmse_away = agreement(a[last][away], b[last][away])
    share = np.sum(a[last][~away] ** 2) / np.sum(a[last] ** 2)
    print(f"  away from the reference's {len(events)} seat events (+-{SEAT_EVENT_WINDOW_S * 1e3:.1f} ms, "
          f"{100 * away.mean():.0f} % of the cycle): r {r_away:.3f}, NRMSE {nrmse_away:.3f}; "
          f"the events hold {100 * share:.0f} % of the reference's energy")
    assert r_away >= 0.95 and nrmse_away <= 0.10  # the measure, away from the seat (0.999, 0.06)

    # With each landing on the whole chain (--landing-cutoff-hz 20000, opt-in: README, "Two
    # models"): the valve's bounces kept, the issue's measure met (measured r 0.997, NRMSE 0.086).
    landing = simulate(tmp_path, "realtime", SAMPLE_HZ, "--landing-cutoff-hz", 20000)
    b_landing = cycles(low_passed(landing["In.2.valve_accel_mps2"], SAMPLE_HZ), t, 1, REVOLUTIONS - 1).mean(axis=0)
    r_landing, nrmse_landing = agreement(cycle_a, b_landing)
    la, lb = harmonic_levels_db(cycle_a), harmonic_levels_db(b_landing)
    counted = la > la.max() - 40
    print(f"  with the landing base (--landing-cutoff-hz 20000): r {r_landing:.3f}, NRMSE {nrmse_landing:.3f}; cam "
          f"harmonics within 2 dB {np.sum(counted & (np.abs(lb - la) <= 2))} of {counted.sum()}")
    assert r_landing >= 0.95 and nrmse_landing <= 0.10  # the measure

    # The spectra over the synchronous cycle: its cam harmonics up to the cut-off.
    la, lb = harmonic_levels_db(cycle_a), harmonic_levels_db(per_revolution_b.mean(axis=0))
    harmonic_hz = np.arange(1, len(la) + 1) * RPM / 60
    counted = la > la.max() - 40
    within = counted & (np.abs(lb - la) <= 2)
    print(f"  cam harmonics to {CUTOFF_HZ:.0f} Hz within 40 dB of the largest: {counted.sum()}, within 2 dB: "
          f"{within.sum()}")
    for lo, hi in ((0, 500), (500, 1000), (1000, 3000), (3000, 4000)):
        band = counted & (harmonic_hz >= lo) & (harmonic_hz < hi)
        print(f"    {lo}-{hi} Hz: {band.sum()} harmonics, {np.sum(within & band)} within 2 dB, median "
              f"{np.median(lb[band] - la[band]):+.1f} dB")
    mode = np.flatnonzero((harmonic_hz > 600) & (harmonic_hz < 850))
    peak = mode[np.argmax(la[mode])]
    print(f"  valve-train mode (the reference's largest harmonic from 600 to 850 Hz, {harmonic_hz[peak]:.0f} Hz): "
          f"{lb[peak] - la[peak]:+.2f} dB")
    assert abs(lb[peak] - la[peak]) <= 2.0  # the 2 dB at the valve-train mode
    below_3k = counted & (harmonic_hz < 3000)
    assert np.sum(within & below_3k) >= 0.95 * below_3k.sum()  # the 2 dB to 3 kHz, all but a few
    assert within.sum() >= 0.85 * counted.sum()  # all bands (measured 302 of 338): held

    # Where in the cycle the residual lies (the windows from the reference's own valve lift), and
    # the comparison drawn as make fidelity draws it.
    windows = measure.seat_windows(cycles(ref["In.2.valve_disp_m"], ref["time_s"], 1, REVOLUTIONS - 1).mean(axis=0), RPM)
    (open_from, open_to, _), (closing_from, closing_to, _) = windows
    assert open_from < 86.3 < open_to and closing_from < 193.3 < closing_to  # where the valve leaves and reaches its seat
    shares = measure.residual_by_angle(cycle_a, per_revolution_b.mean(axis=0), windows)
    print("  the residual's share: " + ", ".join(f"{name} {100 * share:.0f} %" for name, share in shares))
    assert abs(sum(share for _, share in shares) - 1.0) < 1e-9
    png = tmp_path / "valve_acceleration.png"
    measure.plot(png, RPM, CUTOFF_HZ, cycle_a, per_revolution_b.mean(axis=0), windows, "In.2 at 700 r/min")
    assert png.stat().st_size > 10000



def harmonic_levels_db(cycle):
    return measure.harmonic_levels_db(cycle, RPM, CUTOFF_HZ)
