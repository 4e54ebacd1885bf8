#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (TDES_FUZZ=ON, ASan + UBSan) and runs each for a fixed
# time, seeded with the repository's configs, a smoke-run checkpoint and the results CSVs
# (tests/data/stats/, docs/results/) plus the inputs kept in tests/data/fuzz/<target>/ (every crash
# ever found). Exit 0 when no target crashed, leaked, hung (10 s on one input) or made a sanitizer
# report.
# usage: scripts/fuzz.sh [build-dir] [seconds-per-target]
# A crash leaves its input in <build-dir>/fuzz-findings/<target>/ ; fix it, then add the input to
# tests/data/fuzz/<target>/ (tests/fuzz/fuzz_regression_test.cc replays them in the unit suite).
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$root/build-fuzz}
seconds=${2:-60}
"$root/scripts/install-deps.sh"
CXX=clang++ CC=clang cmake -S "$root" -B "$build" -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTDES_FUZZ=ON \
  -DTDES_BUILD_TESTS=OFF -DTDES_BUILD_BENCHMARKS=OFF -DTDES_WITH_MPI=OFF -DTDES_NATIVE=OFF > /dev/null
cmake --build "$build" -j"$(nproc)" --target config_fuzz checkpoint_fuzz results_csv_fuzz tdes-train

corpus=$build/fuzz-corpus
rm -rf "$corpus"
mkdir -p "$corpus"/{config_fuzz,checkpoint_fuzz,results_csv_fuzz}
cp "$root"/configs/*.yaml "$corpus/config_fuzz/"
for f in "$root"/configs/smoke/*.yaml; do cp "$f" "$corpus/config_fuzz/smoke_$(basename "$f")"; done
printf 'task: reach\n\0ppo.init_std=[1, 0.5, 1]\nseed=18446744073709551615\nes.sigma=0.1\n' > "$corpus/config_fuzz/with_sets"
cp "$root"/tests/data/stats/*.csv "$corpus/results_csv_fuzz/"
for f in "$root"/docs/results/*/results*.csv; do
  cp "$f" "$corpus/results_csv_fuzz/$(basename "$(dirname "$f")")_$(basename "$f")"
done
ASAN_OPTIONS=detect_leaks=0 "$build/tdes-train" --config "$root/configs/smoke/reach.yaml" \
  --set budget.total_env_steps=400 --set budget.handoff.enabled=false \
  --out "$build/fuzz-seed-run" --force --log-level warn > /dev/null
cp "$build/fuzz-seed-run/checkpoints/final.ckpt" "$corpus/checkpoint_fuzz/"
for t in config_fuzz checkpoint_fuzz results_csv_fuzz; do
  [ -d "$root/tests/data/fuzz/$t" ] && cp "$root/tests/data/fuzz/$t"/* "$corpus/$t/"
done

status=0
for t in config_fuzz checkpoint_fuzz results_csv_fuzz; do
  findings=$build/fuzz-findings/$t
  mkdir -p "$findings"
  echo "== $t: ${seconds} s"
  if ! ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1 \
      "$build/tests/fuzz/$t" -max_total_time="$seconds" -timeout=10 \
      -rss_limit_mb=4096 -max_len=65536 -artifact_prefix="$findings/" "$corpus/$t" > "$build/$t.log" 2>&1; then
    echo "FAIL: $t crashed; input and log: $findings/, $build/$t.log"
    tail -30 "$build/$t.log" | cut -c1-300
    status=1
  fi
  grep -aE "^#[0-9]+[[:space:]]+DONE" "$build/$t.log" || tail -2 "$build/$t.log" | cut -c1-300
done
exit $status
