"""The committed reproduction (docs/reproduction, `make reproduce`) against the code and the
configuration as they are: the record's configuration hash must be the default
configuration's, and running the reproduction again (both models, every scenario: about a
minute) must give every verdict the record has. A model change that breaks, or mends, a seed
finding fails here until the record is regenerated and committed."""
import hashlib
import json
import subprocess
import sys

from conftest import CONFIG, SOURCE_DIR, VALVETRAIN

RECORD = SOURCE_DIR / "docs" / "reproduction" / "record.json"


def test_the_record_is_of_the_default_configuration():
    record = json.loads(RECORD.read_text())
    assert record["config_sha256"] == hashlib.sha256(CONFIG.read_bytes()).hexdigest(), (
        "config/engine_4cyl_diesel.yaml changed since docs/reproduction was made: run `make reproduce` and commit it")


def test_the_reproduction_gives_the_recorded_verdicts(tmp_path):
    p = subprocess.run([sys.executable, str(SOURCE_DIR / "scripts" / "reproduce.py"), VALVETRAIN, str(CONFIG),
                        str(tmp_path)], capture_output=True, text=True, timeout=900)
    assert p.returncode == 0, p.stderr[-2000:]
    now = json.loads((tmp_path / "record.json").read_text())["rows"]
    recorded = json.loads(RECORD.read_text())["rows"]
    assert [(r["figure"], r["claim"]) for r in now] == [(r["figure"], r["claim"]) for r in recorded]
    changed = [f"Fig. {a['figure']} {a['claim']}: {a['verdict']} now, {b['verdict']} recorded"
               for a, b in zip(now, recorded) if a["verdict"] != b["verdict"]]
    assert not changed, "verdicts changed (run `make reproduce` and commit docs/reproduction):\n" + "\n".join(changed)
    for png in ("fig07_pushrod_force", "fig09_valve_acceleration_spectrum", "fig11_cam_contact", "fig15_eight_elements_deflection",
                "fig17_angular_vibration_spectrum"):
        assert (tmp_path / f"{png}.png").stat().st_size > 20000
