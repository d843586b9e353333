#!/usr/bin/env python3
"""Draws docs/model.png: what the reference model contains, from the engine YAML (shaft layout
with journals and cams) and the element's DOF chain."""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
from matplotlib.patches import FancyBboxPatch, Rectangle  # noqa: E402

sys.path.insert(0, "test/python")
from independent_element import load_engine  # noqa: E402

engine = load_engine(sys.argv[1] if len(sys.argv) > 1 else "config/engine_4cyl_diesel.yaml")
out = sys.argv[2] if len(sys.argv) > 2 else "docs/model.png"
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(13, 5.2), gridspec_kw={"width_ratios": [1.5, 1]})

# Left: the camshaft from the input end, segments to scale, journals and cams.
for seg in engine["camshaft"]["segments"]:
    d = seg["outer_diameter_m"]
    ax1.add_patch(Rectangle((seg["from_m"], -d / 2), seg["to_m"] - seg["from_m"], d, color="#b0b7c3"))
for j in engine["camshaft"]["journals"]:
    ax1.add_patch(Rectangle((j["position_m"] - j["width_m"] / 2, -0.034), j["width_m"], 0.01, color="#444"))
    ax1.plot([j["position_m"]] * 2, [-0.042, -0.034], color="#444")
    ax1.text(j["position_m"], -0.05, j["name"] + "\nspring-damper\n(y, z)", ha="center", va="top", fontsize=7)
for c in engine["cams"]:
    w = c.get("width_m", engine["cam_defaults"]["width_m"])
    col = "#2b7bb9" if c["kind"] == "inlet" else "#d7301f"
    ax1.add_patch(FancyBboxPatch((c["position_m"] - w / 2, -0.021), w, 0.042, boxstyle="round,pad=0.001", color=col))
    ax1.text(c["position_m"], 0.027, c["name"], ha="center", fontsize=8, color=col)
    ax1.annotate("", xy=(c["position_m"], 0.06), xytext=(c["position_m"], 0.034),
                 arrowprops=dict(arrowstyle="-|>", color="#777", lw=0.8))
ax1.annotate("prescribed speed\n(input end)", xy=(0, 0), xytext=(-0.09, 0.045), fontsize=8,
             arrowprops=dict(arrowstyle="->"))
ax1.text(0.275, 0.078, "valve-train element on every active cam (right)", ha="center", fontsize=8, color="#555")
ax1.set_xlim(-0.1, 0.6)
ax1.set_ylim(-0.09, 0.09)
ax1.set_aspect("equal")
ax1.set_xlabel("axial position from the input end [m]")
ax1.set_yticks([])
ax1.set_title("Flexible camshaft: Euler-Bernoulli FE in two planes + torsion, Rayleigh damping", fontsize=9)

# Right: the element chain.
boxes = [("cam (lift + shaft deflection\nalong the tappet axis)", 0.0), ("tappet", 1.0),
         ("pushrod lower", 2.0), ("pushrod upper", 3.0), ("rocker: angle + pivot\non pedestal spring", 4.1),
         ("valve upper (tip, retainer)", 5.3), ("valve lower (stem, head)", 6.3), ("valve seat", 7.3)]
links = ["EHL contact (unilateral):\nfilm, Greenwood-Tripp friction", "contact (unilateral)",
         "pushrod EA/L", "contact (unilateral)", "contact with lash (unilateral)", "valve stem", "seat contact (unilateral)"]
for label, y in boxes:
    ax2.add_patch(FancyBboxPatch((0.1, -y - 0.35), 0.45, 0.6, boxstyle="round,pad=0.02", color="#e8eef7", ec="#345"))
    ax2.text(0.325, -y - 0.05, label, ha="center", va="center", fontsize=8)
for k, txt in enumerate(links):
    y0, y1 = -boxes[k][1] - 0.35, -boxes[k + 1][1] + 0.25
    ax2.plot([0.325, 0.325], [y0, y1], color="#345", lw=1.5)
    ax2.text(0.36, (y0 + y1) / 2, txt, fontsize=7, va="center", color="#333")
for i in range(8):
    ax2.add_patch(Rectangle((0.9, -5.3 - 0.2 * i - 0.1), 0.12, 0.12, color="#9c6"))
ax2.plot([0.96, 0.96], [-5.1, -7.0], color="#6a3", lw=1)
ax2.text(1.04, -6.1, "distributed valve spring:\nwave equation, N masses\n(active coils), preload", fontsize=7)
ax2.plot([0.55, 0.9], [-5.25, -5.25], color="#6a3", lw=1)
ax2.set_xlim(0, 1.6)
ax2.set_ylim(-8, 0.6)
ax2.axis("off")
ax2.set_title("One valve-train element (8 on the shaft)", fontsize=9)
fig.tight_layout()
fig.savefig(out, dpi=110)
print("wrote", out)
