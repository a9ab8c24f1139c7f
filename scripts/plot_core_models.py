"""Draws Documentation/images/core_models.png: v_θ(r) of the four vortex-core laws
(theory.md §3.3) from the ENGINE's values, which the test CoreModels.CurvesOfThePictureAreTheEngines
writes as CSV:

    TWISTERFORGE_CORE_MODELS_CSV=/tmp/core_models.csv build/bin/TestCoreModels \
        --gtest_filter=CoreModels.CurvesOfThePictureAreTheEngines
    pvpython scripts/plot_core_models.py /tmp/core_models.csv Documentation/images/core_models.png

Needs matplotlib (ParaView's Python has it).
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

source, target = sys.argv[1], sys.argv[2]
with open(source) as f:
    header = f.readline()  # "# Gamma=... r_c=..."
    names = f.readline().strip().split(",")
    rows = [[float(x) for x in line.split(",")] for line in f if line.strip()]
info = dict(item.split("=") for item in header.lstrip("# ").split())
gamma, rc = float(info["Gamma"]), float(info["r_c"])
columns = list(zip(*rows))
r = columns[0]
unit = gamma / (2.0 * 3.141592653589793 * rc)
labels = {"filament": "filament (paper): Γ/(2π√(r²+δ²))", "rankine": "Rankine",
          "burgers_rott": "Burgers–Rott", "vatistas": "Vatistas n = 2 (default)"}
styles = {"filament": ":", "rankine": "--", "burgers_rott": "-.", "vatistas": "-"}
fig, ax = plt.subplots(figsize=(7.0, 4.2), dpi=110)
for name, values in zip(names[1:], columns[1:]):
    ax.plot(r, values, styles[name], label=labels[name], linewidth=1.8)
ax.axvline(rc, color="0.6", linewidth=0.8)
ax.text(rc * 1.02, 1.35 * unit, "r_c", color="0.4")
ax.set_xlim(0.0, max(r))
ax.set_ylim(0.0, 1.5 * unit)
ax.set_xlabel("r (m)")
ax.set_ylabel("v_θ (m/s)")
ax.set_title("Swirl of the core laws, Γ = %g m²/s, r_c = %g m (engine values)" % (gamma, rc))
ax.grid(True, alpha=0.3)
ax.legend(loc="upper right")
fig.tight_layout()
fig.savefig(target)
print("wrote " + target)
