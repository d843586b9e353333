"""`valvetrain check`: the shipped configuration passes; each file of the bad-input corpus
(test/bad_configs, expected message in its first line) exits 2 with that message."""
import pathlib

import pytest

from conftest import CONFIG, SOURCE_DIR, run_valvetrain

CORPUS = sorted((SOURCE_DIR / "test" / "bad_configs").glob("*.yaml"))


def test_shipped_config_passes():
    p = run_valvetrain("check", CONFIG)
    assert p.returncode == 0, p.stderr
    assert "OK" in p.stdout
    for name in ("In.1", "Ex.4"):
        assert name in p.stdout


def expectation(path):
    first = path.read_text(errors="replace").splitlines()[0]
    assert first.startswith("# expect: "), f"{path.name}: first line must be '# expect: ...'"
    return first[len("# expect: "):].strip()


@pytest.mark.parametrize("path", CORPUS, ids=[p.name for p in CORPUS])
def test_bad_config_is_rejected_with_its_message(path):
    p = run_valvetrain("check", path)
    assert p.returncode == 2, f"exit {p.returncode}\n{p.stdout}\n{p.stderr}"
    want = expectation(path)
    # The message names the file, then line:column, the key path and the problem.
    assert f"{path}:{want}" in p.stderr or want in p.stderr, f"wanted '{want}' in:\n{p.stderr}"
    assert str(path) in p.stderr


def test_corpus_is_not_empty():
    assert len(CORPUS) >= 8


def test_missing_file():
    p = run_valvetrain("check", "/nonexistent/engine.yaml")
    assert p.returncode == 2
    assert "/nonexistent/engine.yaml" in p.stderr and "cannot open" in p.stderr


def test_usage_errors_exit_2():
    assert run_valvetrain("check").returncode == 2
    assert run_valvetrain("frobnicate").returncode == 2
    assert run_valvetrain("simulate", CONFIG, "--cam-rpm", "fast", "--duration", 1, "--out", "x.csv").returncode == 2
