#!/usr/bin/python3
"""Prints the metrics of several runs side by side, beside the paper's numbers."""
import json
import os
import sys

# The paper's figures for doors with n = 4 per group (scalability table), heuristic controller.
PAPER = {"r_dev": 0.2359, "u_avg": 0.0697, "L_avg": 18.1798, "r_static_min": 0.1600, "r_dynamic_min": 0.2793,
         "t_cal_avg": 0.0375}
ROWS = [("success", "success"), ("collision events", "collision_events"), ("r_dev [m]", "r_dev"),
        ("u_avg [m/s^2]", "u_avg"), ("u_avg applied [m/s^2]", "u_avg_applied"), ("L_avg [m]", "L_avg"),
        ("r_static_min [m]", "r_static_min"), ("r_dynamic_min [m]", "r_dynamic_min"),
        ("r_inter_min [m]", "r_inter_min"), ("t_cal_avg [s]", "t_cal_avg"), ("candidates/robot-step", "candidates"),
        ("iterations/robot-step", "iterations")]


def value(m, key):
    if key in ("success", "collision_events"):
        return m[key]
    if key == "t_cal_avg":
        return m["timing"]["t_cal_avg"]
    if key == "candidates":
        return m["controller_stats"]["candidates_per_robot_step"]
    if key == "iterations":
        return m["controller_stats"]["iterations_per_robot_step"]
    return m["overall"][key]


def fmt(v):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    return f"{v:.4f}" if abs(v) < 100 else f"{v:.1f}"


def main():
    out, names = sys.argv[1], sys.argv[2:]
    runs = {}
    for n in names:
        path = os.path.join(out, n, "metrics.json")
        if os.path.exists(path):
            with open(path) as f:
                runs[n] = json.load(f)
    cols = list(runs) + ["paper (n=4)"]
    width = max(len(c) for c in cols) + 2
    print("metric".ljust(24) + "".join(c.rjust(width) for c in cols))
    for label, key in ROWS:
        cells = [fmt(value(runs[n], key)) for n in runs] + [fmt(PAPER.get(key))]
        print(label.ljust(24) + "".join(c.rjust(width) for c in cells))
    print("\nThe paper's t_cal_avg is MATLAB on an i7-8550U; ours is C++ on this machine (not comparable as times).")
    print("Results: " + out)


if __name__ == "__main__":
    main()
