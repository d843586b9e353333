"""The real-time model's valve acceleration against the reference model's, both low-passed at
the cut-off (4th-order Butterworth, zero phase, scipy), over the settled second revolution of
In.2 alone at 700 r/min: the issue's measure (Pearson r >= 0.95, NRMSE <= 10 %) is NOT met
over the whole cycle today; this test holds what is measured (r 0.82, NRMSE 0.59: README, "Two
models") so that it cannot get worse unseen, and prints the numbers. Away from the seat's
events (the valve leaving and reaching its seat, and its bounces there, in the reference) the
issue's measure holds (r 0.999, NRMSE 0.075 with the default matched-Verlet scheme at one 50 us
step per sample; plain Verlet gave 0.098 at 25 us and 0.129 at 50 us, its dispersion of the
spring's surge modes), and is asserted: the seat impacts (plastic in the real-time model) carry
what the whole-cycle figure misses."""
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
    return column("time_s"), column("In.2.valve_accel_mps2"), column("In.2.valve_disp_m")


def agreement(a, b):
    return np.corrcoef(a, b)[0, 1], np.sqrt(np.mean((b - a) ** 2) / np.mean(a ** 2))


def test_the_valve_acceleration_below_the_cut_off_holds_what_is_measured(tmp_path):
    t, ref, lift = valve_signals(tmp_path, "reference")
    t_rt, rt, _ = valve_signals(tmp_path, "realtime")
    assert np.array_equal(t, t_rt)
    sos = signal.butter(4, 4000.0, fs=20000.0, output="sos")
    last = t > t[-1] - 60 / 700
    a, b = signal.sosfiltfilt(sos, ref)[last], signal.sosfiltfilt(sos, rt)[last]
    r, nrmse = agreement(a, b)
    print(f"In.2 700 r/min valve acceleration below 4 kHz: r {r:.3f}, NRMSE {nrmse:.3f} (issue: 0.95, 0.10)")
    assert r > 0.80 and nrmse < 0.62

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
    assert nrmse_away < 0.09  # measured 0.075: the 10 % met there (plain Verlet: 0.098, 0.129 at 50 us)
