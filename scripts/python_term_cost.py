#!/usr/bin/python3
"""The cost of an energy term written in Python against the same term in C++ (docs/python.md,
"Energy terms in Python"): doors (seed 2, grf_heuristic, one thread) with one more goal_position
term of negligible gains (k_rp = k_rv_prime = 1e-300: every control and so every evaluation stays
the same), in C++, in Python operation for operation (math.exp per candidate) and in plain numpy.
The extra wall time over the run without it, divided by the term's calls (unary and heuristic),
is its cost per call.

    PYTHONPATH=build/python /usr/bin/python3 scripts/python_term_cost.py [--repeat 3]
"""
import argparse
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "python" / "tests"))  # python_terms: the test suite's Python goal_position
import gibbsflock  # noqa: E402
import python_terms  # noqa: E402

EXTRA = {
    "none": None,
    "c++": "{type: goal_position, name: extra, k_rp: 1.0e-300, k_rv_prime: 1.0e-300}",
    "python (math)": "{type: python, name: extra, module: python_terms, class: GoalPosition, "
                     "k_rp: 1.0e-300, k_rv_prime: 1.0e-300}",
    "python (numpy)": "{type: python, name: extra, module: python_terms, class: NumpyGoalPosition, "
                      "k_rp: 1.0e-300, k_rv_prime: 1.0e-300}",
}


def scene_with(folder, extra):
    """doors beside a preset `measured`: grf_heuristic with the extra term last."""
    preset = (ROOT / "scenarios" / "controllers" / "grf_heuristic.yaml").read_text()
    if extra:
        preset = preset.rstrip("\n") + f"\n  - {extra}\n"
    (folder / "controllers").mkdir(exist_ok=True)
    (folder / "controllers" / "measured.yaml").write_text(preset)
    shutil.copy(ROOT / "scenarios" / "doors.yaml", folder / "doors.yaml")
    return gibbsflock.load_scene(folder / "doors.yaml", controller="measured", seed=2)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3, help="runs of each variant; the fastest counts")
    args = ap.parse_args()
    walls, calls, trajectories = {}, {}, {}
    with tempfile.TemporaryDirectory() as tmp:
        for label, extra in EXTRA.items():
            folder = Path(tmp) / label.replace(" ", "_").replace("(", "").replace(")", "")
            folder.mkdir()
            scene = scene_with(folder, extra)
            best = float("inf")
            for _ in range(args.repeat):
                python_terms.calls.update(unary=0, heuristic=0)
                t0 = time.perf_counter()
                result = gibbsflock.run(scene)
                best = min(best, time.perf_counter() - t0)
            walls[label], calls[label] = best, dict(python_terms.calls)
            trajectories[label] = result.trajectory["p"]
    unary, heuristic = calls["python (math)"]["unary"], calls["python (math)"]["heuristic"]
    robot_steps = trajectories["none"].shape[1] * (trajectories["none"].shape[0] - 1)
    print(f"doors seed 2, grf_heuristic, 1 thread, fastest of {args.repeat}: the extra term is called {unary} times "
          f"for the candidates (unary, {unary / robot_steps:.2f} per robot-step) and {heuristic} times for u_g")
    print("| extra term | run wall [s] | extra wall per call [us] | same trajectory |")
    print("|---|---|---|---|")
    for label in EXTRA:
        extra_us = (walls[label] - walls["none"]) / (unary + heuristic) * 1e6 if label != "none" else 0.0
        same = (trajectories[label] == trajectories["none"]).all()
        print(f"| {label} | {walls[label]:.3f} | {extra_us:.1f} | {'yes' if same else 'no'} |")


if __name__ == "__main__":
    main()
