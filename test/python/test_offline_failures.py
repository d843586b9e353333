"""Solver trouble in the offline tools (issue 9): exit status 2, one message with the time and the
element, and no output file written (not even a partial one)."""
import re

from conftest import CONFIG, run_valvetrain


def test_a_run_that_leaves_the_valve_trains_range_exits_2_naming_contact_element_and_time(tmp_path):
    out = tmp_path / "x.bag"
    p = run_valvetrain("simulate", CONFIG, "--model", "realtime", "--cam-rpm", 10000, "--duration", 0.1,
                       "--active", "In.2", "--out", out, "--out", tmp_path / "x.csv")
    assert p.returncode == 2, p.stderr
    # Which contact goes first at ten times the engine's speed is the model's business; that it
    # is named, with its force and the time, is the message's.
    assert re.search(r"left the range of a valve train: In\.2 (cam-tappet|rocker-valve|valve seat) "
                     r"(force [0-9.]+ N|contact open by [0-9]+ mm) at t = [0-9.]+ s", p.stderr), p.stderr
    assert "nothing was written" in p.stderr
    assert list(tmp_path.iterdir()) == [], list(tmp_path.iterdir())


def test_a_step_beyond_the_stability_limit_is_refused_before_the_run(tmp_path):
    p = run_valvetrain("simulate", CONFIG, "--model", "realtime", "--fixed-step", 2e-4, "--cam-rpm", 700,
                       "--duration", 0.01, "--out", tmp_path / "x.csv")
    assert p.returncode == 2 and "beyond the stability limit" in p.stderr, p.stderr
    assert list(tmp_path.iterdir()) == []


def test_the_reference_model_failing_exits_2_with_the_time(tmp_path):
    # CVODE given one step per output at most: it cannot reach the first sample.
    p = run_valvetrain("simulate", CONFIG, "--model", "reference", "--integrator", "erk-fixed", "--fixed-step", 1e-4,
                       "--cam-rpm", 700, "--duration", 0.01, "--active", "In.2", "--out", tmp_path / "x.csv")
    assert p.returncode == 2, (p.returncode, p.stderr)
    assert "nothing was written" in p.stderr and "at t = " in p.stderr and "cam angle" in p.stderr, p.stderr
    assert list(tmp_path.iterdir()) == []
