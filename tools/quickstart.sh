#!/usr/bin/env bash
# One-command set-up for a fresh Debian 12 machine (run as root):
#   tools/quickstart.sh demo   installs missing packages, builds, runs paper-2 into runs/paper-2
#   tools/quickstart.sh test   installs missing packages, builds, runs the whole test suite
#                              but the Slurm test (ctest -L slurm, run apart by .ci/run)
# Environment: BUILD_DIR (default build), JOBS (default: all cores).
set -euo pipefail
cd "$(dirname "$0")/.."

BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}

# Debian packages the project builds, tests and renders with (see docs/ and DESIGN).
PACKAGES=(
  cmake g++ ninja-build pkg-config git
  libbox2d-dev libeigen3-dev libyaml-cpp-dev libosmesa6-dev
  libgtest-dev libgmock-dev libbenchmark-dev libhwy-dev
  libstb-dev zlib1g-dev fonts-dejavu-core libboost-dev libcli11-dev nlohmann-json3-dev libssl-dev
  ffmpeg chromium clang libclang-rt-14-dev
  pybind11-dev python3-dev python3-pytest python3-numpy python3-matplotlib python3-jsonschema python3-yaml
  librosbag-dev libsensor-msgs-dev libnav-msgs-dev libtf2-msgs-dev libvisualization-msgs-dev
  python3-rosbag python3-sensor-msgs python3-nav-msgs python3-tf2-msgs python3-visualization-msgs
)

install_packages() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "quickstart: installing ${missing[*]}" >&2
    local sudo=()
    [ "$(id -u)" -eq 0 ] || sudo=(sudo)
    "${sudo[@]}" apt-get update -qq
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

# slurm-wlm: only for the Slurm test (ctest -L slurm, .ci/run's Slurm stage), so best effort: a
# machine where it cannot be installed still builds and tests; that stage then says so.
install_slurm() {
  dpkg-query -W -f='${Status}' slurm-wlm 2>/dev/null | grep -q "install ok installed" && return 0
  echo "quickstart: installing slurm-wlm (for ctest -L slurm)" >&2
  local sudo=()
  [ "$(id -u)" -eq 0 ] || sudo=(sudo)
  { "${sudo[@]}" apt-get update -qq &&
    DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends slurm-wlm; } ||
    echo "quickstart: slurm-wlm could not be installed; the Slurm test (ctest -L slurm) will be skipped" >&2
}

build() {
  cmake -S . -B "$BUILD_DIR" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$BUILD_DIR" -j "$JOBS"
}

case "${1:-}" in
  demo)
    install_packages
    build
    "$BUILD_DIR/bin/shapetrack" run scenarios/paper-2.yaml --out runs/paper-2
    echo "quickstart: results in runs/paper-2 (open runs/paper-2/report.html)"
    ;;
  test)
    install_packages
    install_slurm
    build
    # The Slurm test starts daemons and runs alone: ctest -L slurm (.ci/run's own stage); the
    # soak test (ctest -L soak, minutes of kills and resumes) is run by hand (docs/reliability.md).
    ctest --test-dir "$BUILD_DIR" --output-on-failure -j "$JOBS" --timeout 900 -LE 'slurm|soak'
    ;;
  *)
    echo "usage: tools/quickstart.sh demo|test" >&2
    exit 2
    ;;
esac
