#!/usr/bin/env bash
# `gibbsflock new energy` and `gibbsflock new sampler` against an installed gibbsflock, as a
# newcomer uses them: each project configures with find_package(gibbsflock), builds, passes its
# ctest (its own tests through the installed kit, and the contract kit), and its scene flies with
# the new plugin (metrics.json's provenance names the project's library). Then the refusals: an
# existing folder (exit 5), a kind it cannot write and a bad name (exit 2).
set -euo pipefail
SRC="$1"; BUILD="$2"
WORK="$(mktemp -d)"; trap 'rm -rf "$WORK"' EXIT
cmake --install "$BUILD" --prefix "$WORK/prefix" >/dev/null
CXX_USED="$(sed -n 's/^CMAKE_CXX_COMPILER:[A-Z]*=//p' "$BUILD/CMakeCache.txt")"
GF="$WORK/prefix/bin/gibbsflock"
for kind in energy sampler; do
  name="my_$kind"
  P="$WORK/$name"
  "$GF" new "$kind" "$name" --out "$P" > "$WORK/new.log"
  for f in CMakeLists.txt "$name.cpp" "test_$name.cpp" "controllers/${name}_grf.yaml" scene.yaml; do
    test -s "$P/$f" || { echo "new $kind did not write $f"; cat "$WORK/new.log"; exit 1; }
  done
  cmake -S "$P" -B "$P/build" -DCMAKE_PREFIX_PATH="$WORK/prefix" -DCMAKE_CXX_COMPILER="$CXX_USED" >/dev/null
  cmake --build "$P/build" -j2 >/dev/null
  ctest --test-dir "$P/build" --output-on-failure -V > "$WORK/ctest.log" 2>&1 || { cat "$WORK/ctest.log"; exit 1; }
  grep -q "100% tests passed, 0 tests failed out of 2" "$WORK/ctest.log" || { cat "$WORK/ctest.log"; exit 1; }
  grep -q "Contract.Deterministic/$name " "$WORK/ctest.log" || { cat "$WORK/ctest.log"; exit 1; }
  GIBBSFLOCK_PLUGIN_PATH="$P/build/plugins" "$GF" run "$P/scene.yaml" --out "$P/out" --quiet --threads 1 >/dev/null
  /usr/bin/python3 - "$P/out/metrics.json" "$name" "$P/build/plugins/libgibbsflock_$name.so" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
mine = [p for p in m["provenance"]["plugins"] if p["type"] == sys.argv[2]]
assert len(mine) == 1 and mine[0]["library"] == sys.argv[3], m["provenance"]
print("new", mine[0]["kind"], sys.argv[2], "built, tested and flown:", mine[0]["sha256"][:12])
PY
done
set +e
"$GF" new energy my_energy --out "$WORK/my_energy" >/dev/null 2>&1; [ $? = 5 ] || { echo "an existing folder was not refused with exit 5"; exit 1; }
OUT="$("$GF" new observer x --out "$WORK/x" 2>&1)"; [ $? = 2 ] || { echo "$OUT"; exit 1; }
grep -q "Kinds it can write: energy, sampler." <<<"$OUT" || { echo "$OUT"; exit 1; }
"$GF" new energy Bad-Name --out "$WORK/y" >/dev/null 2>&1; [ $? = 2 ] || { echo "a bad name was not refused with exit 2"; exit 1; }
exit 0
