"""config/engine_v8_pushrod.yaml (the 16-element engine of make bench's cost against elements):
made by scripts/make_v8_config.py from the default engine (it fails here while stale), loads,
and the real-time model runs it with all sixteen elements through a revolution."""
import subprocess

from conftest import SOURCE_DIR, run_valvetrain

V8 = SOURCE_DIR / "config" / "engine_v8_pushrod.yaml"


def test_the_v8_config_is_what_its_generator_makes(tmp_path):
    made = tmp_path / "v8.yaml"
    subprocess.run(["/usr/bin/python3", str(SOURCE_DIR / "scripts" / "make_v8_config.py"), str(made)], check=True,
                   capture_output=True)
    assert made.read_text() == V8.read_text(), \
        "config/engine_v8_pushrod.yaml is stale: run scripts/make_v8_config.py and commit it"


def test_sixteen_elements_run_in_the_real_time_model(tmp_path):
    p = run_valvetrain("check", V8)
    assert p.returncode == 0, p.stderr
    out = tmp_path / "v8.csv"
    p = run_valvetrain("simulate", V8, "--model", "realtime", "--cam-rpm", 1500, "--duration", 0.04, "--out", out,
                       "--quiet")
    assert p.returncode == 0, p.stderr
    header = next(l for l in out.read_text().splitlines() if not l.startswith("#")).split(",")
    assert sum(h.endswith(".normal_force_N") for h in header) == 16
