#!/usr/bin/python3
"""The open readings of the paper (docs/deviations.md, "Readings"), measured.

For every reading, each of its option values on the door scenes, safety filter
off (the paper's presets with the paper's per-n gains: grf_paper on doors,
doors_n2, doors_n4; grf_paper_n6, grf_paper_n8) and on (grf_heuristic,
grf_heuristic_n6, grf_heuristic_n8); one `gibbsflock run` per scene, filter,
value and seed, two at a time, single-threaded. The first value of a reading is
today's default; its runs are shared by every reading. Prints one markdown table
per reading: collision events summed over the seeds (inter-robot / static /
dynamic / arena), successes, the worst (smallest) r_dynamic_min and
r_static_min over the seeds, the mean r_dev and the mean candidates per
robot-step (and, for D5, the mean control wall time per step t_cal_avg, which
varies with the machine's load). Runs already in --out are reused (delete the
folder to redo them).

  scripts/readings_table.py [--cli build/bin/gibbsflock] [--seeds 1-10]
      [--seeds-for doors_n2=1-5,doors_n4=1-5] [--scenes doors,doors_n2,doors_n4,doors_n6,doors_n8]
      [--readings D1,D2,D3,W1,W3,D5,D6] [--jobs 2] [--out results/readings]
"""
import argparse
import concurrent.futures as cf
import json
import os
import subprocess
import sys

from table_common import cell

ALL = "groups.*.controller."
# (id, title, [(value label, --set overrides)]): the first value is today's default.
READINGS = [
    ("D1", "mean-field coupling (grf_predictive `coupling`)",
     [("neighbours_within_rs", []), ("whole_clique", [ALL + "coupling=whole_clique"])]),
    ("D2", "gate of psi_or (obstacle_repulsion `gate`)",
     [("always", []), ("risk_cone", [ALL + "energies.obstacle_repulsion.gate=risk_cone"])]),
    ("D3", "neighbour prediction (grf_predictive `neighbor_model`)",
     [("full_set", []), ("current_input", [ALL + "neighbor_model=current_input"])]),
    ("W1", "exact u_g direction in the cone (heuristic_cone `exact_heuristic`)",
     [("true", []), ("false", [ALL + "sampler.exact_heuristic=false"])]),
    ("W3", "delta of the transition rho (obstacle_direction `delta_as`)",
     [("z_value", []), ("band_fraction", [ALL + "energies.obstacle_direction.delta_as=band_fraction"])]),
    # The paper's non-heuristic version: k_u = 1 and no exact u_g direction is
    # the uniform sampler's set, in its order (grf_uniform, grf_uniform_filtered).
    ("D5", "heuristic cone against the paper's non-heuristic version (k_u = 1)",
     [("heuristic_cone", []), ("uniform (k_u = 1)", [ALL + "sampler.k_u=1", ALL + "sampler.exact_heuristic=false"])]),
]
# D6: the Vásárhelyi baseline's k_n (no safety filter to switch).
VASARHELYI = ("D6", "Vásárhelyi's k_n (vasarhelyi `k_n_target`)",
              [("none", []), ("r0_rep", [ALL + "k_n_target=r0_rep"])])
PRESETS = {  # scene -> (filter off, filter on): the paper's per-n gains
    "doors": ("grf_paper", "grf_heuristic"), "doors_n2": ("grf_paper", "grf_heuristic"),
    "doors_n4": ("grf_paper", "grf_heuristic"), "doors_n6": ("grf_paper_n6", "grf_heuristic_n6"),
    "doors_n8": ("grf_paper_n8", "grf_heuristic_n8"),
}


def seed_list(text):
    """"1-10" or "1,3,5" as a list of ints."""
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out += list(range(int(lo), int(hi or lo) + 1))
    return out


def run(cli, out_root, scene, preset, sets, seed):
    """One run (reused if its metrics.json exists); returns metrics.json as a dict."""
    key = "%s_%s_%s_seed%d" % (scene, preset, "+".join(s.replace(ALL, "").replace("*", "all") for s in sets) or
                               "default", seed)
    folder = os.path.join(out_root, key.replace("/", "_").replace("=", "-"))
    metrics = os.path.join(folder, "metrics.json")
    if not os.path.exists(metrics):
        cmd = [cli, "run", os.path.join("scenarios", scene + ".yaml"), "--controller", preset, "--seed", str(seed),
               "--threads", "1", "--out", folder, "--force", "--quiet"]
        for s in sets:
            cmd += ["--set", s]
        r = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        if r.returncode != 0:
            sys.exit("error: %s exited with %d: %s" % (" ".join(cmd), r.returncode, r.stderr.strip()))
    with open(metrics) as f:
        return json.load(f)


def summary(results):
    """Events per rule summed, successes, worst minima, mean r_dev and candidates over the seeds' metrics."""
    ev = [sum(m["collisions"][k]["events"] for m in results) for k in ("inter_robot", "static", "dynamic", "arena")]

    def worst(name):
        vals = [m["overall"].get(name) for m in results if m["overall"].get(name) is not None]
        return min(vals) if vals else None
    cands = [m.get("controller_stats", {}).get("candidates_per_robot_step") for m in results]
    cands = [c for c in cands if c is not None]
    tcal = [m["timing"]["t_cal_avg"] for m in results]
    return {"events": ev, "success": sum(1 for m in results if m["success"]), "n": len(results),
            "r_dynamic_min": worst("r_dynamic_min"), "r_static_min": worst("r_static_min"),
            "r_dev": sum(m["overall"]["r_dev"] for m in results) / len(results),
            "candidates": sum(cands) / len(cands) if cands else None, "t_cal": sum(tcal) / len(tcal)}


def cases(args, readings):
    """Every (reading, value, scene, filter, preset, sets, seed) to run."""
    for rid, _, values in readings:
        for label, sets in values:
            for scene in args.scenes:
                for seed in args.seeds_of[scene]:
                    if rid == "D6":
                        yield rid, label, scene, "–", "vasarhelyi", sets, seed
                        continue
                    for flt, preset in zip(("off", "on"), PRESETS[scene]):
                        yield rid, label, scene, flt, preset, sets, seed


def measure(args, readings):
    """Runs every case, `args.jobs` at a time; returns {(reading, value, scene, filter): [metrics]}."""
    todo = list(cases(args, readings))
    unique = {}
    for rid, label, scene, flt, preset, sets, seed in todo:
        unique.setdefault((scene, preset, tuple(sets), seed), None)
    with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
        futures = {k: pool.submit(run, args.cli, args.out, k[0], k[1], list(k[2]), k[3]) for k in unique}
        for n, (k, f) in enumerate(futures.items(), 1):
            unique[k] = f.result()
            if n % 20 == 0 or n == len(futures):
                print("%d/%d runs" % (n, len(futures)), file=sys.stderr, flush=True)
    grouped = {}
    for rid, label, scene, flt, preset, sets, seed in todo:
        grouped.setdefault((rid, label, scene, flt), []).append(unique[(scene, preset, tuple(sets), seed)])
    return grouped


def print_tables(args, readings, grouped):
    for rid, title, values in readings:
        print("### %s: %s" % (rid, title))
        print()
        timed = rid == "D5"  # wall time: noisy on a shared machine, shown only where it is the point
        print("| scene | filter | %s | seeds | collisions i/s/d/a | successes | worst r_dynamic_min [m] | "
              "worst r_static_min [m] | mean r_dev [m] | candidates / robot-step |%s" %
              (rid, " t_cal_avg [ms] |" if timed else ""))
        print("|---|---|---|---|---|---|---|---|---|---|" + ("---|" if timed else ""))
        for scene in args.scenes:
            for flt in (("–",) if rid == "D6" else ("off", "on")):
                for label, _ in values:
                    s = summary(grouped[(rid, label, scene, flt)])
                    print("| %s | %s | %s | %s | %s | %d/%d | %s | %s | %s | %s |%s" % (
                        scene, flt, label, args.seed_text[scene], " / ".join(str(e) for e in s["events"]),
                        s["success"], s["n"], cell(s["r_dynamic_min"]), cell(s["r_static_min"]),
                        cell(s["r_dev"], "%.4f"), cell(s["candidates"], "%.1f"),
                        " %.3f |" % (1e3 * s["t_cal"]) if timed else ""))
        print()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cli", default="build/bin/gibbsflock")
    ap.add_argument("--seeds", default="1-10")
    ap.add_argument("--seeds-for", default="", help="per-scene seeds, e.g. doors_n2=1-5,doors_n4=1-5")
    ap.add_argument("--scenes", default="doors,doors_n2,doors_n4,doors_n6,doors_n8")
    ap.add_argument("--readings", default="D1,D2,D3,W1,W3,D5,D6")
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--out", default="results/readings")
    args = ap.parse_args()
    args.scenes = args.scenes.split(",")
    for s in args.scenes:
        if s not in PRESETS:
            sys.exit("error: --scenes: unknown scene %r (known: %s)" % (s, ", ".join(PRESETS)))
    args.seed_text = {s: args.seeds for s in args.scenes}
    for item in filter(None, args.seeds_for.split(",")):
        scene, _, seeds = item.partition("=")
        if scene not in args.seed_text or not seeds:
            sys.exit("error: --seeds-for: %r is not SCENE=SEEDS with a scene of --scenes" % item)
        args.seed_text[scene] = seeds
    args.seeds_of = {s: seed_list(t) for s, t in args.seed_text.items()}
    known = {r[0]: r for r in READINGS + [VASARHELYI]}
    wanted = args.readings.split(",")
    for r in wanted:
        if r not in known:
            sys.exit("error: --readings: unknown reading %r (known: %s)" % (r, ", ".join(known)))
    readings = [known[r] for r in wanted]
    grouped = measure(args, readings)
    print_tables(args, readings, grouped)


if __name__ == "__main__":
    main()
