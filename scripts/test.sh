#!/usr/bin/env bash
# The whole test suite from a fresh clone: installs the Debian packages, builds with warnings as
# errors, runs the default ctest label. Usage: scripts/test.sh [--sanitize] [ctest args...]
#   --sanitize   build in build-asan with AddressSanitizer + UndefinedBehaviorSanitizer
# Longer learning checks are outside the default label: ctest --test-dir build -L long
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=$root/build
cmake_args=()
if [[ ${1:-} == --sanitize ]]; then
  shift
  export TDES_SANITIZE=1
  build=$root/build-asan
  cmake_args+=(-DTDES_BUILD_BENCHMARKS=OFF)  # timings under ASan mean nothing
  # leaks from MuJoCo's global allocations at exit are not ours; every other report fails the run;
  # an allocation beyond a memory limit returns null as it does without ASan, so the tests of the
  # out-of-memory paths run here too
  export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=0:abort_on_error=1:allocator_may_return_null=1}
  export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
fi
"$root/scripts/install-deps.sh"
TDES_WERROR=1 "$root/scripts/build.sh" "$build" "${cmake_args[@]}"
ctest --test-dir "$build" -L unit --output-on-failure -j"$(nproc)" "$@"
