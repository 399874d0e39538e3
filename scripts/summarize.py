#!/usr/bin/python3
"""Prints a comparison (comparison.json) side by side with the paper's numbers."""
import json
import os
import sys

# The paper's doors figures, n = 4 per group (its scalability table; our method).
PAPER_DOORS = {"r_dev": 0.2359, "u_avg": 0.0697, "L_avg": 18.1798, "r_static_min": 0.1600, "r_dynamic_min": 0.2793,
               "t_cal_avg": 0.0375}
# The paper's steady-state nearest-neighbour distances for r_f = 0.421 m (its trajectory figure caption).
PAPER_NN = {"grf_uniform": 0.417, "grf_heuristic": 0.412, "grf_paper": 0.412, "olfati_saber": 0.3912,
            "vasarhelyi": 0.3978}
ROWS = [("r_dev [m]", "r_dev"), ("u_avg [m/s^2]", "u_avg"), ("u_avg applied [m/s^2]", "u_avg_applied"),
        ("L_avg [m]", "L_avg"), ("r_static_min [m]", "r_static_min"), ("r_dynamic_min [m]", "r_dynamic_min"),
        ("r_inter_min [m]", "r_inter_min"), ("steady nn distance [m]", "steady_nn_distance"),
        ("t_cal_avg [s]", "t_cal_avg"), ("candidates/robot-step", "candidates_per_robot_step"),
        ("iterations/robot-step", "iterations_per_robot_step")]


def fmt(v):
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if v != 0 and abs(v) < 1e-3:
        return f"{v:.2e}"
    return f"{v:.4f}" if abs(v) < 100 else f"{v:.1f}"


def main():
    out = sys.argv[1]
    path = os.path.join(out, "comparison.json")
    if not os.path.exists(path):
        sys.exit(f"error: {path} not found")
    with open(path) as f:
        c = json.load(f)
    names = c["controllers"]
    doors = c["scene"] == "doors"
    paper = PAPER_DOORS if doors else {}
    cols = names + (["paper (n=4)"] if doors else [])
    width = max(12, max(len(n) for n in cols) + 2)
    print(f"{c['scene']}, seeds {c['seeds']}: mean over seeds")
    print("metric".ljust(24) + "".join(n.rjust(width) for n in cols))
    res = c["results"]
    print("success rate".ljust(24) + "".join(f"{100 * res[n]['success_rate']:.0f} %".rjust(width) for n in names))
    for rule in ("inter_robot", "static", "dynamic"):
        print(f"collisions {rule}".ljust(24) + "".join(str(res[n]["collision_events"].get(rule, 0)).rjust(width) for n in names))
    for label, key in ROWS:
        cells = [fmt(res[n]["mean"].get(key)) for n in names] + ([fmt(paper.get(key))] if doors else [])
        print(label.ljust(24) + "".join(x.rjust(width) for x in cells))
    if not doors:
        print("paper: nn distance".ljust(24) + "".join(fmt(PAPER_NN.get(n)).rjust(width) for n in names))
    if doors:
        print("\nThe paper's t_cal_avg is MATLAB on an i7-8550U; ours is C++ on this machine: times are not comparable.")
        print("The paper's commanded u_avg cannot be reached without a zero candidate (|u| >= u_max/n_u = 0.2): "
              "docs/deviations.md.")
    figs = sorted(f for f in os.listdir(out) if f.startswith("fig_") and f.endswith(".png"))
    print("Table: " + os.path.join(out, "comparison.md"))
    if figs:
        print("Figures: " + ", ".join(os.path.join(out, f) for f in figs))


if __name__ == "__main__":
    main()
