#!/usr/bin/env bash
# The Debian package: `cpack -G DEB` in the build folder writes gibbsflock_<version>_<arch>.deb
# with its dependencies declared; unpacked into a fresh root (dpkg-deb -x: no root rights, no
# change to this system), its gibbsflock, with GIBBSFLOCK_PLUGIN_PATH unset, flies doors from the
# scene and presets it ships, loading only the plugins it ships.
set -euo pipefail
BUILD="$1"
WORK="$(mktemp -d)"; trap 'rm -rf "$WORK"' EXIT
VERSION="$(sed -n 's/^CMAKE_PROJECT_VERSION:[A-Z]*=//p' "$BUILD/CMakeCache.txt")"
ARCH="$(dpkg --print-architecture)"
(cd "$WORK" && cpack -G DEB --config "$BUILD/CPackConfig.cmake" -B "$WORK/pkg" > "$WORK/cpack.log" 2>&1) ||
  { cat "$WORK/cpack.log"; exit 1; }
DEB="$WORK/pkg/gibbsflock_${VERSION}_${ARCH}.deb"
test -f "$DEB" || { ls "$WORK/pkg"; cat "$WORK/cpack.log"; exit 1; }
DEPENDS="$(dpkg-deb -f "$DEB" Depends)"
for dep in libyaml-cpp libfcl libeigen3-dev libc6 libstdc++6; do
  grep -q "$dep" <<<"$DEPENDS" || { echo "Depends lacks $dep: $DEPENDS"; exit 1; }
done
dpkg-deb -x "$DEB" "$WORK/root"
ROOT="$WORK/root/usr"
for f in bin/gibbsflock include/gibbsflock/plugin.hpp lib/cmake/gibbsflock/gibbsflockConfig.cmake \
         share/gibbsflock/scenarios/doors.yaml share/gibbsflock/scenarios/controllers/grf_heuristic.yaml \
         lib/gibbsflock/plugins/libgibbsflock_grf_predictive.so; do
  test -e "$ROOT/$f" || { echo "the package lacks usr/$f"; exit 1; }
done
unset GIBBSFLOCK_PLUGIN_PATH GIBBSFLOCK_PRESET_PATH
"$ROOT/bin/gibbsflock" run "$ROOT/share/gibbsflock/scenarios/doors.yaml" --set time.duration=4 \
  --out "$WORK/out" --quiet --threads 1 >/dev/null
# A scene elsewhere (no controllers/ beside it) names a shipped preset: found in the package.
cp "$ROOT/share/gibbsflock/scenarios/doors.yaml" "$WORK/my_doors.yaml"
"$ROOT/bin/gibbsflock" validate "$WORK/my_doors.yaml" --controller grf_paper >/dev/null
/usr/bin/python3 - "$WORK/out/metrics.json" "$ROOT/lib/gibbsflock/plugins/" <<'PY'
import json, sys
m = json.load(open(sys.argv[1]))
libs = [p["library"] for p in m["provenance"]["plugins"]]
assert libs and all(l.startswith(sys.argv[2]) for l in libs), libs
print("doors flown from the package:", len(libs), "plugin types, all from", sys.argv[2])
PY
