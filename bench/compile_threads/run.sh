#!/usr/bin/env bash
# The kernels' compile, a module per kernel side by side on every core (compiler/jit.cpp), against
# another build of isfc (BENCHMARKS.md, "Compiling the kernels on every core").  Usage:
#   bench/compile_threads/run.sh OLD_ISFC NEW_ISFC RUNS FILE...
# Per file (.isf or .vm): the median wall time of RUNS runs of `isfc check FILE` (the whole command:
# front end, JIT compile of every kernel) for OLD, for NEW on one thread (--threads 1) and for NEW on
# every core, the runs taking turns.
set -euo pipefail
old=$1 new=$2 runs=$3
shift 3
wall() { python3 -c "
import subprocess, sys, time
t = time.perf_counter()
subprocess.run(sys.argv[1:], check=True, stdout=subprocess.DEVNULL)
print(time.perf_counter() - t)" "$@"; }
# shellcheck source=bench/peers.sh
. "$(dirname "${BASH_SOURCE[0]}")/../peers.sh" # (median)
printf '| file | old s | new, 1 thread s | new, every core s | new 1 thread / old | new every core / old |\n'
printf '|---|---:|---:|---:|---:|---:|\n'
for f in "$@"; do
  a=() b=() c=()
  for ((i = 0; i < runs; i++)); do
    a+=("$(wall "$old" check "$f")")
    b+=("$(wall "$new" check "$f" --threads 1)")
    c+=("$(wall "$new" check "$f")")
  done
  python3 -c "
import sys
n, a, b, c = sys.argv[1], *map(float, sys.argv[2:])
print(f'| {n} | {a:.3f} | {b:.3f} | {c:.3f} | {b/a:.2f} | {c/a:.2f} |')" "$(basename "$f")" \
    "$(median "${a[@]}")" "$(median "${b[@]}")" "$(median "${c[@]}")"
done
