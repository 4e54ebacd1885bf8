#!/bin/bash
# 2-thread and 2-rank speedup of full ES generations (rollout included) on Lift-Cube's actor:
# es_benchmark's speedup mode at 1 thread, 2 threads, and 2 MPI ranks x 1 thread, each printing
# one line per repetition. The load average is printed before each configuration because the
# figures only mean something next to it.
# usage: benchmarks/es_speedup.sh BUILD_DIR [PAIRS] [GENERATIONS] [REPS]
set -euo pipefail
bench=$1/benchmarks/es_benchmark
pairs=${2:-32}
gens=${3:-3}
reps=${4:-3}
args=(--generations "$gens" --pairs "$pairs" --reps "$reps")
echo "== 1 thread ($(uptime | sed 's/.*load/load/'))"
OMP_NUM_THREADS=1 "$bench" "${args[@]}" --threads 1
echo "== 2 threads ($(uptime | sed 's/.*load/load/'))"
OMP_NUM_THREADS=2 "$bench" "${args[@]}" --threads 2
echo "== 2 MPI ranks x 1 thread ($(uptime | sed 's/.*load/load/'))"
OMP_NUM_THREADS=1 mpirun --oversubscribe --allow-run-as-root -np 2 --bind-to none \
  "$bench" "${args[@]}" --threads 1
