#!/usr/bin/python3
"""Metrics against receive-side message loss in the distributed mode (docs/distributed.md).

For each seed: the in-process run (`gibbsflock run`, exact sensing), the distributed lockstep
run (`gibbsflock launch --transport dds --mode lockstep --loss P`) for each loss P, the
in-process run with the same loss simulated (`--set sensing.packet_loss=P`, for comparison),
and optionally a realtime row. Prints a markdown table of means over the seeds.

  scripts/loss_table.py [--cli build/bin/gibbsflock] [--scene scenarios/doors.yaml] [--seeds 1-10]
      [--losses 0,0.05,0.1,0.2,0.3,0.5] [--realtime-seeds 1-3] [--realtime-rate 4] [--domain 60] [--out results/loss]
"""
import json
import os
import subprocess
import sys
import time

from table_common import cell, parser


def seeds_of(text):
    out = []
    for part in text.split(","):
        if "-" in part:
            a, b = part.split("-")
            out += list(range(int(a), int(b) + 1))
        elif part:
            out.append(int(part))
    return out


def run(cmd):
    r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    if r.returncode != 0:
        sys.exit("error: %s exited with %d\n%s" % (" ".join(cmd), r.returncode, r.stderr))


def load(d):
    with open(os.path.join(d, "metrics.json")) as f:
        m = json.load(f)
    with open(os.path.join(d, "trajectory.csv"), "rb") as f:
        m["_trajectory"] = f.read()
    return m


def main():
    ap = parser(__doc__, "results/loss")
    ap.add_argument("--controller", default="grf_heuristic")
    ap.add_argument("--losses", default="0,0.05,0.1,0.2,0.3,0.5")
    ap.add_argument("--realtime-seeds", default="1-3", help="seeds of the realtime row at 10 %% loss (none: skip)")
    ap.add_argument("--realtime-rate", default="4")
    ap.add_argument("--domain", default="60")
    args = ap.parse_args()
    seeds = seeds_of(args.seeds)
    losses = [float(x) for x in args.losses.split(",")]
    base = [args.scene, "--controller", args.controller, "--force", "--quiet"]
    rows = []  # (label, [metrics per seed])
    t0 = time.time()

    exact = []
    for s in seeds:
        d = os.path.join(args.out, "inproc", "seed%d" % s)
        run([args.cli, "run"] + base + ["--seed", str(s), "--out", d])
        exact.append(load(d))
    rows.append(("in-process, exact (`run`)", exact))
    for p in losses:
        runs = []
        for s in seeds:
            d = os.path.join(args.out, "dds_lockstep_loss%g" % p, "seed%d" % s)
            run([args.cli, "launch"] + base + ["--seed", str(s), "--transport", "dds", "--mode", "lockstep", "--loss",
                                               str(p), "--domain", args.domain, "--out", d])
            runs.append(load(d))
        rows.append(("DDS lockstep, loss %g %%" % (100 * p), runs))
        print("== dds lockstep loss %g done (%.0f s)" % (p, time.time() - t0), file=sys.stderr)
        if p > 0:
            runs = []
            for s in seeds:
                d = os.path.join(args.out, "inproc_loss%g" % p, "seed%d" % s)
                run([args.cli, "run"] + base + ["--seed", str(s), "--set", "sensing.packet_loss=%g" % p, "--out", d])
                runs.append(load(d))
            rows.append(("in-process, sensing.packet_loss %g %%" % (100 * p), runs))
    if args.realtime_seeds != "none":
        runs = []
        for s in seeds_of(args.realtime_seeds):
            d = os.path.join(args.out, "dds_realtime_loss0.1", "seed%d" % s)
            run([args.cli, "launch"] + base + ["--seed", str(s), "--transport", "dds", "--mode", "realtime", "--rate",
                                               args.realtime_rate, "--loss", "0.1", "--domain", args.domain, "--out", d])
            runs.append(load(d))
        rows.append(("DDS realtime x%s, loss 10 %% (seeds %s)" % (args.realtime_rate, args.realtime_seeds), runs))

    print("Scene `%s`, controller `%s`, seeds %s; collision events summed over the seeds (inter-robot / static / "
          "dynamic / arena), other figures means over the seeds. `= run`: seeds whose trajectory.csv is "
          "byte-identical to the in-process run. Made in %.0f s." % (args.scene, args.controller, args.seeds,
                                                                    time.time() - t0))
    print()
    print("| setting | = run | success | collisions i/s/d/a | r_dev [m] | u_avg [m/s²] | L_avg [m] | r_inter_min [m] | "
          "r_dynamic_min [m] | r_static_min [m] | loss measured | held / dropped per robot-step | mean age [ticks] |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|")
    ref = {m["seed"]: m["_trajectory"] for m in exact}

    def mean(runs, f):
        v = [f(m) for m in runs]
        v = [x for x in v if x is not None]
        return sum(v) / len(v) if v else None

    for label, runs in rows:
        same = sum(1 for m in runs if ref.get(m["seed"]) == m["_trajectory"])
        ev = [sum(m["collisions"][k]["events"] for m in runs) for k in ("inter_robot", "static", "dynamic", "arena")]
        o = lambda k: mean(runs, lambda m: m["overall"].get(k))
        steps = mean(runs, lambda m: m["steps"] * len(m["robots"]))
        if "transport" in runs[0]:
            t = lambda k: mean(runs, lambda m: m["transport"][k])
            loss = "%.1f %%" % (100 * t("loss_rate"))
            hd = "%.2f / %.3f" % (t("states_held") / steps, t("robots_dropped") / steps)
            age = "%.3f" % mean(runs, lambda m: m["transport"]["state_age_ticks"]["mean"])
        elif "sensing" in runs[0]:
            s = lambda k: mean(runs, lambda m: m["sensing"][k])
            loss = "%.1f %%" % (100 * s("loss_rate"))
            hd = "%.2f / %.3f" % (s("states_held") / steps, s("states_dropped") / steps)
            age = "%.3f" % (s("mean_age") / runs[0]["dt"])
        else:
            loss, hd, age = "–", "–", "0"
        print("| %s | %d/%d | %.0f %% | %d / %d / %d / %d | %s | %s | %s | %s | %s | %s | %s | %s | %s |" % (
            label, same, len(runs), 100 * mean(runs, lambda m: 1.0 if m["success"] else 0.0), ev[0], ev[1], ev[2], ev[3],
            cell(o("r_dev")), cell(o("u_avg")), cell(o("L_avg"), "%.2f"), cell(o("r_inter_min")),
            cell(o("r_dynamic_min")), cell(o("r_static_min")), loss, hd, age))


if __name__ == "__main__":
    main()
