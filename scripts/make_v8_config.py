#!/usr/bin/env python3
"""Makes config/engine_v8_pushrod.yaml: a generic single-camshaft 90-degree pushrod V8 (16 cams,
five journals, firing order 1-8-4-3-6-5-7-2, the banks' tappet axes at +-45 deg), with the
default engine's valve train, lubricant, surfaces and cam profiles, for the real-time model's
cost against the number of elements (make bench). Not calibrated to any engine.

usage: python3 scripts/make_v8_config.py [OUT] (default config/engine_v8_pushrod.yaml)"""
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parents[1]
LOBES = ["Ex.1", "In.2", "In.1", "Ex.3", "Ex.2", "In.4", "In.3", "Ex.5",
         "Ex.4", "In.6", "In.5", "Ex.7", "Ex.6", "In.8", "In.7", "Ex.8"]  # front to back
LEFT_BANK = {1, 3, 5, 7}


def main():
    default = (ROOT / "config" / "engine_4cyl_diesel.yaml").read_text()
    shared = default[default.index("valve_train:"):]  # valve train, lubricant, surfaces, profiles
    journals = [0.020, 0.170, 0.320, 0.470, 0.620]
    lobes = [j + 0.035 + 0.027 * i for j in journals[:4] for i in range(4)]
    cuts = sorted([(j - 0.02, j + 0.02, 0.050, f"J{n + 1}") for n, j in enumerate(journals)] +
                  [(p - 0.008, p + 0.008, 0.036, name) for p, name in zip(lobes, LOBES)])
    segments, at = [], 0.0
    for lo, hi, d, label in cuts:
        lo = max(lo, 0.0)
        if lo > at + 1e-9:
            segments.append(f"    - {{from_m: {at:.4f}, to_m: {lo:.4f}, outer_diameter_m: 0.032}}")
        segments.append(f"    - {{from_m: {lo:.4f}, to_m: {hi:.4f}, outer_diameter_m: {d}}}   # {label}")
        at = hi
    cams = []
    for p, name in zip(lobes, LOBES):
        cyl = int(name.split(".")[1])
        kind = "inlet" if name.startswith("In") else "exhaust"
        axis = 0.7853982 if cyl in LEFT_BANK else -0.7853982
        cams.append(f"  - {{name: {name}, cylinder: {cyl}, kind: {kind}, position_m: {p:.3f}, profile: {kind}, "
                    f"tappet_axis_angle_rad: {axis}}}")
    text = f"""# Generic single-camshaft 90-degree pushrod V8 (made by scripts/make_v8_config.py; do not
# edit by hand): 16 cams, five journals, firing order 1-8-4-3-6-5-7-2 (a cylinder every 45 deg
# of cam), left bank (1, 3, 5, 7) tappets at +45 deg, right bank at -45 deg; the valve train,
# lubricant, surfaces and cam profiles of config/engine_4cyl_diesel.yaml. For the real-time
# model's cost against the number of elements (make bench); not calibrated to any engine.
schema_version: 1

engine:
  name: "V8 pushrod (generic, 16 valve trains on one camshaft)"
  rated_cam_speed_rad_s: 157.07963   # 1500 r/min camshaft

phasing:
  firing_order: [1, 8, 4, 3, 6, 5, 7, 2]
  inlet_lobe_centre_rad: 4.0142573    # as the default engine
  exhaust_lobe_centre_rad: 2.2252948

camshaft:
  material: {{youngs_modulus_Pa: 2.1e11, shear_modulus_Pa: 8.1e10, density_kg_m3: 7850}}
  segments:
{chr(10).join(segments)}
  max_element_length_m: 0.02
  damping: {{rayleigh_mass_1_s: 5.0, rayleigh_stiffness_s: 1.0e-5}}
  journals:
{chr(10).join(f"    - {{name: J{n + 1}, position_m: {j:.4f}, width_m: 0.025, stiffness_y_N_m: 2.0e8, stiffness_z_N_m: 2.0e8, damping_y_Ns_m: 2000, damping_z_Ns_m: 2000}}" for n, j in enumerate(journals))}
  drive:
    type: prescribed_speed

cam_defaults:
  base_circle_radius_m: 0.018
  width_m: 0.016
  tappet_axis_angle_rad: 0.0          # overridden per cam by its bank

cams:
{chr(10).join(cams)}

{shared}"""
    out = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT / "config" / "engine_v8_pushrod.yaml"
    out.write_text(text)
    print(f"wrote {out}")


if __name__ == "__main__":
    main()
