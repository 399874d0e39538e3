"""gibbsflock.Simulation: stepping equals a run, reset, metrics, and `external` groups whose
commands come from Python."""
import numpy as np
import pytest

import gibbsflock
from conftest import without_timing

EXTERNAL = {"groups.orange.controller": "{type: external}"}


def test_stepping_n_times_equals_a_run_of_n_steps(short_scene):
    scene = gibbsflock.load_scene(short_scene(duration=2.0))
    tr = gibbsflock.run(scene).trajectory
    sim = gibbsflock.Simulation(scene)
    assert sim.t == 0.0 and sim.step_index == 0 and sim.total_steps == 40 and sim.robots == 5
    p, v = sim.state()
    assert np.array_equal(p, tr["p"][0]) and np.array_equal(v, tr["v"][0])
    for n in (1, 7, 12):
        sim.step(n)
        p, v = sim.state()
        k = sim.step_index
        assert np.array_equal(p, tr["p"][k]) and np.array_equal(v, tr["v"][k]), k
    assert sim.step_index == 20 and sim.t == pytest.approx(1.0)
    assert p.shape == (5, 3) and p.dtype == np.float64


def test_metrics_after_the_last_step_equal_the_runs(short_scene):
    scene = gibbsflock.load_scene(short_scene(duration=1.0))
    sim = gibbsflock.Simulation(scene)
    sim.step(10)
    with pytest.raises(gibbsflock.RunError, match="10 steps to go"):
        sim.metrics()
    sim.step(10)
    with pytest.raises(gibbsflock.RunError, match="the scene lasts 20 steps"):
        sim.step()
    assert without_timing(sim.metrics()) == without_timing(gibbsflock.run(scene).metrics)


def test_reset_starts_again_and_takes_a_seed(short_scene):
    scene = gibbsflock.load_scene(short_scene(duration=1.0), seed=5)
    sim = gibbsflock.Simulation(scene)
    start = sim.state()[0]
    sim.step(5)
    sim.reset()
    assert sim.step_index == 0 and np.array_equal(sim.state()[0], start)
    sim.reset(seed=6)
    other = gibbsflock.run(gibbsflock.load_scene(short_scene(duration=1.0), seed=6)).trajectory["p"][0]
    assert np.array_equal(sim.state()[0], other) and not np.array_equal(other, start)
    assert sim.scene.seed == 6


def test_an_external_group_follows_the_commands_set(short_scene):
    scene = gibbsflock.load_scene(short_scene(duration=1.0), overrides=EXTERNAL)
    assert scene.external_groups == ["orange"]
    sim = gibbsflock.Simulation(scene)
    p0, v0 = sim.state()
    u = np.array([[0.1, 0.0, 0.0], [0.0, -0.2, 0.05]])
    sim.set_commands("orange", u)
    sim.step()
    p1, v1 = sim.state()
    dt = sim.dt
    # The plant (double integrator, below u_max and v_max): v' = v + u dt, p' = p + v dt + u dt^2 / 2.
    np.testing.assert_allclose(v1[3:], v0[3:] + u * dt, rtol=0, atol=1e-15)
    np.testing.assert_allclose(p1[3:], p0[3:] + v0[3:] * dt + 0.5 * u * dt * dt, rtol=0, atol=1e-12)
    # The other group kept its own controller: the same as with both groups in-process is not
    # asked here, only that it moved.
    assert not np.array_equal(p1[:3], p0[:3])


def test_commands_are_saturated_by_the_plant(short_scene):
    sim = gibbsflock.Simulation(gibbsflock.load_scene(short_scene(duration=1.0), overrides=EXTERNAL))
    _, v0 = sim.state()
    sim.set_commands(1, np.array([[10.0, 0.0, 0.0], [0.0, 0.0, 0.0]]))
    sim.step()
    _, v1 = sim.state()
    u_max = sim.observation(3)["limits"]["u_max"]
    assert v1[3, 0] - v0[3, 0] == pytest.approx(u_max * sim.dt, abs=1e-15)


def test_a_step_without_commands_is_refused(short_scene):
    sim = gibbsflock.Simulation(gibbsflock.load_scene(short_scene(duration=1.0), overrides=EXTERNAL))
    sim.set_commands("orange", np.zeros((2, 3)))
    sim.step()
    with pytest.raises(gibbsflock.RunError, match=r"controller 'external' got no command for this step.*"
                                                  r"group orange, robot 3 \(#0 of the group\), step 1"):
        sim.step()
    assert sim.step_index == 1
    with pytest.raises(gibbsflock.ConfigError, match=r"group orange takes a \(2, 3\) array"):
        sim.set_commands("orange", np.zeros((3, 3)))
    with pytest.raises(gibbsflock.ConfigError, match="no group green"):
        sim.set_commands("green", np.zeros((2, 3)))
    with pytest.raises(gibbsflock.ConfigError, match="group purple's commands come from its controller"):
        sim.set_commands("purple", np.zeros((3, 3)))
    sim.set_commands("orange", np.array([[np.nan, 0, 0], [0, 0, 0]]))
    with pytest.raises(gibbsflock.RunError, match="non-finite"):
        sim.step()


def test_run_refuses_an_external_group(short_scene):
    scene = gibbsflock.load_scene(short_scene(duration=1.0), overrides=EXTERNAL)
    with pytest.raises(gibbsflock.ConfigError, match="groups.orange.controller: an `external` controller"):
        gibbsflock.run(scene)


def test_the_observation_is_what_the_controller_sees(short_scene):
    sim = gibbsflock.Simulation(gibbsflock.load_scene(short_scene(duration=1.0), overrides=EXTERNAL))
    p, v = sim.state()
    obs = sim.observation(3)
    assert obs["t"] == 0.0 and obs["step"] == 0 and obs["dt"] == 0.05
    clique = obs["clique"]
    assert clique["id"][0] == 3 and np.array_equal(clique["p"][0], p[3]) and np.array_equal(clique["v"][0], v[3])
    assert set(clique["id"][1:]) <= {4}  # same-group neighbours only
    assert clique["p"].shape == (len(clique["id"]), 3)
    assert obs["reference"]["p"].shape == (3,)
    np.testing.assert_allclose(obs["reference"]["p"], [4, 1.5, 1.2])
    obstacles = obs["obstacles"]
    assert obstacles["p"].shape[1] == 3 and obstacles["radius"].shape == obstacles["dynamic"].shape
    # Asking for observations does not change the run: the step perceives once.
    sim.set_commands("orange", np.zeros((2, 3)))
    sim.step()
    other = gibbsflock.Simulation(gibbsflock.load_scene(sim.scene.file, overrides=EXTERNAL))
    other.set_commands("orange", np.zeros((2, 3)))
    other.step()
    assert np.array_equal(sim.state()[0], other.state()[0])


def test_ctrl_c_stops_a_long_step_keeping_the_steps_done():
    import os
    import signal
    import threading
    from conftest import DOORS
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    sim = gibbsflock.Simulation(gibbsflock.load_scene(DOORS, overrides={"time.duration": 4000}))
    timer = threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            sim.step(sim.total_steps)
    finally:
        timer.join()
        signal.signal(signal.SIGINT, previous)
    done = sim.step_index
    assert 0 < done < sim.total_steps and done % 64 == 0
    sim.step()  # the simulation goes on from there
    assert sim.step_index == done + 1
