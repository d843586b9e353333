"""`valvetrain modes`: the exported M and K solved independently with scipy agree with the
reported frequencies to 0.1 %; the calibrated overall mode is the seed's 735 Hz within 3 %."""
import json

import numpy as np
import scipy.io
import scipy.linalg

from conftest import CONFIG, run_valvetrain


def hz_of(m, k, drop=None):
    m, k = m.toarray(), k.toarray()
    if drop is not None:
        keep = [i for i in range(m.shape[0]) if i not in drop]
        m, k = m[np.ix_(keep, keep)], k[np.ix_(keep, keep)]
    lam = scipy.linalg.eigh(k, m, eigvals_only=True)
    f = np.sqrt(np.clip(lam, 0, None)) / (2 * np.pi)
    return np.sort(f[f > 1e-3])


def test_exported_matrices_agree_with_scipy(tmp_path):
    p = run_valvetrain("modes", CONFIG, "--json", "--export-matrices", tmp_path, check=True)
    j = json.loads(p.stdout)
    m, k = scipy.io.mmread(tmp_path / "M.mtx"), scipy.io.mmread(tmp_path / "K.mtx")
    ours = np.array(j["system"]["frequencies_hz"])
    theirs = hz_of(m, k)
    assert len(ours) == len(theirs) == j["system"]["dof_count"]
    np.testing.assert_allclose(ours, theirs, rtol=1e-3)
    mt, kt = scipy.io.mmread(tmp_path / "M_torsion.mtx"), scipy.io.mmread(tmp_path / "K_torsion.mtx")
    tors = hz_of(mt, kt, drop={0})  # prescribed input angle
    n = len(j["camshaft"]["torsion_hz"])
    np.testing.assert_allclose(j["camshaft"]["torsion_hz"], tors[:n], rtol=1e-3)


def test_overall_mode_is_calibrated_to_735_hz():
    j = json.loads(run_valvetrain("modes", CONFIG, "--json", check=True).stdout)
    assert set(j["valve_trains"]) == {f"{k}.{i}" for k in ("In", "Ex") for i in range(1, 5)}
    for name, v in j["valve_trains"].items():
        assert abs(v["overall_mode_hz"] / 735.0 - 1) < 0.03, name
        assert v["overall_mode_hz"] in v["frequencies_hz"]
        assert len(v["spring_surge_hz"]) >= 3
    for key in ("bending_normal_hz", "bending_tangential_hz", "torsion_hz"):
        f = j["camshaft"][key]
        assert f and f == sorted(f), key


def test_camshaft_only_has_identical_planes_with_isotropic_journals():
    j = json.loads(run_valvetrain("modes", CONFIG, "--json", "--camshaft-only", check=True).stdout)
    assert j["valve_trains"] == {}
    np.testing.assert_allclose(j["camshaft"]["bending_normal_hz"][:4],
                               j["camshaft"]["bending_tangential_hz"][:4], rtol=1e-6)


def test_text_output_and_bad_input(tmp_path):
    p = run_valvetrain("modes", CONFIG, check=True)
    assert "overall mode" in p.stdout and "In.2" in p.stdout
    assert run_valvetrain("modes", CONFIG, "--active", "In.9").returncode == 2
    bad = tmp_path / "bad.yaml"
    bad.write_text("schema_version: 1\n")
    assert run_valvetrain("modes", bad).returncode == 2
