#!/usr/bin/env bash
# Installs strux's dependencies (Debian 12 packages only) and builds it in Release into build/.
#   scripts/setup.sh            core, CLI, ONNX backend, simulator and tests
#   scripts/setup.sh --bench    also the Open3D / PCL / OpenCV-contrib peers and strux-bench
set -euo pipefail
cd "$(dirname "$0")/.."
bench=OFF
for arg in "$@"; do
  case "$arg" in
    --bench) bench=ON ;;
    *) echo "setup.sh: unknown option '$arg'" >&2; exit 2 ;;
  esac
done
pkgs=(build-essential cmake pkg-config libeigen3-dev libopencv-dev libyaml-cpp-dev
      nlohmann-json3-dev libcli11-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev
      python3-onnx python3-numpy libjs-three chromium libceres-dev
      pybind11-dev python3-pybind11 python3-pytest python3-matplotlib python3-distributed
      clang-14 libclang-rt-14-dev)
[ "$bench" = ON ] && pkgs+=(libpcl-dev libopen3d-dev libopencv-contrib-dev)
SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO=sudo
missing=()
for p in "${pkgs[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
if [ ${#missing[@]} -gt 0 ]; then
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSTRUX_BUILD_BENCH="$bench"
cmake --build build -j"$(nproc)"
echo "strux built: build/bin/strux"
