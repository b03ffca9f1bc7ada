#!/usr/bin/env bash
# Installs the Debian packages gaitlab needs (only those missing). Needs root or sudo.
# usage: scripts/setup.sh [--with OPTIONAL[,OPTIONAL...]]
#   libjs-three (three.js) is inlined into the 3-D replay pages; chromium runs the browser test of
#   those pages (headless, offline); pybind11-dev, python3-dev and python3-numpy build the Python
#   module; libopenmpi-dev and openmpi-bin build and test `mpirun -n N gaitlab ...`. None of them is needed to build or to pass the rest of the suite.
#   optional components (built only when found; nothing else needs them):
#     mujoco  libmujoco-dev: `gaitlab bench --compare mujoco` and the MuJoCo cross-check tests
set -euo pipefail

declare -A OPTIONAL=([mujoco]="libmujoco-dev")
extra=()
while [ $# -gt 0 ]; do
  case "$1" in
    --with)
      [ $# -ge 2 ] || { echo "setup: --with needs a name (one of: ${!OPTIONAL[*]})" >&2; exit 2; }
      IFS=, read -ra names <<<"$2"
      for n in "${names[@]}"; do
        [ -n "${OPTIONAL[$n]:-}" ] || { echo "setup: unknown optional component '$n' (one of: ${!OPTIONAL[*]})" >&2; exit 2; }
        extra+=(${OPTIONAL[$n]})
      done
      shift 2 ;;
    *) echo "setup: unknown argument '$1' (usage: scripts/setup.sh [--with ${!OPTIONAL[*]}])" >&2; exit 2 ;;
  esac
done

PACKAGES=(
  build-essential cmake pkg-config
  libsimbody-dev libeigen3-dev libceres-dev liburdfdom-dev liburdfdom-headers-dev
  libtinyxml-dev libconsole-bridge-dev
  nlohmann-json3-dev libcli11-dev libyaml-cpp-dev libpng-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox python3
  libjs-three chromium
  pybind11-dev python3-dev python3-numpy
  libopenmpi-dev openmpi-bin
  clang libclang-rt-dev
  "${extra[@]}"
)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#PACKAGES[@]} packages present"
  exit 0
fi
echo "setup: installing ${missing[*]}"
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
