#!/usr/bin/env bash
# scripts/figures.py end to end: a short doors run, then the figures of that run,
# of a comparison and of a sweep built from it; each PNG must be a real image
# (signature, > 10 kB, not one flat colour) with its SVG beside it, and bad
# input (among it a folder without distances.csv) must fail with exit code 2.
# Usage: test_figures.sh GIBBSFLOCK_BINARY SOURCE_DIR
set -euo pipefail
GF="$1"; SRC="$2"
PY=/usr/bin/python3  # Debian's, with matplotlib and numpy
FIG="$SRC/scripts/figures.py"
WORK="$(mktemp -d)"; trap 'rm -rf "$WORK"' EXIT

# The distances come from the host (distances.csv), never from geometry re-implemented in the script.
if grep -nE "box_signed_distance|cylinder_signed_distance|sphere_positions|compute_distances|signed_distance" "$FIG"; then
  echo "figures.py re-implements obstacle distances; it must read distances.csv"; exit 1
fi

"$GF" run "$SRC/scenarios/doors.yaml" --controller apf_heuristic --set time.duration=10 \
  --out "$WORK/run" --quiet --threads 1 >/dev/null

check_pngs() {  # DIR NAME...: each fig_NAME.png valid and not flat, fig_NAME.svg present
  local dir="$1"; shift
  for name in "$@"; do
    test -s "$dir/fig_$name.svg" || { echo "missing $dir/fig_$name.svg"; exit 1; }
  done
  "$PY" - "$dir" "$@" <<'PY'
import os, sys
import matplotlib
matplotlib.use("Agg")
import matplotlib.image as mpimg
import numpy as np
folder, names = sys.argv[1], sys.argv[2:]
for n in names:
    path = os.path.join(folder, f"fig_{n}.png")
    assert os.path.isfile(path), f"missing {path}"
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n", f"{path}: not a PNG (signature)"
    size = os.path.getsize(path)
    assert size > 10 * 1024, f"{path}: only {size} bytes"
    img = mpimg.imread(path)
    rgb = img[..., :3].reshape(-1, 3)
    colours = len(np.unique(np.round(rgb * 255).astype(np.uint8), axis=0))
    assert img.shape[0] > 300 and img.shape[1] > 300, f"{path}: tiny image {img.shape}"
    assert float(rgb.std()) > 0.01 and colours > 50, f"{path}: (nearly) a single flat colour ({colours} colours)"
    print(f"ok {path}: {size} bytes, {img.shape[1]}x{img.shape[0]}, {colours} colours")
PY
}

# A run folder: figures into --out.
"$PY" "$FIG" "$WORK/run" --out "$WORK/fig_run" --quiet
check_pngs "$WORK/fig_run" trajectories metrics min_distances

# A comparison folder from the same run under two controller names (two seeds each).
"$PY" - "$WORK" <<'PY'
import json, os, shutil, sys
w = sys.argv[1]
cmp_dir = os.path.join(w, "cmp")
names = ["apf_heuristic", "apf_copy"]
res = {}
m = json.load(open(os.path.join(w, "run", "metrics.json")))
mean = dict(m["overall"], t_cal_avg=m["timing"]["t_cal_avg"], steady_nn_distance=None)
for n in names:
    for s in (1, 2):
        shutil.copytree(os.path.join(w, "run"), os.path.join(cmp_dir, n, f"seed{s}"))
    res[n] = {"runs": [{"seed": s, "dir": f"{n}/seed{s}"} for s in (1, 2)], "mean": mean,
              "std": {k: (0.0 if v is not None else None) for k, v in mean.items()},
              "collision_events": {"inter_robot": 0, "static": 0, "dynamic": 0}, "success_rate": 1.0}
json.dump({"scene": "doors", "seeds": [1, 2], "controllers": names, "results": res},
          open(os.path.join(cmp_dir, "comparison.json"), "w"))
sweep = {"kind": "sweep", "parameter": "groups.*.controller.sampler.k_u", "values": [0.1, 0.2, 0.4],
         "results": [{"value": v, "mean": dict(mean, t_cal_avg=1e-4 * (1 + 10 * v), r_dev=0.5 - v),
                      "std": {}, "candidates_per_robot_step": 10 + 100 * v, "iterations_per_robot_step": 2.0}
                     for v in (0.1, 0.2, 0.4)]}
os.makedirs(os.path.join(w, "sweep"))
json.dump(sweep, open(os.path.join(w, "sweep", "sweep.json"), "w"))
PY
"$PY" "$FIG" "$WORK/cmp" --quiet  # default: into the results folder itself
check_pngs "$WORK/cmp" trajectories metrics min_distances
"$PY" "$FIG" "$WORK/sweep" --quiet
check_pngs "$WORK/sweep" sweep

# Bad input: exit code 2 and a message, never a silent success.
expect_input_error() {  # DESCRIPTION DIR [TEXT the message must contain]
  local rc=0
  "$PY" "$FIG" "$2" --out "$WORK/bad_out" --quiet 2>"$WORK/err" || rc=$?
  if [ "$rc" -ne 2 ] || ! grep -q "error" "$WORK/err" || ! grep -qF -- "${3:-error}" "$WORK/err"; then
    echo "$1: expected exit code 2 with an error message${3:+ naming $3}, got $rc: $(cat "$WORK/err")"; exit 1
  fi
  echo "ok $1: $(head -1 "$WORK/err")"
}
mkdir "$WORK/empty"
expect_input_error "empty folder" "$WORK/empty"
expect_input_error "missing folder" "$WORK/does_not_exist"
cp -r "$WORK/run" "$WORK/bad_json"; echo "{" > "$WORK/bad_json/metrics.json"
expect_input_error "invalid metrics.json" "$WORK/bad_json"
cp -r "$WORK/run" "$WORK/no_traj"; rm "$WORK/no_traj/trajectory.csv"
expect_input_error "missing trajectory.csv" "$WORK/no_traj"
cp -r "$WORK/run" "$WORK/no_dist"; rm "$WORK/no_dist/distances.csv"  # e.g. a folder from an older build
expect_input_error "missing distances.csv" "$WORK/no_dist" "distances.csv"
cp -r "$WORK/run" "$WORK/short_dist"; head -n 4 "$WORK/run/distances.csv" > "$WORK/short_dist/distances.csv"
expect_input_error "distances.csv of other steps than trajectory.csv" "$WORK/short_dist" "distances.csv"
rm -rf "$WORK/cmp/apf_copy"
expect_input_error "comparison without its run folder" "$WORK/cmp"
echo "figures: all checks passed"
