#!/usr/bin/env bash
# Installs gibbsflock into a temporary prefix, builds examples/altitude_band
# against it with find_package(gibbsflock), runs the installed contract kit on
# it (ctest in the example's build folder), and loads the plugin by type name
# from GIBBSFLOCK_PLUGIN_PATH in a short run.
set -euo pipefail
SRC="$1"; BUILD="$2"
WORK="$(mktemp -d)"; trap 'rm -rf "$WORK"' EXIT
cmake --install "$BUILD" --prefix "$WORK/prefix" >/dev/null
# The plugin must be built like the host (same compiler: the fingerprint checks it).
CXX_USED="$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$BUILD/CMakeCache.txt")"
cmake -S "$SRC/examples/altitude_band" -B "$WORK/build" -DCMAKE_PREFIX_PATH="$WORK/prefix" \
  -DCMAKE_CXX_COMPILER="$CXX_USED" >/dev/null
cmake --build "$WORK/build" -j2 >/dev/null
test -f "$WORK/build/plugins/libgibbsflock_altitude_band.so"
# The plugin links the plugin API, not the host library.
NEEDED="$(readelf -d "$WORK/build/plugins/libgibbsflock_altitude_band.so")"
grep -q 'libgibbsflock_plugin_api\.so' <<<"$NEEDED"
if grep -q '\[libgibbsflock\.so' <<<"$NEEDED"; then echo "the plugin links the host library"; exit 1; fi
# The contract kit, through the example's gibbsflock_add_contract_tests: every energy contract
# passes on altitude_band (its gradient declaration included).
ctest --test-dir "$WORK/build" --output-on-failure -V > "$WORK/contracts.log" 2>&1 || { cat "$WORK/contracts.log"; exit 1; }
for t in FiniteOnRandomBlocks AddsIntoTheBuffers HeuristicIsMinusTheGradient; do
  grep -q "\[       OK \] Plugins/EnergyContract.$t/altitude_band " "$WORK/contracts.log" || { cat "$WORK/contracts.log"; exit 1; }
done
grep -q "\[       OK \] Plugins/ParamsContract.RoundTripThroughEffectiveConfig/energy_altitude_band " "$WORK/contracts.log"
export GIBBSFLOCK_PLUGIN_PATH="$WORK/build/plugins"
GF="$WORK/prefix/bin/gibbsflock"
"$GF" plugins --describe altitude_band | grep -q "energy altitude_band"
cat > "$WORK/scene.yaml" <<YAML
name: band
time: {dt: 0.05, duration: 3.0}
arena: {min: [0, -3, 0], max: [16, 3, 3]}
groups:
  - name: a
    count: 2
    start: [2, 0, 2.5]
    goal: [3, 0, 1.2]
    reference: {type: waypoints, speed: 0.2, points: [[2, 0, 2.5], [3, 0, 2.5]]}
    controller:
      type: apf_heuristic
      energies:
        - {type: altitude_band, k_z: 2, center: 1.2, half_width: 0.2}
YAML
"$GF" run "$WORK/scene.yaml" --out "$WORK/out" --quiet --threads 1 >/dev/null
# The band pulls the robots down from z = 2.5: the last recorded altitude is lower.
/usr/bin/python3 - "$WORK/out/trajectory.csv" <<'PY'
import csv, sys
rows = list(csv.DictReader(open(sys.argv[1])))
first, last = float(rows[0]["pz"]), float(rows[-1]["pz"])
assert last < first - 0.2, (first, last)
print("out-of-tree plugin loaded and active: z", round(first, 3), "->", round(last, 3))
PY
