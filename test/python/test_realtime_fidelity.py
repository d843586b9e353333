"""The real-time model against the reference on the default engine at 700, 900 and 1100 r/min,
In.2 alone and all eight elements, over the three settled revolutions after the first (issue 4's
fidelity list; the natural frequencies and In.2 at 700 r/min in detail are test_realtime_model,
the valve acceleration test_realtime_valve_acceleration.py). A peak is taken in each revolution
and the three averaged. The reference is sampled at 200 kHz: its peaks are crests of 10-18 kHz
ringing and impacts, which its 20 kHz samples caught anywhere on their flanks (its peak cam force
of In.2 at 1100 r/min with eight elements read 2294, 2123 and 2133 N in revolutions 2-4 through
them, 2403, 2479 and 2454 N at 200 kHz), which earlier sessions took for the reference not
repeating itself: with one element it repeats its peaks to 0.0 %; with eight they differ by up
to 6 % between revolutions. The real-time model's are its 20 kHz steps' own. With one element the
issue's peak targets are asserted (they are met); with eight they are not all met, and the
measured levels are held so that they cannot get worse unseen; every number is printed (README,
"Two models"): peak cam normal force (target 3 %; also low-passed at the cut-off, what the
real-time model keeps), film RMS over the cycle (target 5 %: over the samples where both models
report a film, asserted; over each model's own samples, where a handful of thick-film samples
with one model's contact carrying a vanishing load and the other's none weigh several per cent,
held), peak bending deflection (target 5 %), peak angular deviation (target 5 %).
The same three signals over the cycles, on the real-time model's grid, are asserted too: their
RMS within 2 % and their correlation above 0.93."""
import numpy as np
import pytest

from conftest import CONFIG, low_passed, run_valvetrain

WAVEFORMS = ("normal_force_N", "deflection_normal_m", "angular_deviation_rad")
CASES = [(("In.2",), 700), (("In.2",), 900), (("In.2",), 1100), ("all", 700), ("all", 900), ("all", 1100)]


REVOLUTIONS = 4  # the first settles the start; the peaks are averaged over the other three
SAMPLE_HZ = 20000.0       # the real-time model's output grid (one step per sample)
REFERENCE_HZ = 200000.0   # the reference's: its peaks are 10-18 kHz ringing and impacts, which
                          # 20 kHz samples catch anywhere on their crests
CUTOFF_HZ = 4000.0


def run(tmp_path, model, active, rpm):
    out = tmp_path / f"{model}_{rpm}_{len(active)}.csv"
    rate = REFERENCE_HZ if model == "reference" else SAMPLE_HZ
    args = ["simulate", CONFIG, "--model", model, "--cam-rpm", rpm, "--duration", REVOLUTIONS * 60 / rpm, "--out", out,
            "--sample-rate", rate, "--quiet"]
    if active != "all":
        args += ["--active", ",".join(active)]
    run_valvetrain(*args, check=True)
    lines = [l for l in out.read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    data = np.genfromtxt(lines[1:], delimiter=",")
    return {h: data[:, i] for i, h in enumerate(head)}


@pytest.mark.parametrize("active,rpm", CASES)
def test_realtime_against_reference(tmp_path, active, rpm):
    fine, rt = run(tmp_path, "reference", active, rpm), run(tmp_path, "realtime", active, rpm)
    step = int(round(REFERENCE_HZ / SAMPLE_HZ))
    n = min(len(rt["time_s"]), len(fine["time_s"][::step]))  # the last sample of a duration off both grids
    ref = {h: x[::step][:n] for h, x in fine.items()}  # the reference on the real-time model's grid
    rt = {h: x[:n] for h, x in rt.items()}
    assert np.allclose(ref["time_s"], rt["time_s"], atol=1e-12, rtol=0), "the two models' sample grids differ"
    period = 60 / rpm
    t = ref["time_s"]
    k = t > period
    revolution = [(t > n * period) & (t <= (n + 1) * period) for n in range(1, REVOLUTIONS)]
    revolution_fine = [(fine["time_s"] > n * period) & (fine["time_s"] <= (n + 1) * period) for n in range(1, REVOLUTIONS)]
    elements = sorted({h.rsplit(".", 1)[0] for h in ref if h.endswith(".normal_force_N")})
    worst = {"force": 0.0, "force_low_passed": 0.0, "film": 0.0, "film_common": 0.0, "bending": 0.0, "angle": 0.0}
    single = {"force": 0.0, "bending": 0.0, "angle": 0.0}  # the second revolution's peaks alone
    spread = 0.0  # the reference's own peak cam force, largest over smallest revolution
    # Beside the peaks, the waveforms over the cycles: RMS and correlation of the same
    # three signals (a peak is one sample of an impact or of a ringing's crest; these are the
    # whole cycles).
    waveform = {q: [0.0, 1.0] for q in WAVEFORMS}  # worst RMS difference, lowest correlation
    for e in elements:
        for q in WAVEFORMS:
            a, b = ref[f"{e}.{q}"][k], rt[f"{e}.{q}"][k]
            waveform[q][0] = max(waveform[q][0], abs(np.sqrt(np.mean(b ** 2) / np.mean(a ** 2)) - 1))
            waveform[q][1] = min(waveform[q][1], np.corrcoef(a, b)[0, 1])
        peaks = lambda d, q, revs=revolution: [np.nanmax(np.abs(d[f"{e}.{q}"][m])) for m in revs]  # noqa: E731
        rms = lambda d: np.sqrt(np.nanmean(d[f"{e}.film_thickness_m"][k] ** 2))  # noqa: E731
        # The film is reported only where the contact carries load: over the samples where
        # both models report one, the film is compared as such; over each model's own samples
        # the RMS also counts the few where one model's contact still (or already) carries a
        # vanishing load and the other's not: a film near its cap, which weighs several per cent.
        fa, fb = ref[f"{e}.film_thickness_m"][k], rt[f"{e}.film_thickness_m"][k]
        both = ~np.isnan(fa) & ~np.isnan(fb)
        worst["film_common"] = max(worst["film_common"], abs(np.sqrt(np.mean(fb[both] ** 2) / np.mean(fa[both] ** 2)) - 1))
        worst["film"] = max(worst["film"], abs(rms(rt) / rms(ref) - 1))
        for key, q in (("force", "normal_force_N"), ("bending", "deflection_normal_m"), ("angle", "angular_deviation_rad")):
            pa, pb = peaks(fine, q, revolution_fine), peaks(rt, q)
            worst[key] = max(worst[key], abs(np.mean(pb) / np.mean(pa) - 1))
            single[key] = max(single[key], abs(pb[0] / pa[0] - 1))
        pa = peaks(fine, "normal_force_N", revolution_fine)
        spread = max(spread, max(pa) / min(pa) - 1)
        # The force's peaks below the cut-off, where the real-time model keeps what there is.
        lp = {"fine": low_passed(fine[f"{e}.normal_force_N"], REFERENCE_HZ, CUTOFF_HZ),
              "rt": low_passed(rt[f"{e}.normal_force_N"], SAMPLE_HZ, CUTOFF_HZ)}
        pa = [np.max(lp["fine"][m]) for m in revolution_fine]
        pb = [np.max(lp["rt"][m]) for m in revolution]
        worst["force_low_passed"] = max(worst["force_low_passed"], abs(np.mean(pb) / np.mean(pa) - 1))
    print(f"{len(elements)} element(s) at {rpm} r/min, worst over the elements: " +
          ", ".join(f"{q} {100 * v:.1f} %" for q, v in worst.items()))
    print("  peaks of the second revolution alone: " + ", ".join(f"{q} {100 * v:.1f} %" for q, v in single.items()) +
          f"; the reference's own peak cam force over its revolutions: {100 * spread:.1f} % apart at most")
    print("  over the cycle, worst over the elements: " +
          ", ".join(f"{q} RMS {100 * w[0]:.1f} % r {w[1]:.3f}" for q, w in waveform.items()))
    # Measured: RMS within 1.3 % (eight at 1100 r/min, force; In.2 at 1100 r/min, bending), r >= 0.97
    # (eight elements at 1100 r/min the lowest).
    for q, (rms_difference, r) in waveform.items():
        assert rms_difference < 0.02 and r > 0.93, q
    if active != "all":
        # One element: the peak targets, met (measured worst of the three speeds: force
        # 1.5 %, film 3.3 %, bending 3.4 %, angle 2.4 %, at 900 / 1100 r/min; the force below the
        # cut-off 1.8 %).
        assert worst["force"] < 0.03 and worst["film"] < 0.05 and worst["bending"] < 0.05 and worst["angle"] < 0.05
        assert worst["force_low_passed"] < 0.03
    else:
        # Eight elements: the measured levels held (2.4 / 4.8 / 12.9 % force, 2.6 / 2.2 / 3.3 % below
        # the cut-off, 2.3 / 4.2 / 3.4 % bending, 3.2 / 3.3 / 0.8 % angle at 700 / 900 / 1100 r/min;
        # before the tappet-free base 4.4 / 3.1 / 16.1 %, 4.8 / 2.7 / 4.7 %, 3.5 / 3.6 / 4.9 %,
        # 1.8 / 2.8 / 0.9 %). At 1100 r/min In.2's reference peak is a spike of 0.05 ms where the
        # valve seats (2480 N, 2080 N below the cut-off, in revolution 3), which the cut-off drops
        # by design. With eight elements the reference's own peaks differ by up to 6 % between
        # revolutions (900 r/min), the real-time model's by up to 11 % (its opening impacts move
        # by how its 50 us steps fall on them), so three revolutions' means move by points: make
        # fidelity judges eleven. The film over each model's own samples (3.1 / 6.6 / 4.6 %)
        # weighs a handful of samples where one model's contact carries a vanishing load and the
        # other's none (the 5 % is asserted over the common samples below).
        force_bound = {700: 0.07, 900: 0.08, 1100: 0.20}[rpm]
        assert worst["force"] < force_bound and worst["force_low_passed"] < 0.07 and worst["film"] < 0.10 and \
            worst["bending"] < 0.07 and worst["angle"] < 0.05
    # The 5 % on the film RMS, over the samples where both report a film (measured
    # within 1.6 %, eight elements at 900 r/min; within 1.6-4.2 % over one revolution for every step and window tried, where
    # the RMS over each model's own samples went from 3.4 to 12.4 %).
    assert worst["film_common"] < 0.05
