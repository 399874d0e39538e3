"""The `python` energy: a term written in Python inside a C++ controller."""
import re
import sys
from pathlib import Path

import numpy as np
import pytest

import gibbsflock
from conftest import DOORS

sys.path.insert(0, str(Path(__file__).resolve().parent))
import python_terms  # noqa: E402

TERM = "groups.*.controller.energies.goal_position"
SHORT = {"time.duration": 10.0}


def with_term(cls, **params):
    extra = "".join(f", {k}: {v}" for k, v in params.items())
    return {**SHORT, TERM: f"{{type: python, module: python_terms, class: {cls}{extra}}}"}


def test_a_python_term_equal_to_the_cpp_one_gives_the_same_controls():
    cpp = gibbsflock.run(gibbsflock.load_scene(DOORS, seed=2, overrides=SHORT))
    before = python_terms.calls["unary"]
    scene = gibbsflock.load_scene(DOORS, seed=2, overrides=with_term("GoalPosition", k_rp=5, k_rv_prime=0.1))
    ours = gibbsflock.run(scene)
    assert python_terms.calls["unary"] - before > 1000  # the controller did call it
    for key in ("u_cmd", "u", "p", "v"):
        assert np.array_equal(ours.trajectory[key], cpp.trajectory[key]), key
    assert "type: python" in scene.config and "k_rp: 5.0" in scene.config


def test_threads_take_turns_in_the_term():
    one = gibbsflock.run(gibbsflock.load_scene(DOORS, seed=2, overrides=with_term("GoalPosition")), threads=1)
    two = gibbsflock.run(gibbsflock.load_scene(DOORS, seed=2, overrides=with_term("GoalPosition")), threads=2)
    assert np.array_equal(one.trajectory["u_cmd"], two.trajectory["u_cmd"])


def test_numpy_prototype_is_close():
    cpp = gibbsflock.run(gibbsflock.load_scene(DOORS, seed=2, overrides={"time.duration": 2.0}))
    ours = gibbsflock.run(gibbsflock.load_scene(DOORS, seed=2, overrides={
        **with_term("NumpyGoalPosition"), "time.duration": 2.0}))
    assert np.max(np.abs(ours.trajectory["p"] - cpp.trajectory["p"])) < 1e-6


def test_a_python_exception_stops_the_run_naming_the_term_the_robot_and_the_step():
    scene = gibbsflock.load_scene(DOORS, overrides=with_term("Faulty", after=20))
    with pytest.raises(gibbsflock.RunError) as e:
        gibbsflock.run(scene)
    message = str(e.value)
    assert "python energy 'python_terms.Faulty' raised in unary(): ValueError: the term gave up " \
           "(python_terms.py:52)" in message
    assert "\n" not in message
    assert re.search(r"\(group purple, robot \d \(#\d of the group\), step \d+ \(t = [0-9.]+ s\)\)$", message), message
    sim = gibbsflock.Simulation(scene)
    with pytest.raises(gibbsflock.RunError, match="the term gave up"):
        sim.step(10)


def test_wrong_answers_and_classes_are_refused():
    with pytest.raises(gibbsflock.RunError, match=r"python energy 'python_terms.WrongShape': unary\(\) returned"):
        gibbsflock.run(gibbsflock.load_scene(DOORS, overrides=with_term("WrongShape")))
    with pytest.raises(gibbsflock.ConfigError, match="python_terms.NoUnary has no method unary"):
        gibbsflock.Simulation(gibbsflock.load_scene(DOORS, overrides=with_term("NoUnary")))
    with pytest.raises(gibbsflock.ConfigError, match="cannot build python_terms.Missing: AttributeError"):
        gibbsflock.Simulation(gibbsflock.load_scene(DOORS, overrides=with_term("Missing")))
    with pytest.raises(gibbsflock.ConfigError, match="cannot build python_terms.GoalPosition: TypeError"):
        gibbsflock.Simulation(gibbsflock.load_scene(DOORS, overrides=with_term("GoalPosition", k_nope=1)))
    with pytest.raises(gibbsflock.ConfigError, match=r"energies\.python\.k_rp: expected a number, found .x."):
        gibbsflock.load_scene(DOORS, overrides={TERM: "{type: python, module: python_terms, class: GoalPosition, k_rp: x}"})
    with pytest.raises(gibbsflock.ConfigError, match="missing required key 'class'"):
        gibbsflock.load_scene(DOORS, overrides={TERM: "{type: python, module: python_terms}"})


def test_a_term_may_keep_its_candidate_arrays():
    python_terms.KeepingGoalPosition.kept.clear()
    gibbsflock.run(gibbsflock.load_scene(DOORS, seed=2, overrides={**with_term("KeepingGoalPosition"),
                                                                   "time.duration": 1.0}))
    kept = python_terms.KeepingGoalPosition.kept
    assert len(kept) > 100
    assert all(not p.flags.writeable for p, _ in kept)
    # after the run, long after the controller reused (and freed) its scratch
    assert all(np.array_equal(p, copy) for p, copy in kept)
