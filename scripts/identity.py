#!/usr/bin/python3
"""Byte-identity list: every shipped scene x every shipped preset, seeds 1-2,
1 and 2 threads, and DDS lockstep on doors. Records the SHA-256 of each run's
trajectory.csv and of its metrics.json without the timing fields (and without
the transport's wall-clock figures: its counters are compared; and without the
`provenance` block, whose library paths differ between build trees and whose
hashes differ between builds by definition), so that two
builds (before and after a refactor) can be compared run by run; record both
with the same version of this script.

  scripts/identity.py record BUILD_BIN OUT.json [--jobs 2] [--only SUBSTR]
  scripts/identity.py compare BEFORE.json AFTER.json

`record` runs `BUILD_BIN/gibbsflock`; `compare` prints every run whose
trajectory or metrics differ and exits 1 if any does.
"""
import argparse
import concurrent.futures as cf
import hashlib
import json
import os
import pathlib
import shutil
import subprocess
import sys
import tempfile

ROOT = pathlib.Path(__file__).resolve().parent.parent
SEEDS = (1, 2)
THREADS = (1, 2)
# Wall-clock figures: everything else in metrics.json is deterministic.
TIMING_KEYS = {"timing", "reference_build_seconds"}
# Added within results schema 1 (the core redesign; the scaled success rule; the plugins' provenance);
# absent from older results. `provenance` names each plugin's library path and SHA-256, which differ
# between the two builds compared by construction.
ADDED_KEYS = {"schema", "goal_tolerance", "provenance"}
# The transport block's wall-clock figures, at any depth (its per_robot entries and their node blocks too),
# and every key ending in _rate_hz. In lockstep the rest is deterministic and compared: the settings, the
# counters of ticks, states and commands, braked robot-steps, timeouts, lost nodes, the states the nodes
# used, held and lost, the state ages in ticks, the sensing counters, the events.
TRANSPORT_WALL_CLOCK = {"wall_seconds", "wait_per_step", "command_latency_ms", "state_age_ms"}
# In realtime what the transport counts follows the wall clock: only its settings are compared.
TRANSPORT_SETTINGS = {"name", "mode", "domain", "robots", "rate", "hold"}


def strip_transport_timing(node):
    if isinstance(node, dict):
        return {k: strip_transport_timing(v) for k, v in node.items()
                if k not in TRANSPORT_WALL_CLOCK and not k.endswith("_rate_hz")}
    if isinstance(node, list):
        return [strip_transport_timing(v) for v in node]
    return node


def transport_without_timing(t):
    if t.get("mode") == "realtime":
        return {k: v for k, v in t.items() if k in TRANSPORT_SETTINGS}
    return strip_transport_timing(t)


def strip_timing(node):
    if isinstance(node, dict):
        return {k: transport_without_timing(v) if k == "transport" else strip_timing(v)
                for k, v in node.items() if k not in TIMING_KEYS | ADDED_KEYS}
    if isinstance(node, list):
        return [strip_timing(v) for v in node]
    return node


def digest_run(folder):
    out = {}
    traj = folder / "trajectory.csv"
    metrics = folder / "metrics.json"
    out["trajectory"] = hashlib.sha256(traj.read_bytes()).hexdigest() if traj.exists() else None
    if metrics.exists():
        m = strip_timing(json.loads(metrics.read_text()))
        out["metrics"] = hashlib.sha256(json.dumps(m, sort_keys=True).encode()).hexdigest()
    else:
        out["metrics"] = None
    return out


def jobs():
    scenes = sorted(p for p in (ROOT / "scenarios").glob("*.yaml"))
    presets = sorted(p.stem for p in (ROOT / "scenarios" / "controllers").glob("*.yaml"))
    for scene in scenes:
        for preset in presets:
            for seed in SEEDS:
                for threads in THREADS:
                    key = f"{scene.stem}/{preset}/seed{seed}/threads{threads}"
                    yield key, ["run", str(scene), "--controller", preset, "--seed", str(seed),
                                "--threads", str(threads)]
    for seed in SEEDS:
        yield f"doors/dds-lockstep/seed{seed}", ["launch", str(ROOT / "scenarios" / "doors.yaml"), "--transport",
                                                 "dds", "--mode", "lockstep", "--seed", str(seed),
                                                 "--domain", str(40 + seed)]


def run_one(binary, key, args, scratch):
    folder = pathlib.Path(scratch) / key.replace("/", "_")
    cmd = [str(binary)] + args + ["--out", str(folder), "--force"]
    proc = subprocess.run(cmd, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    entry = {"exit": proc.returncode}
    entry.update(digest_run(folder))
    if proc.returncode != 0:
        entry["error"] = proc.stderr.strip().splitlines()[-1:] if proc.stderr else []
    shutil.rmtree(folder, ignore_errors=True)
    return key, entry


def record(args):
    binary = pathlib.Path(args.bin) / "gibbsflock"
    todo = [(k, a) for k, a in jobs() if not args.only or args.only in k]
    result = {}
    with tempfile.TemporaryDirectory(prefix="gibbsflock-identity-") as scratch:
        with cf.ThreadPoolExecutor(max_workers=args.jobs) as pool:
            futures = [pool.submit(run_one, binary, k, a, scratch) for k, a in todo]
            for n, f in enumerate(cf.as_completed(futures), 1):
                key, entry = f.result()
                result[key] = entry
                if n % 20 == 0 or n == len(futures):
                    print(f"{n}/{len(futures)} runs", file=sys.stderr, flush=True)
    pathlib.Path(args.out).write_text(json.dumps(dict(sorted(result.items())), indent=1) + "\n")
    failed = [k for k, e in result.items() if e["exit"] != 0]
    print(f"{len(result)} runs recorded in {args.out}; {len(failed)} exited non-zero")
    return 0


def compare(args):
    before = json.loads(pathlib.Path(args.before).read_text())
    after = json.loads(pathlib.Path(args.after).read_text())
    differ = []
    for key in sorted(set(before) | set(after)):
        a, b = before.get(key), after.get(key)
        if a is None or b is None:
            differ.append((key, "missing in " + ("before" if a is None else "after")))
            continue
        what = [f for f in ("exit", "trajectory", "metrics") if a.get(f) != b.get(f)]
        if what:
            differ.append((key, ", ".join(what) + " differ"))
    for key, why in differ:
        print(f"{key}: {why}")
    same = len(set(before) & set(after)) - sum(1 for _, w in differ if not w.startswith("missing"))
    print(f"{same} of {len(set(before) | set(after))} runs identical (trajectory.csv and non-timing metrics)")
    return 1 if differ else 0


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="cmd", required=True)
    r = sub.add_parser("record")
    r.add_argument("bin", help="folder holding the gibbsflock executable (e.g. build/bin)")
    r.add_argument("out")
    r.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    r.add_argument("--only", default="", help="record only runs whose key contains this")
    c = sub.add_parser("compare")
    c.add_argument("before")
    c.add_argument("after")
    a = ap.parse_args()
    return record(a) if a.cmd == "record" else compare(a)


if __name__ == "__main__":
    sys.exit(main())
