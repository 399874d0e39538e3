#!/usr/bin/env bash
# Installs gibbsflock into a temporary prefix, builds examples/altitude_band
# against it with find_package(gibbsflock), runs the installed contract kit on
# it (ctest in the example's build folder), and loads the plugin by type name
# from GIBBSFLOCK_PLUGIN_PATH in a short run. Then: the installed binary does not
# search this build tree; `cmake --install --prefix` of the plugin writes nothing outside
# the prefix, and the installed gibbsflock finds it there with GIBBSFLOCK_PLUGIN_PATH unset;
# the same plugin built by another compiler is refused with exit code 3.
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
# The plugin's own tests, through gibbsflock_add_plugin_test and the installed kit's make<Energy>.
for t in PenaltyOutsideTheBandOnly HeuristicPullsDownIntoTheBandWithoutAllocating NegativeHalfWidthIsRefused; do
  grep -q "\[       OK \] AltitudeBand.$t " "$WORK/contracts.log" || { cat "$WORK/contracts.log"; exit 1; }
done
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
unset GIBBSFLOCK_PLUGIN_PATH

# The installed binary searches its own prefix, never the build tree it was built in
# (whose plugins may be stale); the build tree's binary does search it.
sed 's/type: altitude_band/type: no_such_term/' "$WORK/scene.yaml" > "$WORK/unknown.yaml"
searched() { { "$1" validate "$WORK/unknown.yaml" 2>&1 || true; } | sed -n 's/.*Searched://p'; }
INSTALLED_SEARCHED="$(searched "$GF")"
BUILD_SEARCHED="$(searched "$BUILD/bin/gibbsflock")"
grep -qF "$WORK/prefix/" <<<"$INSTALLED_SEARCHED" || { echo "installed binary: Searched:$INSTALLED_SEARCHED"; exit 1; }
if grep -qF "$BUILD" <<<"$INSTALLED_SEARCHED"; then echo "the installed binary searches the build tree:$INSTALLED_SEARCHED"; exit 1; fi
grep -qF "$BUILD/lib/gibbsflock/plugins" <<<"$BUILD_SEARCHED" || { echo "build binary: Searched:$BUILD_SEARCHED"; exit 1; }

# `cmake --install --prefix` of the plugin project (which does not include GNUInstallDirs) puts
# every file under that prefix: here the installed gibbsflock's, where it finds the plugin beside
# itself, with no GIBBSFLOCK_PLUGIN_PATH.
cmake --install "$WORK/build" --prefix "$WORK/prefix" >/dev/null
test -s "$WORK/build/install_manifest.txt"
while read -r f; do
  case "$f" in "$WORK/prefix/"*) ;; *) echo "installed outside the prefix: $f"; exit 1 ;; esac
done < "$WORK/build/install_manifest.txt"
LIBDIR="$(sed -n 's/^CMAKE_INSTALL_LIBDIR:[A-Z]*=//p' "$BUILD/CMakeCache.txt")"
INSTALLED_PLUGIN="$WORK/prefix/$LIBDIR/gibbsflock/plugins/libgibbsflock_altitude_band.so"
grep -qxF "$INSTALLED_PLUGIN" "$WORK/build/install_manifest.txt"
"$GF" plugins --describe altitude_band | grep -qF "library: $INSTALLED_PLUGIN"
"$GF" run "$WORK/scene.yaml" --out "$WORK/out_installed" --quiet --threads 1 >/dev/null
cmp "$WORK/out/trajectory.csv" "$WORK/out_installed/trajectory.csv"

# The same plugin built by another compiler: refused at load, and a scene that names its type
# stops with exit code 3 (a plugin library that cannot be loaded), naming the reason.
case "$CXX_USED" in *clang*) OTHER_CXX="$(command -v g++ || true)" ;; *) OTHER_CXX="$(command -v clang++-14 || command -v clang++ || true)" ;; esac
if [ -n "$OTHER_CXX" ]; then
  cmake -S "$SRC/examples/altitude_band" -B "$WORK/other" -DCMAKE_PREFIX_PATH="$WORK/prefix" \
    -DCMAKE_CXX_COMPILER="$OTHER_CXX" >/dev/null
  cmake --build "$WORK/other" --target gibbsflock_altitude_band -j2 >/dev/null
  set +e
  OUT="$(GIBBSFLOCK_PLUGIN_PATH="$WORK/other/plugins" "$GF" validate "$WORK/scene.yaml" 2>&1)"; CODE=$?
  set -e
  [ "$CODE" = 3 ] || { echo "another compiler's plugin: exit $CODE, expected 3: $OUT"; exit 1; }
  grep -q "energy type 'altitude_band' is in a plugin library that could not be loaded" <<<"$OUT" || { echo "$OUT"; exit 1; }
  grep -q "same compiler" <<<"$OUT" || { echo "$OUT"; exit 1; }
  echo "a plugin built by $OTHER_CXX is refused with exit code 3"
else
  echo "no second compiler found: the other-compiler check was skipped"
fi
