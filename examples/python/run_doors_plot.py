"""Runs the doors scene (seed 2) in memory and draws every robot's path from above.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/run_doors_plot.py [out.png]
"""
import sys
from pathlib import Path

import matplotlib
matplotlib.use("Agg")  # no display needed
import matplotlib.pyplot as plt

import gibbsflock

ROOT = Path(__file__).resolve().parents[2]
result = gibbsflock.run(gibbsflock.load_scene(ROOT / "scenarios" / "doors.yaml", seed=2))
tr = result.trajectory
fig, ax = plt.subplots(figsize=(9, 4))
for i, group in enumerate(tr["group"]):
    ax.plot(tr["p"][:, i, 0], tr["p"][:, i, 1], color=group, lw=1)  # the groups are named by colour
ax.set(xlabel="x [m]", ylabel="y [m]", aspect="equal",
       title=f"doors, seed 2: success {result.success}, r_dev {result.metrics['overall']['r_dev']:.3f} m")
out = sys.argv[1] if len(sys.argv) > 1 else "doors_paths.png"
fig.savefig(out, dpi=120, bbox_inches="tight")
print("wrote", out)
