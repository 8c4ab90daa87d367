#!/usr/bin/env bash
# The level of detail (BENCHMARKS.md, "Level of detail"): per scene and size, the exact reference once,
# then the progressive renderer exact and under --lod E for each E: the median time to completion of
# RUNS renders (from --stats), and the error of the image against the exact reference (isfc compare:
# coverage error, depth error, RMSE of the shaded image).
#   bench/lod/run.sh ISFC RUNS WxH[,WxH...] "E1 E2 ..." FILE.isf...
# $ARGS is added to every progressive render (for example ARGS="--threads 1").
set -euo pipefail
isfc=$1 runs=$2 sizes=$3 lods=$4
shift 4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
secs() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['seconds'])" "$1"; }
evals() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d['raa_evals'], d['octaves_evaluated'])" "$1"; }
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
# coverage error (%), mean depth error (pixel footprints), RMSE, from isfc compare
errors() {
  "$isfc" compare "$1" "$2" > "$tmp/cmp.txt"
  python3 - "$tmp/cmp.txt" <<'EOF'
import re, sys
t = open(sys.argv[1]).read()
cov = re.search(r"coverage error\s+([0-9.eE+-]+) %", t)
dep = re.search(r"depth error\s+mean ([0-9.eE+-]+)", t)
rms = re.search(r"RMSE ([0-9.eE+-]+)", t)
print(cov.group(1) if cov else "-", dep.group(1) if dep else "-", rms.group(1) if rms else "-")
EOF
}
printf '| scene | size | lod | seconds (median of %s) | rAA evals | octaves evaluated | coverage error %% | depth error (fp) | RMSE |\n' "$runs"
printf '|---|---|---:|---:|---:|---:|---:|---:|---:|\n'
for f in "$@"; do
  name=$(basename "$f" .isf)
  for size in ${sizes//,/ }; do
    w=${size%x*} h=${size#*x}
    "$isfc" render "$f" -o "$tmp/ref.png" --method reference --width "$w" --height "$h" -q --aov all="$tmp/ref.exr"
    for e in 0 $lods; do
      ts=()
      for ((i = 0; i < runs; i++)); do
        "$isfc" render "$f" -o "$tmp/p.png" --width "$w" --height "$h" -q --lod "$e" --stats "$tmp/p.json" \
          --aov all="$tmp/p.exr" ${ARGS:-}
        ts+=("$(secs "$tmp/p.json")")
      done
      read -r re oe < <(evals "$tmp/p.json")
      read -r ce de rm < <(errors "$tmp/p.exr" "$tmp/ref.exr")
      printf '| %s | %s | %s | %.3f | %s | %s | %s | %s | %s |\n' "$name" "$size" "$e" "$(median "${ts[@]}")" "$re" "$oe" "$ce" "$de" "$rm"
    done
  done
done
