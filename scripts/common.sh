# Shared by scripts/demo and scripts/test: install what is missing from
# Debian's packages, then configure and build. Sourced, not run.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
BUILD_DIR="${GIBBSFLOCK_BUILD_DIR:-$ROOT/build}"
JOBS="${GIBBSFLOCK_JOBS:-2}"

PACKAGES=(
  build-essential cmake pkg-config binutils
  libeigen3-dev libyaml-cpp-dev libfcl-dev libccd-dev liboctomap-dev
  libgtest-dev libgmock-dev libbenchmark-dev valgrind
  libcli11-dev nlohmann-json3-dev
  libnlopt-dev libnlopt-cxx-dev libceres-dev
  libompl-dev libboost-serialization-dev libboost-filesystem-dev libboost-system-dev libode-dev
  cyclonedds-dev cyclonedds-tools
  python3 python3-matplotlib python3-numpy
)
# The Python module (python/, docs/python.md): installed when it can be; without them the module
# and its tests are switched off and everything else builds and tests.
OPTIONAL_PACKAGES=(pybind11-dev python3-dev python3-pytest)

missing_of() {
  local p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || echo "$p"
  done
}

ensure_packages() {
  local missing optional sudo=""
  mapfile -t missing < <(missing_of "${PACKAGES[@]}")
  mapfile -t optional < <(missing_of "${OPTIONAL_PACKAGES[@]}")
  if [ ${#missing[@]} -eq 0 ] && [ ${#optional[@]} -eq 0 ]; then return 0; fi
  if [ "$(id -u)" -ne 0 ]; then sudo="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq || [ ${#missing[@]} -eq 0 ]
  if [ ${#missing[@]} -gt 0 ]; then
    echo "installing from Debian's packages: ${missing[*]}"
    $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
  if [ ${#optional[@]} -gt 0 ]; then
    echo "installing the Python module's packages: ${optional[*]}"
    $sudo apt-get install -y -qq --no-install-recommends "${optional[@]}" ||
      echo "note: could not install ${optional[*]}: the Python module (python/) and its tests are switched off;" \
        "everything else builds and tests"
  fi
}

# configure once with the same options for demo and test (so the two never
# flip each other's cache), then build the given targets (default: all).
build_tree() {
  cmake -S "$ROOT" -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DGIBBSFLOCK_BUILD_TESTS=ON -DGIBBSFLOCK_BUILD_BENCH=ON -DGIBBSFLOCK_DDS=ON >/dev/null
  if [ $# -gt 0 ]; then
    for t in "$@"; do cmake --build "$BUILD_DIR" -j"$JOBS" --target "$t"; done
  else
    cmake --build "$BUILD_DIR" -j"$JOBS"
  fi
}
