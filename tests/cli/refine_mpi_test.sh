#!/bin/bash
# MPI equality: the refiner over 1 and 2 ranks (and 1 and 2 threads) gives bit-identical
# parameters. Builds a small driver from the ES sources with mpicxx (TDES_WITH_MPI).
# usage: refine_mpi_test.sh BUILD_DIR SOURCE_DIR
set -euo pipefail
build=$1
src=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
command -v mpicxx >/dev/null || { echo "mpicxx not found (install libopenmpi-dev)"; exit 1; }
mpicxx -std=c++20 -O2 -fopenmp -DTDES_WITH_MPI -I"$src/lib" -I"$src/tests" \
  "$src/tests/es/mpi_equality_main.cc" "$src"/lib/tdes/es/{perturbation,noise,estimator,optimizer,communicator,refiner,mpi_communicator}.cc \
  "$src/lib/tdes/core/rng.cc" -o "$work/mpi_equality"
run() { mpirun --oversubscribe --allow-run-as-root -np "$1" "$work/mpi_equality" "$2"; }
run 1 1 > "$work/np1_t1.txt"
run 2 1 > "$work/np2_t1.txt"
run 2 2 > "$work/np2_t2.txt"
run 1 2 > "$work/np1_t2.txt"
lines=$(wc -l < "$work/np1_t1.txt")
[ "$lines" -eq 9001 ] || { echo "expected 9001 lines, got $lines"; exit 1; }
for f in np2_t1 np2_t2 np1_t2; do
  cmp "$work/np1_t1.txt" "$work/$f.txt" || { echo "$f differs from 1 rank, 1 thread"; exit 1; }
done
# the refiner moved: not every parameter is still 0.25
if [ "$(grep -c '^0x1p-2$' "$work/np1_t1.txt")" -eq 9000 ]; then echo "parameters did not move"; exit 1; fi
echo "refine_mpi: 1 and 2 ranks x 1 and 2 threads bit-identical"
