"""The libFuzzer targets of test/fuzz, deterministic (issue 9): each replays its committed corpus
and then runs -seed=1 -runs=N mutations from it, under ASan + UBSan; a crash, a sanitizer report,
an uncaught exception, a leak of memory past the limit or a hang fails. Open-ended fuzzing is
`make fuzz`. The targets are built by `make test` in build-fuzz (VT_FUZZ_BUILD)."""
import os
import pathlib
import subprocess

import pytest

from conftest import SOURCE_DIR

BUILD = os.environ.get("VT_FUZZ_BUILD", "")
# Mutations per target: about 10-20 s each here.
TARGETS = {"fuzz_engine_config": 1500, "fuzz_bag_reader": 2000, "fuzz_can_receive": 30000}


@pytest.mark.parametrize("target,runs", TARGETS.items())
def test_fuzzer_replays_its_corpus_and_a_fixed_seed(tmp_path, target, runs):
    if not BUILD:
        pytest.skip("VT_FUZZ_BUILD not set (make test builds the fuzzers and sets it)")
    binary = pathlib.Path(BUILD) / target
    assert binary.exists(), f"{binary} was not built (make test builds build-fuzz)"
    corpus = SOURCE_DIR / "test" / "fuzz" / "corpus" / target.removeprefix("fuzz_")
    seeds = sorted(corpus.iterdir())
    assert seeds, f"no corpus in {corpus}"
    # New units go to a scratch directory (first), the committed corpus is only read.
    scratch = tmp_path / "new"
    scratch.mkdir()
    p = subprocess.run([str(binary), "-seed=1", f"-runs={runs}", "-timeout=20", "-rss_limit_mb=2560",
                        "-max_len=100000", f"-artifact_prefix={tmp_path}/", str(scratch), str(corpus)],
                       capture_output=True, text=True, timeout=600, cwd=tmp_path)
    tail = "\n".join(p.stderr.splitlines()[-40:])
    assert p.returncode == 0, f"{target} found a failure (artifact in {tmp_path}):\n{tail}"
    assert "Done" in p.stderr and f"INITED" in p.stderr, tail
