"""The orange group of the doors scene driven from Python by a port of the APF controller
(apf_port.py), lock-step, while the purple group keeps the C++ grf_heuristic controller.

    PYTHONPATH=build/python /usr/bin/python3 examples/python/external_apf.py
"""
from pathlib import Path

import numpy as np

import gibbsflock
from apf_port import ApfHeuristic

DOORS = Path(__file__).resolve().parents[2] / "scenarios" / "doors.yaml"
scene = gibbsflock.load_scene(DOORS, seed=2, overrides={"groups.orange.controller": "{type: external}"})
sim = gibbsflock.Simulation(scene)
orange = [i for i, g in enumerate(sim.robot_group) if g == "orange"]
controller = ApfHeuristic()
while sim.step_index < sim.total_steps:
    u = np.array([controller.command(sim.observation(i)) for i in orange])
    sim.set_commands("orange", u)
    sim.step()
m = sim.metrics()
for name, g in m["groups"].items():
    print(f"{name:7} {g['controller']:15} r_dev {g['r_dev']:.4f} m  at goal {g['at_goal']}")
print("collision events:", m["collision_events"])
