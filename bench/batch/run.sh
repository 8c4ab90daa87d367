#!/usr/bin/env bash
# isf with and without batches beside Fidget, the same models and views, interleaved in one run
# (docs/renderer.md "Batches"; BENCHMARKS.md "Batched kernels in the renderer").  Usage:
#   bench/batch/run.sh ISFC FIDGET_CLI RUNS N [MODEL...]
# Per model: isf on 1 thread one cell a kernel call (--no-batch), on 1 thread batched, on N threads
# batched (the median of the render's "seconds", --stats, JIT apart, at 800 x 600), and Fidget
# `render3d --mode shaded -e jit -N 5` on 1 and N threads (its mean per frame, the median of RUNS).
# The batched and unbatched images are compared byte for byte.  FIDGET_CLI may be "-" (none).
# METHOD=raycast or METHOD=reference times that method instead of the progressive renderer.
set -euo pipefail
isfc=$1 fidget=$2 runs=$3 n=$4
shift 4
models=("$@")
[ ${#models[@]} -gt 0 ] || models=(../shared/models/{sphere,quarter,hi,tanglecube,colonnade}.vm)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=bench/peers.sh
. "$(dirname "${BASH_SOURCE[0]}")/../peers.sh"
printf '| model | isf 1 thread, a cell a call | isf 1 thread, batched | speed-up | isf %s threads, batched | Fidget 1 thread | Fidget %s threads | isf / Fidget (1) | isf / Fidget (%s) | same image |\n' "$n" "$n" "$n"
printf '|---|---:|---:|---:|---:|---:|---:|---:|---:|---|\n'
for m in "${models[@]}"; do
  a=() b=() c=() f1=() fn=()
  for ((i = 0; i < runs; i++)); do
    "$isfc" render "$m" -o "$tmp/a.pfm" --width 800 --height 600 --stats "$tmp/a.json" --threads 1 --no-batch -q --method "${METHOD:-progressive}"
    a+=("$(secs "$tmp/a.json")")
    "$isfc" render "$m" -o "$tmp/b.pfm" --width 800 --height 600 --stats "$tmp/b.json" --threads 1 -q --method "${METHOD:-progressive}"
    b+=("$(secs "$tmp/b.json")")
    "$isfc" render "$m" -o "$tmp/c.pfm" --width 800 --height 600 --stats "$tmp/c.json" --threads "$n" -q --method "${METHOD:-progressive}"
    c+=("$(secs "$tmp/c.json")")
    if [ "$fidget" != - ] && [ "${m##*.}" = vm ]; then
      f1+=("$(fidget_ms "$m" 1)")
      fn+=("$(fidget_ms "$m" "$n")")
    fi
  done
  same=$(cmp -s "$tmp/a.pfm" "$tmp/b.pfm" && cmp -s "$tmp/a.pfm" "$tmp/c.pfm" && echo yes || echo NO)
  ma=$(median "${a[@]}") mb=$(median "${b[@]}") mc=$(median "${c[@]}")
  m1=- mn=-
  if [ ${#f1[@]} -gt 0 ]; then m1=$(median "${f1[@]}") mn=$(median "${fn[@]}"); fi
  python3 -c "
import sys
name,a,b,c,f1,fn,same=sys.argv[1:]
a,b,c=float(a),float(b),float(c)
if f1 == '-':
    print(f'| {name} | {a:.3f} s | {b:.3f} s | {a/b:.2f}x | {c:.3f} s | | | | | {same} |')
else:
    f1,fn=float(f1)/1000,float(fn)/1000
    print(f'| {name} | {a:.3f} s | {b:.3f} s | {a/b:.2f}x | {c:.3f} s | {f1*1000:.0f} ms | {fn*1000:.0f} ms | {b/f1:.1f}x | {c/fn:.1f}x | {same} |')" \
    "$(basename "$m")" "$ma" "$mb" "$mc" "$m1" "$mn" "$same"
done
