#!/usr/bin/env bash
# Installs what is missing (Debian 12 packages), configures and builds pneushield in ./build.
# Usage: bash .ci/setup.sh [--target NAME]... [extra cmake -D options]
#   --target NAME  build only that target (e.g. pneushield: the CLI without the test suite); default: all
set -euo pipefail
cd "$(dirname "$0")/.."
targets=()
cmake_options=()
while [ $# -gt 0 ]; do
  case "$1" in
    --target) [ $# -ge 2 ] || { echo "setup.sh: --target needs a name" >&2; exit 1; }; targets+=(--target "$2"); shift 2 ;;
    *) cmake_options+=("$1"); shift ;;
  esac
done

packages=(build-essential cmake git pkg-config
          libceres-dev libnlopt-cxx-dev libeigen3-dev libsundials-dev nlohmann-json3-dev
          libgtest-dev libgmock-dev libcli11-dev libbenchmark-dev gnuplot-nox libgsl-dev
          libzip-dev libxml2-dev libsuitesparse-dev)
# The test suite renders report.html in headless Chromium; the tool itself does not need it.
for option in ${cmake_options[@]+"${cmake_options[@]}"}; do
  [ "$option" = "-DPNEUSHIELD_BUILD_TESTS=ON" ] && packages+=(chromium)
done
missing=()
for package in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$package" 2>/dev/null | grep -q "install ok installed" || missing+=("$package")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "pneushield: installing ${missing[*]}"
  sudo_cmd=()
  [ "$(id -u)" -ne 0 ] && sudo_cmd=(sudo)
  "${sudo_cmd[@]}" apt-get update
  DEBIAN_FRONTEND=noninteractive "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
fi

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${cmake_options[@]+"${cmake_options[@]}"}
cmake --build build -j"$(nproc)" ${targets[@]+"${targets[@]}"}
