#!/usr/bin/env bash
# Honest ends of a run (docs/results.md, "How a run ends"):
#  - SIGINT / SIGTERM: the run finishes its step, keeps trajectory.csv.partial (whole rows),
#    status.json says {"status": "interrupted", "step": k}, no metrics.json, exit 130;
#    a second signal ends it at once, also with 130;
#  - a write error (a full disk, here a small tmpfs): exit 5, status failed naming the file;
#  - a recording that cannot fit the free space is refused before anything is written.
# Usage: honest_ends.sh GIBBSFLOCK_BINARY SOURCE_DIR
set -uo pipefail
GF="$1"; SRC="$2"
DOORS="$SRC/scenarios/doors.yaml"
WORK="$(mktemp -d /tmp/gibbsflock-ends-XXXXXX)"
fail=0
cleanup() { mountpoint -q "$WORK/small" 2>/dev/null && umount "$WORK/small"; rm -rf "$WORK"; }
trap cleanup EXIT
check() {  # DESCRIPTION CONDITION...
  local what="$1"; shift
  if "$@"; then echo "ok   $what"; else echo "FAIL: $what"; fail=1; fi
}

# A run slow enough to be interrupted mid-way (grf_uniform: about 20x real time here).
interrupt() {  # SIGNAL COUNT DIR
  local sig="$1" count="$2" dir="$3"
  "$GF" run "$DOORS" --controller grf_uniform --out "$dir" >/dev/null 2>"$dir.err" &
  local pid=$!
  for _ in $(seq 1 100); do [ -f "$dir/trajectory.csv.partial" ] && break; sleep 0.05; done
  sleep 0.5
  for _ in $(seq 1 "$count"); do kill -s "$sig" "$pid"; done
  wait "$pid"
}

for sig in INT TERM; do
  d="$WORK/$sig"
  interrupt "$sig" 1 "$d"; rc=$?
  check "SIG$sig: exit 130 (got $rc)" [ "$rc" = 130 ]
  check "SIG$sig: status interrupted with its step" grep -q '"status": "interrupted"' "$d/status.json"
  step=$(sed -n 's/.*"step": \([0-9]*\).*/\1/p' "$d/status.json")
  check "SIG$sig: stopped mid-way ($step of 1600 steps)" [ -n "$step" ] && check "SIG$sig: 0 < $step < 1600" [ "$step" -gt 0 -a "$step" -lt 1600 ]
  rows=$(($(wc -l < "$d/trajectory.csv.partial") - 1))
  check "SIG$sig: the partial trajectory holds steps 0..$((step - 1)) of 8 robots ($rows rows)" [ "$rows" = $((8 * step)) ]
  drows=$(($(wc -l < "$d/distances.csv.partial") - 1))
  check "SIG$sig: the partial distances too ($drows rows)" [ "$drows" = $((8 * step)) ]
  check "SIG$sig: whole rows (the files end with a newline)" [ "$(tail -c 1 "$d/trajectory.csv.partial" | od -An -c | tr -d ' ')" = '\n' ]
  check "SIG$sig: no metrics.json" [ ! -e "$d/metrics.json" ]
  check "SIG$sig: no trajectory.csv" [ ! -e "$d/trajectory.csv" ]
  check "SIG$sig: the space kept for the status is released" [ ! -e "$d/.space_for_status" ]
  check "SIG$sig: the message says interrupted" grep -q "interrupted after $step steps" "$d.err"
done

d="$WORK/twice"
interrupt INT 2 "$d"; rc=$?
check "two SIGINTs: exit 130 at once (got $rc)" [ "$rc" = 130 ]
check "two SIGINTs: no metrics.json" [ ! -e "$d/metrics.json" ]

# 1e12 s of doors: about 2e13 rows; refused before the folder is made.
d="$WORK/huge"
out="$("$GF" run "$DOORS" --set time.duration=1.0e12 --out "$d" 2>&1)"; rc=$?
check "a recording that cannot fit: exit 5 (got $rc)" [ "$rc" = 5 ]
check "a recording that cannot fit: the estimate is in the message" grep -q "needs at least" <<<"$out"
check "a recording that cannot fit: nothing written" [ ! -e "$d" ]

# A full disk: a 2.5 MB tmpfs passes the (lower-bound) estimate of doors' recording, about 1.7 MB,
# but not the real one (about 4 MB).
mkdir -p "$WORK/small"
if mount -t tmpfs -o size=2500k tmpfs "$WORK/small" 2>/dev/null; then
  d="$WORK/small/run"
  out="$("$GF" run "$DOORS" --out "$d" 2>&1)"; rc=$?
  check "disk full: exit 5 (got $rc)" [ "$rc" = 5 ]
  check "disk full: the message names the file" grep -q "error writing .*\.csv" <<<"$out"
  check "disk full: status failed" grep -q '"status": "failed"' "$d/status.json"
  check "disk full: status names the file" grep -q '"error": ".*\.csv' "$d/status.json"
  check "disk full: FAILED" [ -e "$d/FAILED" ]
  check "disk full: no metrics.json, no trajectory.csv" [ ! -e "$d/metrics.json" -a ! -e "$d/trajectory.csv" ]
  check "disk full: no temporary file left" bash -c "! ls '$d'/*.tmp 2>/dev/null | grep -q ."
else
  echo "skipped: the full-disk case needs root to mount a tmpfs"
  skipped=1
fi
# 77 (ctest's SKIP_RETURN_CODE for this test): every other case passed, the full-disk case did not run.
[ "$fail" = 0 ] && [ "${skipped:-0}" = 1 ] && exit 77
exit $fail
