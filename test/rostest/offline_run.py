"""`valvetrain simulate` on the default engine with the real-time model: what the node's numbers
are compared with (the same model, engine and speed, offline)."""
import csv
import os
import subprocess
import tempfile

SOURCE = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def valvetrain():
    """The tool of the build under test: the devel space rostest runs in (CMAKE_PREFIX_PATH's
    first entry), not a fixed build directory (make test-asan builds in build-asan/)."""
    for prefix in os.environ.get("CMAKE_PREFIX_PATH", "").split(":"):
        tool = os.path.join(prefix, "bin", "valvetrain")
        if prefix and os.path.exists(tool):
            return tool
    return os.path.join(SOURCE, "build/devel/bin/valvetrain")


def normal_forces(active, duration_s, rpm=700):
    """{sample index: [normal force of each active element]} at 20 kHz."""
    with tempfile.TemporaryDirectory() as d:
        out = os.path.join(d, "run.csv")
        subprocess.run([valvetrain(), "simulate",
                        os.path.join(SOURCE, "config/engine_4cyl_diesel.yaml"), "--model", "realtime",
                        "--cam-rpm", str(rpm), "--active", ",".join(active), "--duration", str(duration_s),
                        "--out", out, "--quiet"], check=True, timeout=120)
        rows = list(csv.reader(line for line in open(out) if not line.startswith("#")))
    head, rows = rows[0], rows[1:]
    cols = [head.index(f"{name}.normal_force_N") for name in active]
    return {round(float(r[0]) * 20000): [float(r[c]) for c in cols] for r in rows}


def assert_contacts_match(test, contacts, origin, active, duration_s):
    """Each contacts message against the offline run at the same sample: the same model, so
    nearly the same bits; measured 2e-6 to 8e-4 relative, the larger where the contact is
    about to separate (7.6 N), which amplifies the last bits (the node applies its start speed
    as a live command, which rebuilds the speed profile). Stated tolerance: 1e-3 of the force
    where it is above 50 N (the film's report floor), 1 N below."""
    offline = normal_forces(active, duration_s)
    test.assertTrue(contacts, "no contacts message to compare")
    for m in contacts:
        test.assertAlmostEqual(m.header.stamp.to_sec() - origin, m.model_time, delta=1e-6)
        expected = offline[round(m.model_time * 20000)]
        for c, f in zip(m.contacts, expected):
            test.assertAlmostEqual(c.normal_force, f, delta=1e-3 * abs(f) if abs(f) > 50.0 else 1.0)
