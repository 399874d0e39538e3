"""An external group driven from Python by a port of apf_heuristic (examples/python/apf_port.py)
reproduces the C++ controller's trajectory within 1e-12."""
import sys

import numpy as np

import gibbsflock
from conftest import DOORS, SOURCE

sys.path.insert(0, str(SOURCE / "examples" / "python"))
from apf_port import ApfHeuristic  # noqa: E402

SETTINGS = {"time.duration": 30.0}  # through the first wall of each group and past the cylinders


def test_the_python_port_follows_the_cpp_controller():
    cpp = gibbsflock.run(gibbsflock.load_scene(DOORS, controller="apf_heuristic", overrides=SETTINGS, seed=2))
    scene = gibbsflock.load_scene(DOORS, controller="apf_heuristic", seed=2,
                                  overrides={**SETTINGS, "groups.orange.controller": "{type: external}"})
    assert scene.external_groups == ["orange"]
    sim = gibbsflock.Simulation(scene)
    orange = [i for i, g in enumerate(sim.robot_group) if g == "orange"]
    port = ApfHeuristic()
    p = [sim.state()[0]]
    v = [sim.state()[1]]
    bypassed = 0
    while sim.step_index < sim.total_steps:
        observations = [sim.observation(i) for i in orange]
        bypassed += sum(1 for o in observations if len(o["obstacles"]["radius"]) > 0)
        sim.set_commands("orange", np.array([port.command(o) for o in observations]))
        sim.step()
        p.append(sim.state()[0])
        v.append(sim.state()[1])
    assert bypassed > 100  # the port met obstacles, not only the open field
    p, v = np.array(p), np.array(v)
    assert p.shape == cpp.trajectory["p"].shape
    assert np.max(np.abs(p - cpp.trajectory["p"])) <= 1e-12
    assert np.max(np.abs(v - cpp.trajectory["v"])) <= 1e-12
    # The robots did move through the scene: the comparison is not of standing robots.
    assert np.linalg.norm(p[-1, orange] - p[0, orange], axis=1).min() > 3.0
