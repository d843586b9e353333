"""scripts/design_study.py (real-time model, for speed): the hollow shaft saves what its bore
says (the mass from the segments' annuli) and, less stiff, deflects and twists more at every
cam; a fourth journal between Ex.1 and In.2 takes the deflection at the four cams of that span
below half and leaves the cams beyond the middle journal within 10 %."""
import json
import math
import subprocess

import yaml

from conftest import CONFIG, SOURCE_DIR, VALVETRAIN


def test_hollow_and_fourth_journal_move_the_shaft_the_way_its_stiffness_says(tmp_path):
    subprocess.run(["/usr/bin/python3", str(SOURCE_DIR / "scripts" / "design_study.py"), VALVETRAIN, str(CONFIG),
                    str(tmp_path), "--model", "realtime"], check=True, capture_output=True, timeout=600)
    v = json.loads((tmp_path / "study.json").read_text())["variants"]
    solid, hollow, j4 = v["solid (default)"], v["hollow"], v["fourth journal"]
    doc = yaml.safe_load(CONFIG.read_text())
    rho, bore = doc["camshaft"]["material"]["density_kg_m3"], hollow["bore_m"]
    expected = sum(rho * math.pi / 4 * (s["outer_diameter_m"] ** 2 - bore ** 2) * (s["to_m"] - s["from_m"])
                   for s in doc["camshaft"]["segments"])
    assert hollow["mass_kg"] == expected and hollow["mass_kg"] < 0.5 * solid["mass_kg"]
    for cam, d in solid["peak_bending_deflection_m"].items():
        assert hollow["peak_bending_deflection_m"][cam] > d, cam
        assert hollow["peak_angular_deviation_rad"][cam] > solid["peak_angular_deviation_rad"][cam], cam
    for cam in ("In.1", "Ex.1", "In.2", "Ex.2"):
        assert j4["peak_bending_deflection_m"][cam] < 0.5 * solid["peak_bending_deflection_m"][cam], cam
    for cam in ("In.3", "Ex.3", "In.4", "Ex.4"):
        assert abs(j4["peak_bending_deflection_m"][cam] / solid["peak_bending_deflection_m"][cam] - 1) < 0.1, cam
    # A tube of the same outer diameter: I / A larger, so the bare shaft's modes rise; a fourth
    # support raises its first bending mode.
    assert hollow["camshaft_bending_hz"][0] > solid["camshaft_bending_hz"][0] < j4["camshaft_bending_hz"][0]
    assert len(j4["journals_m"]) == 4 and (tmp_path / "study.png").stat().st_size > 20000
