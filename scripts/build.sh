#!/usr/bin/env bash
# Configures and builds tdes. Usage: scripts/build.sh [build-dir] [extra cmake args...]
# Environment: TDES_WERROR=1 turns warnings into errors, TDES_SANITIZE=1 builds with ASan + UBSan.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build}
shift || true
args=(-DCMAKE_BUILD_TYPE="${CMAKE_BUILD_TYPE:-Release}")
[[ ${TDES_WERROR:-0} == 1 ]] && args+=(-DTDES_WERROR=ON)
[[ ${TDES_SANITIZE:-0} == 1 ]] && args+=(-DTDES_SANITIZE=ON -DCMAKE_BUILD_TYPE=RelWithDebInfo)
cmake -S "$root" -B "$build" "${args[@]}" "$@" >/dev/null
cmake --build "$build" -j"$(nproc)"
