#!/usr/bin/env bash
# Render time of the same scenes with and without the per-cell pruning of min/max/select
# (specialisations), interleaved (pruned, unpruned, pruned, ...).  Usage:
#   bench/pruning/run.sh ISFC RUNS WIDTH HEIGHT FILE.isf...
# Prints, per file, the median progressive render time (from --stats) with pruning and with
# --no-prune, the ratio, and from the last run of each: the rAA evaluations (pruned run), the mean
# graph nodes computed per rAA evaluation (live_nodes / raa_evals) of each, and the pruned run's
# specialisations, their memory and the compile time.  Renders stop at $TIME_LIMIT seconds
# (default 300; marked '>').  The scenes: bench/pruning/make_unions.py.
set -euo pipefail
isfc=$1 runs=$2 w=$3 h=$4
shift 4
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
stat() { python3 -c "import json,sys; d=json.load(open(sys.argv[1])); print(d['seconds'], int(d['done']))" "$1"; }
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
render() { "$isfc" render "$1" -o "$tmp/$2.png" --width "$w" --height "$h" --stats "$tmp/$2.json" \
  --time-limit "${TIME_LIMIT:-300}" -q "${@:3}"; }
printf '| scene | graph nodes | pruned s | unpruned s | unpruned / pruned | rAA evals | mean live nodes pruned | mean live nodes unpruned | specs | spec MiB | compile ms |\n'
printf '|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n'
for f in "$@"; do
  p=() u=()
  for ((i = 0; i < runs; i++)); do
    render "$f" p
    read -r ps pd < <(stat "$tmp/p.json"); p+=("$ps")
    render "$f" u --no-prune
    read -r us ud < <(stat "$tmp/u.json"); u+=("$us")
  done
  mp=$(median "${p[@]}") mu=$(median "${u[@]}")
  mark_p=$([ "$pd" = 1 ] && echo "" || echo ">") mark_u=$([ "$ud" = 1 ] && echo "" || echo ">")
  python3 - "$(basename "$f" .isf)" "$mark_p" "$mp" "$mark_u" "$mu" "$tmp/p.json" "$tmp/u.json" <<'PY'
import json, sys
name, mark_p, mp, mark_u, mu = sys.argv[1], sys.argv[2], float(sys.argv[3]), sys.argv[4], float(sys.argv[5])
p, u = (json.load(open(a)) for a in sys.argv[6:8])
mean = lambda d: d['live_nodes'] / d['raa_evals'] if d['raa_evals'] else 0.0
print('| %s | %d | %s%.3f | %s%.3f | %.2f | %d | %.1f | %.1f | %d | %.2f | %.0f |' % (
    name, p['graph_nodes'], mark_p, mp, mark_u, mu, mu / mp if mp > 0 else float('nan'), p['raa_evals'],
    mean(p), mean(u), p['specs'], p['spec_bytes'] / 2**20, p['compile_ms']))
PY
done
