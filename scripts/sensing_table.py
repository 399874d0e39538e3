#!/usr/bin/python3
"""Metrics and safety violations against sensing noise, delay and packet loss.

Runs `gibbsflock compare` once per sensing setting (same scene, controllers and
seeds) and prints a markdown table: success rate, collision events per rule,
r_dev, u_avg, L_avg and the smallest distances, per controller and setting.

  scripts/sensing_table.py [--cli build/bin/gibbsflock] [--scene scenarios/doors.yaml]
      [--controllers grf_heuristic,olfati_saber,vasarhelyi] [--seeds 1-10] [--out results/sensing]
"""
import json
import os
import subprocess
import sys

from table_common import cell, parser

# (label, --set overrides): each on top of the scene's own sensing section.
SETTINGS = [
    ("exact", []),
    ("noise 1 cm, 1 cm/s", ["sensing.position_noise=0.01", "sensing.velocity_noise=0.01"]),
    ("noise 2 cm, 2 cm/s", ["sensing.position_noise=0.02", "sensing.velocity_noise=0.02"]),
    ("noise 5 cm, 5 cm/s", ["sensing.position_noise=0.05", "sensing.velocity_noise=0.05"]),
    ("delay 50 ms", ["sensing.delay=0.05"]),
    ("delay 100 ms", ["sensing.delay=0.1"]),
    ("delay 200 ms", ["sensing.delay=0.2"]),
    ("delay 100 ms, as heard", ["sensing.delay=0.1", "sensing.extrapolate=false"]),
    ("delay 200 ms, as heard", ["sensing.delay=0.2", "sensing.extrapolate=false"]),
    ("loss 10 %", ["sensing.packet_loss=0.1"]),
    ("loss 30 %", ["sensing.packet_loss=0.3"]),
    ("loss 50 %", ["sensing.packet_loss=0.5"]),
    ("doors_noisy (1 cm, 50 ms, 5 %)", ["sensing.position_noise=0.01", "sensing.velocity_noise=0.01",
                                       "sensing.delay=0.05", "sensing.packet_loss=0.05"]),
    ("doors_noisy, as heard", ["sensing.position_noise=0.01", "sensing.velocity_noise=0.01",
                               "sensing.delay=0.05", "sensing.packet_loss=0.05", "sensing.extrapolate=false"]),
]


def main():
    ap = parser(__doc__, "results/sensing")
    ap.add_argument("--controllers", default="grf_heuristic,olfati_saber,vasarhelyi")
    ap.add_argument("--threads", default="2")
    args = ap.parse_args()

    rows = []
    for k, (label, sets) in enumerate(SETTINGS):
        out = os.path.join(args.out, "setting%02d" % k)
        cmd = [args.cli, "compare", args.scene, "--controllers", args.controllers, "--seeds", args.seeds,
               "--threads", args.threads, "--out", out, "--force", "--quiet", "--no-figures"]
        for s in sets:
            cmd += ["--set", s]
        print("==", label, file=sys.stderr)
        r = subprocess.run(cmd, stdout=subprocess.DEVNULL)
        if r.returncode != 0:
            sys.exit("error: %s exited with %d" % (" ".join(cmd), r.returncode))
        with open(os.path.join(out, "comparison.json")) as f:
            rows.append((label, json.load(f)))

    print("Scene `%s`, seeds %s; %s. Collision events summed over the seeds (inter-robot / static / dynamic / "
          "arena); the other figures are means over the seeds." % (args.scene, args.seeds, args.controllers))
    print()
    print("| sensing | controller | success | collisions i/s/d/a | r_dev [m] | u_avg [m/s²] | L_avg [m] | "
          "r_inter_min [m] | r_dynamic_min [m] |")
    print("|---|---|---|---|---|---|---|---|---|")
    for label, d in rows:
        for c in d["controllers"]:
            r = d["results"][c]
            ev = r["collision_events"]
            m = r["mean"]
            print("| %s | %s | %.0f %% | %d / %d / %d / %d | %s | %s | %s | %s | %s |" % (
                label, c, 100 * r["success_rate"], ev["inter_robot"], ev["static"], ev["dynamic"], ev["arena"],
                cell(m.get("r_dev")), cell(m.get("u_avg")), cell(m.get("L_avg"), "%.2f"), cell(m.get("r_inter_min")),
                cell(m.get("r_dynamic_min"))))


if __name__ == "__main__":
    main()
