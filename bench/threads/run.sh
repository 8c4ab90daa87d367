#!/usr/bin/env bash
# isf on 1 and N threads beside Fidget on 1 and N threads, the same models and views, interleaved in one
# run (docs/renderer.md "Threads"; BENCHMARKS.md "Threads").  Usage:
#   bench/threads/run.sh ISFC FIDGET_CLI RUNS N [MODEL...]
# MODEL is a .vm of ../shared/models (or an .isf, without Fidget); the views are those of
# ../shared/models/README.md.  isf: the median of the render's "seconds" (--stats, JIT apart) at
# 800 x 600; Fidget: `render3d --mode shaded -e jit -N 5`, its mean per frame, the median of RUNS.  The
# images of isf on 1 and N threads are compared byte for byte.  FIDGET_CLI may be "-" (none).
set -euo pipefail
isfc=$1 fidget=$2 runs=$3 n=$4
shift 4
models=("$@")
[ ${#models[@]} -gt 0 ] || models=(../shared/models/{sphere,quarter,hi,tanglecube}.vm)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
# shellcheck source=bench/peers.sh
. "$(dirname "${BASH_SOURCE[0]}")/../peers.sh"
printf '| model | isf 1 thread | isf %s threads | speed-up | Fidget 1 thread | Fidget %s threads | isf / Fidget (1) | isf / Fidget (%s) | same image |\n' "$n" "$n" "$n"
printf '|---|---:|---:|---:|---:|---:|---:|---:|---|\n'
for m in "${models[@]}"; do
  a=() b=() f1=() fn=()
  for ((i = 0; i < runs; i++)); do
    "$isfc" render "$m" -o "$tmp/a.pfm" --width 800 --height 600 --stats "$tmp/a.json" --threads 1 -q
    a+=("$(secs "$tmp/a.json")")
    "$isfc" render "$m" -o "$tmp/b.pfm" --width 800 --height 600 --stats "$tmp/b.json" --threads "$n" -q
    b+=("$(secs "$tmp/b.json")")
    if [ "$fidget" != - ] && [ "${m##*.}" = vm ]; then
      f1+=("$(fidget_ms "$m" 1)")
      fn+=("$(fidget_ms "$m" "$n")")
    fi
  done
  same=$(cmp -s "$tmp/a.pfm" "$tmp/b.pfm" && echo yes || echo NO)
  ma=$(median "${a[@]}") mb=$(median "${b[@]}")
  if [ ${#f1[@]} -gt 0 ]; then
    m1=$(median "${f1[@]}") mn=$(median "${fn[@]}")
    python3 -c "
import sys
name,a,b,f1,fn,n,same=sys.argv[1:]
a,b,f1,fn=float(a),float(b),float(f1)/1000,float(fn)/1000
print(f'| {name} | {a:.3f} s | {b:.3f} s | {a/b:.2f}x | {f1*1000:.0f} ms | {fn*1000:.0f} ms | {a/f1:.1f}x | {b/fn:.1f}x | {same} |')" \
      "$(basename "$m")" "$ma" "$mb" "$m1" "$mn" "$n" "$same"
  else
    python3 -c "
import sys
name,a,b,same=sys.argv[1:]
a,b=float(a),float(b)
print(f'| {name} | {a:.3f} s | {b:.3f} s | {a/b:.2f}x | | | | | {same} |')" "$(basename "$m")" "$ma" "$mb" "$same"
  fi
done
