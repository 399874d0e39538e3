#!/usr/bin/env bash
# A build without tuning (-DGIBBSFLOCK_TUNING=OFF) or without the distributed mode
# (-DGIBBSFLOCK_DDS=OFF) still lists the missing commands; each fails with exit 2
# and names the build option that brings it, whatever its arguments.
# Usage: absent_commands.sh GIBBSFLOCK_BINARY SOURCE_DIR tuning|dds
set -uo pipefail
GF="$1"; SRC="$2"; PART="$3"
DOORS="$SRC/scenarios/doors.yaml"
fail=0
expect() {  # WORDS ARGS...: exit 2 and WORDS in the output
  local words="$1"; shift
  local out rc
  out="$("$GF" "$@" 2>&1)"; rc=$?
  if [ "$rc" != 2 ] || [[ "$out" != *"$words"* ]]; then
    echo "FAIL: gibbsflock $* -> exit $rc, expected 2 and '$words'; output: $out"; fail=1
  else
    echo "ok   gibbsflock $*"
  fi
}
case "$PART" in
  tuning)
    expect "tune: this gibbsflock was built without tuning" tune "$DOORS" --space grf_heuristic --out /nonexistent/t
    expect "-DGIBBSFLOCK_TUNING=ON" tune
    expect "--tuned: this gibbsflock was built without tuning" compare "$DOORS" --controllers apf_heuristic --tuned /nonexistent/t
    ;;
  dds)
    for cmd in sim node launch; do
      expect "$cmd: this gibbsflock was built without the distributed mode" "$cmd" "$DOORS" --transport dds --domain 3
      expect "-DGIBBSFLOCK_DDS=ON" "$cmd"
    done
    ;;
  *) echo "usage: $0 GIBBSFLOCK SOURCE_DIR tuning|dds"; exit 1 ;;
esac
"$GF" --help | grep -q "^  tune " || { echo "FAIL: tune is not listed in --help"; fail=1; }
exit $fail
