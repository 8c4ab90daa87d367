#!/usr/bin/env bash
# Render time of the same scenes with two builds of isfc, interleaved (BENCHMARKS.md, "Ranges": the
# cost of the hull on scenes without blends).  Usage:
#   bench/ranges/compare_builds.sh OLD_ISFC NEW_ISFC RUNS WIDTH HEIGHT FILE.isf...
# Prints, per file, the median progressive render time (from --stats) of each build, the ratio, and
# each build's rAA evaluations; then the minimum of each build's times and their ratio (on a noisy VM
# the minima drift less).  Renders stop at $TIME_LIMIT seconds (default 120; marked '>').
# $OLD_ARGS and $NEW_ARGS are added to each build's command line (for example NEW_ARGS="--threads 1"
# when only the new build has threads).
set -euo pipefail
old=$1 new=$2 runs=$3 w=$4 h=$5
shift 5
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
stat() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d['seconds'], d['raa_evals'], int(d['done']))" "$1"; }
printf '| scene | old s | new s | new / old | old rAA evals | new rAA evals | old min s | new min s | min / min |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|\n'
for f in "$@"; do
  o=() n=()
  for ((i = 0; i < runs; i++)); do
    "$old" render "$f" -o "$tmp/o.png" --width "$w" --height "$h" --stats "$tmp/o.json" --time-limit "${TIME_LIMIT:-120}" -q ${OLD_ARGS:-}
    read -r os oe od < <(stat "$tmp/o.json"); o+=("$os")
    "$new" render "$f" -o "$tmp/n.png" --width "$w" --height "$h" --stats "$tmp/n.json" --time-limit "${TIME_LIMIT:-120}" -q ${NEW_ARGS:-}
    read -r ns ne nd < <(stat "$tmp/n.json"); n+=("$ns")
  done
  mo=$(printf '%s\n' "${o[@]}" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
  mn=$(printf '%s\n' "${n[@]}" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}')
  lo=$(printf '%s\n' "${o[@]}" | sort -g | head -1) ln=$(printf '%s\n' "${n[@]}" | sort -g | head -1)
  mark_o=$([ "$od" = 1 ] && echo "" || echo ">") mark_n=$([ "$nd" = 1 ] && echo "" || echo ">")
  printf '| %s | %s%.3f | %s%.3f | %.2f | %s | %s | %.3f | %.3f | %.2f |\n' "$(basename "$f" .isf)" "$mark_o" "$mo" \
    "$mark_n" "$mn" "$(python3 -c "print($mn / $mo)")" "$oe" "$ne" "$lo" "$ln" "$(python3 -c "print($ln / $lo)")"
done
