"""scripts/fidelity_study.py (make fidelity): the peaks per revolution and their averaged ratio
from the CSV columns, and the ratio's standard error against the scatter of the ratio itself
over many drawn studies (the error propagation checked by simulation, not by its formula).
The study's own runs take minutes (the reference model over twelve revolutions): here its parts
on synthetic runs whose answers are known, and its command line's errors."""
import subprocess
import sys

import numpy as np
import pytest

from conftest import SOURCE_DIR, VALVETRAIN

sys.path.insert(0, str(SOURCE_DIR / "scripts"))
import fidelity_study  # noqa: E402

RPM, REVOLUTIONS, RATE = 1000, 6, 20000.0


def synthetic_run(path, peaks, scale=1.0, film=1e-7, film_from=0.01, first_film=10.0, rate=RATE, centre=0.4):
    """A CSV as `valvetrain simulate` writes it: element E whose force, deflection and
    angle rise to peaks[n] (times scale) once in revolution n, on a floor well below them; its
    film `film` times (2 - the event's bump) where the bump exceeds film_from, else not reported
    (NaN), and first_film times thicker in the first revolution (which is not counted)."""
    period = 60.0 / RPM
    t = np.arange(1, int(round(REVOLUTIONS * period * rate)) + 1) / rate
    n = np.minimum((t / period).astype(int), REVOLUTIONS - 1)
    phase = (t % period) / period
    bump = np.exp(-(((phase - centre) / 0.02) ** 2))  # one event per revolution, at phase centre
    lift = np.asarray(peaks)[n] * bump + 0.1
    cols = {"time_s": t, "E.normal_force_N": 1000 * scale * lift, "E.deflection_normal_m": -2e-5 * scale * lift,
            "E.angular_deviation_rad": 1e-3 * scale * lift,
            "E.film_thickness_m": np.where(bump > film_from, np.where(n == 0, first_film, 1) * film * (2 - bump), np.nan)}
    with open(path, "w") as f:
        f.write("# valvetrain_hil (synthetic)\n# config_sha256: 00\n" + ",".join(cols) + "\n")
        np.savetxt(f, np.column_stack(list(cols.values())), delimiter=",", fmt="%.12g")
    return path


def test_the_peaks_ratio_is_read_from_every_revolution_after_the_first(tmp_path):
    ref_peaks = [5.0, 1.0, 1.02, 0.98, 1.01, 0.99]  # the first revolution, not counted, far off
    rt_peaks = [3.0, 1.03, 1.05, 1.01, 1.04, 1.02]
    ref = fidelity_study.read_csv(synthetic_run(tmp_path / "ref.csv", ref_peaks))[0]
    # The real-time run's film 4 % thicker after the first revolution, reported over fewer samples
    # (those where only one model reports a film do not count: over each model's own the ratio
    # would be 24 % low; with the first revolution, three times the reference).
    rt = fidelity_study.read_csv(synthetic_run(tmp_path / "rt.csv", rt_peaks, film=1.04e-7, film_from=0.5,
                                               first_film=30.0))[0]
    out = fidelity_study.compare(ref, rt, 60.0 / RPM, REVOLUTIONS)["E"]
    expected = (np.mean(rt_peaks[1:]) + 0.1) / (np.mean(ref_peaks[1:]) + 0.1) - 1
    for key, unit in (("force", 1000), ("bending", 2e-5), ("angle", 1e-3)):
        assert out[key]["error"] == pytest.approx(expected, rel=1e-9), key
        assert out[key]["reference_peaks"] == pytest.approx(unit * (np.array(ref_peaks[1:]) + 0.1), rel=1e-9), key
    assert out["film_rms"]["error"] == pytest.approx(0.04, rel=1e-9)


def test_a_reference_sampled_finer_has_its_peaks_read_at_its_own_rate(tmp_path):
    # The reference at ten times the real-time run's rate: its peaks are the crests between the
    # real-time run's samples; the film is compared on the common samples.
    ref_peaks, rt_peaks = [5.0, 1.0, 1.02, 0.98, 1.01, 0.99], [3.0, 1.03, 1.05, 1.01, 1.04, 1.02]
    between = 0.4 + 0.5 / (RATE * 60.0 / RPM)  # its crests half way between the real-time run's samples
    ref = fidelity_study.read_csv(synthetic_run(tmp_path / "ref.csv", ref_peaks, rate=10 * RATE, centre=between))[0]
    rt = fidelity_study.read_csv(synthetic_run(tmp_path / "rt.csv", rt_peaks, film=1.04e-7, centre=between))[0]
    out = fidelity_study.compare(ref, rt, 60.0 / RPM, REVOLUTIONS)["E"]
    reference_crest = [np.max(ref["E.normal_force_N"][(ref["time_s"] > n * 0.06) & (ref["time_s"] <= (n + 1) * 0.06)])
                       for n in range(1, REVOLUTIONS)]
    assert out["force"]["reference_peaks"] == pytest.approx(reference_crest, rel=1e-12)
    # Read on the real-time run's samples alone, each crest would be missed.
    coarse = fidelity_study.compare({h: x[9::10] for h, x in ref.items()}, rt, 60.0 / RPM, REVOLUTIONS)["E"]
    assert np.all(np.array(coarse["force"]["reference_peaks"]) < (1 - 1e-5) * np.array(reference_crest))
    assert out["film_rms"]["error"] == pytest.approx(0.04, rel=1e-9)
    # A reference whose samples do not fall on the real-time run's is refused, with both names.
    odd = fidelity_study.read_csv(synthetic_run(tmp_path / "odd.csv", ref_peaks, rate=1.5 * RATE))[0]
    with pytest.raises(SystemExit, match="ref.csv and rt.csv: their sample times differ"):
        fidelity_study.compare(odd, rt, 60.0 / RPM, REVOLUTIONS, ("ref.csv", "rt.csv"))


def test_the_standard_error_is_the_scatter_of_the_ratio_over_many_drawn_studies():
    # Eleven revolutions per study, each model's peaks scattered as the eight-element runs'
    # are (the reference's by 3 %, the real-time model's by 4 %, its mean 5 % higher).
    rng = np.random.default_rng(7)
    draws = [(rng.normal(1000, 30, 11), rng.normal(1050, 42, 11)) for _ in range(4000)]
    errors = np.array([fidelity_study.peak_ratio(a, b)[0] for a, b in draws])
    reported = np.array([fidelity_study.peak_ratio(a, b)[1] for a, b in draws])
    assert np.mean(errors) == pytest.approx(0.05, abs=0.002)
    # The spread of the estimate over the studies against what one study reports of it, on average.
    assert np.mean(reported) == pytest.approx(np.std(errors), rel=0.05)


def test_bad_arguments_name_the_option_and_what_it_takes(tmp_path):
    script = str(SOURCE_DIR / "scripts" / "fidelity_study.py")
    for args, words in ((["--revolutions", "2"], ["--revolutions", "at least 3"]),
                        (["--cam-rpm", "fast"], ["--cam-rpm", "whole r/min"])):
        p = subprocess.run([sys.executable, script, VALVETRAIN, "config.yaml", str(tmp_path), *args],
                           capture_output=True, text=True, timeout=60)
        assert p.returncode != 0
        for w in words:
            assert w in p.stderr, (args, p.stderr)
    bad = tmp_path / "no_header.csv"
    bad.write_text("# only comments\n")
    with pytest.raises(SystemExit, match="no_header.csv: no header line"):
        fidelity_study.read_csv(bad)


def test_the_build_is_read_from_a_runs_first_header_line():
    # What --reuse-reference compares: a reference run made by another build may hold another
    # reference model, though the engine file is the same.
    assert fidelity_study.build_of({"valvetrain_hil 0.1.0 (git 0d9f0cca025d)": "", "config_sha256": "9d"}) == \
        "0d9f0cca025d"
    assert fidelity_study.build_of({"valvetrain_hil (synthetic)": "", "config_sha256": "00"}) is None
