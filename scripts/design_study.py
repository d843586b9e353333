#!/usr/bin/env python3
"""Design study on the default engine: the solid camshaft against a hollow one (the same outer
diameters, journals and cams, a constant bore: the seed's introduction cites over 60 % weight
saving for hollow camshafts), and against a fourth journal between Ex.1 and In.2. For each
variant: the shaft's mass, its linearised natural frequencies (`valvetrain modes --json`), and
the peak bending deflection and peak angular deviation at every cam over the last of two
revolutions with all eight elements (`valvetrain simulate`). Writes DIR/study.json,
DIR/README.md (a table per quantity) and DIR/study.png.

usage: design_study.py VALVETRAIN CONFIG OUT_DIR [--model reference|realtime] [--cam-rpm RPM]"""
import argparse
import json
import math
import pathlib
import subprocess
import tempfile

import numpy as np
import yaml

MIN_WALL_M = 0.003  # the thinnest wall the bore leaves, on the thinnest segment


def shaft_mass_kg(doc):
    rho = doc["camshaft"]["material"]["density_kg_m3"]
    return sum(rho * math.pi / 4 * (s["outer_diameter_m"] ** 2 - s.get("inner_diameter_m", 0.0) ** 2)
               * (s["to_m"] - s["from_m"]) for s in doc["camshaft"]["segments"])


def hollow(doc, saving=0.60):
    """The bore (constant along the shaft) that saves `saving` of the mass, or the largest the
    minimum wall allows if that is less."""
    segments = doc["camshaft"]["segments"]
    solid = shaft_mass_kg(doc)
    largest = min(s["outer_diameter_m"] for s in segments) - 2 * MIN_WALL_M
    lo, hi = 0.0, largest
    for _ in range(60):  # bisection on the bore
        mid = 0.5 * (lo + hi)
        for s in segments:
            s["inner_diameter_m"] = mid
        if 1 - shaft_mass_kg(doc) / solid < saving:
            lo = mid
        else:
            hi = mid
    for s in segments:
        s["inner_diameter_m"] = round(hi, 5)
    return doc


def fourth_journal(doc):
    cams = {c["name"]: c["position_m"] for c in doc["cams"]}
    journals = doc["camshaft"]["journals"]
    new = dict(journals[1])
    new.update(name="J4", position_m=round(0.5 * (cams["Ex.1"] + cams["In.2"]), 4))
    journals.append(new)
    journals.sort(key=lambda j: j["position_m"])
    return doc


def run_variant(valvetrain, name, doc, work, model, rpm):
    cfg = work / f"{name}.yaml"
    cfg.write_text(yaml.safe_dump(doc, sort_keys=False))
    modes_of = lambda *extra: json.loads(subprocess.run(  # noqa: E731
        [valvetrain, "modes", str(cfg), "--json", *extra], check=True, capture_output=True, text=True).stdout)
    modes, shaft = modes_of(), modes_of("--camshaft-only")
    csv = work / f"{name}.csv"
    print(f"design study: {name} ({model} model, eight elements at {rpm} r/min)", flush=True)
    subprocess.run([valvetrain, "simulate", str(cfg), "--model", model, "--cam-rpm", str(rpm), "--duration",
                    f"{2 * 60 / rpm:.6f}", "--out", str(csv), "--quiet"], check=True)
    lines = [l for l in csv.read_text().splitlines() if not l.startswith("#")]
    head = lines[0].split(",")
    data = np.genfromtxt(lines[1:], delimiter=",")
    c = {h: data[:, i] for i, h in enumerate(head)}
    k = c["time_s"] > c["time_s"][-1] - 60 / rpm
    cams = [x["name"] for x in doc["cams"]]
    return {
        "mass_kg": shaft_mass_kg(doc),
        "bore_m": doc["camshaft"]["segments"][0].get("inner_diameter_m", 0.0),
        "journals_m": [j["position_m"] for j in doc["camshaft"]["journals"]],
        "camshaft_bending_hz": shaft["camshaft"]["bending_normal_hz"][:4],  # the bare shaft on its journals
        "camshaft_torsion_hz": shaft["camshaft"]["torsion_hz"][:3],
        "system_hz_below_1500": [f for f in modes["system"]["frequencies_hz"] if f < 1500],
        "peak_bending_deflection_m": {e: float(np.max(np.hypot(c[f"{e}.deflection_normal_m"][k],
                                                               c[f"{e}.deflection_tangential_m"][k]))) for e in cams},
        "peak_angular_deviation_rad": {e: float(np.max(np.abs(c[f"{e}.angular_deviation_rad"][k]))) for e in cams},
    }


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("valvetrain")
    ap.add_argument("config")
    ap.add_argument("out")
    ap.add_argument("--model", default="reference", choices=("reference", "realtime"))
    ap.add_argument("--cam-rpm", type=float, default=1100.0)
    a = ap.parse_args()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    base = yaml.safe_load(pathlib.Path(a.config).read_text())
    variants = {"solid (default)": base, "hollow": hollow(yaml.safe_load(yaml.safe_dump(base))),
                "fourth journal": fourth_journal(yaml.safe_load(yaml.safe_dump(base)))}
    with tempfile.TemporaryDirectory() as work:
        result = {name: run_variant(a.valvetrain, name.split(" ")[0] + ("_j4" if "journal" in name else ""), doc,
                                    pathlib.Path(work), a.model, a.cam_rpm) for name, doc in variants.items()}
    record = {"config": a.config, "model": a.model, "cam_rpm": a.cam_rpm, "variants": result}
    (out / "study.json").write_text(json.dumps(record, indent=1) + "\n")
    write_readme(out, record)
    plot(out, record)
    print(f"design study: {out}/README.md")


def write_readme(out, record):
    v = record["variants"]
    names = list(v)
    base = v[names[0]]
    cams = list(base["peak_bending_deflection_m"])
    lines = ["# Design study: solid, hollow, a fourth journal", "",
             f"Generated by `scripts/design_study.py` ({record['model']} model, eight elements at "
             f"{record['cam_rpm']:.0f} r/min, the last of two revolutions).", "",
             "| | " + " | ".join(names) + " |", "|---" * (len(names) + 1) + "|",
             "| shaft mass [kg] | " + " | ".join(f"{v[n]['mass_kg']:.3f} ({100 * (v[n]['mass_kg'] / base['mass_kg'] - 1):+.0f} %)"
                                               for n in names) + " |",
             "| bore [mm] | " + " | ".join(f"{1e3 * v[n]['bore_m']:.1f}" for n in names) + " |",
             "| journals [mm] | " + " | ".join(", ".join(f"{1e3 * j:.0f}" for j in v[n]["journals_m"]) for n in names) + " |",
             "| bare shaft bending modes [Hz] | " + " | ".join(", ".join(f"{f:.0f}" for f in v[n]["camshaft_bending_hz"])
                                                             for n in names) + " |",
             "| bare shaft torsion modes [Hz] | " + " | ".join(", ".join(f"{f:.0f}" for f in v[n]["camshaft_torsion_hz"])
                                                             for n in names) + " |",
             "| system modes below 1.5 kHz [Hz] | " + " | ".join(", ".join(f"{f:.0f}" for f in v[n]["system_hz_below_1500"])
                                                                for n in names) + " |"]
    for cam in cams:
        lines.append(f"| peak bending at {cam} [um] | " + " | ".join(
            f"{1e6 * v[n]['peak_bending_deflection_m'][cam]:.1f}" for n in names) + " |")
    for cam in cams:
        lines.append(f"| peak angular deviation at {cam} [mrad] | " + " | ".join(
            f"{1e3 * v[n]['peak_angular_deviation_rad'][cam]:.3f}" for n in names) + " |")
    lines += ["", "![deflection and angle per cam](study.png)", ""]
    (out / "README.md").write_text("\n".join(lines))


def plot(out, record):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    v = record["variants"]
    cams = list(next(iter(v.values()))["peak_bending_deflection_m"])
    fig, ax = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    x = np.arange(len(cams))
    for i, (name, r) in enumerate(v.items()):
        ax[0].bar(x + 0.27 * (i - 1), [1e6 * r["peak_bending_deflection_m"][c] for c in cams], 0.27, label=name)
        ax[1].bar(x + 0.27 * (i - 1), [1e3 * r["peak_angular_deviation_rad"][c] for c in cams], 0.27, label=name)
    ax[0].set_ylabel("peak bending [um]")
    ax[1].set_ylabel("peak angular deviation [mrad]")
    ax[1].set_xticks(x, cams)
    ax[0].legend(fontsize=8)
    ax[0].set_title(f"Design study, {record['model']} model, eight elements at {record['cam_rpm']:.0f} r/min")
    for a in ax:
        a.grid(alpha=0.3, axis="y")
    fig.tight_layout()
    fig.savefig(out / "study.png", dpi=110)
    plt.close(fig)


if __name__ == "__main__":
    main()
