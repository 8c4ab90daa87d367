# Shared by the benchmark scripts (bench/threads/run.sh, bench/batch/run.sh time isf beside Fidget;
# bench/compile_threads/run.sh uses median); sourced, with $fidget (fidget-cli) and $tmp (a scratch folder) set by the callers of fidget_ms.
# median V...: the median of the numbers; secs STATS.json: the render's "seconds" (JIT apart); view
# MODEL: Fidget's view flags for the model (../shared/models/README.md); fidget_ms MODEL THREADS:
# Fidget's mean ms per frame at 800 x 600 (`render3d --mode shaded -e jit -N 5`).
median() { printf '%s\n' "$@" | sort -g | awk '{a[NR]=$1} END {print a[int((NR+1)/2)]}'; }
secs() { python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['seconds'])" "$1"; }
view() {
  case "$(basename "$1")" in
    tanglecube.vm) echo "--scale 0.222 --pitch -25 --yaw 30" ;;
    colonnade.vm) echo "--scale 0.7 --pitch 60 --roll 30" ;;
    *) echo "" ;;
  esac
}
fidget_ms() { # mean ms per frame, from fidget-cli's report
  # shellcheck disable=SC2046
  "$fidget" render3d -i "$1" --width 800 --height 600 --mode shaded -e jit -t "$2" -N 5 --perspective 0.3 $(view "$1") \
    -o "$tmp/f.png" 2>&1 | python3 -c "
import re,sys
t=sys.stdin.read()
m=re.search(r'at ([0-9.]+)\s*(ms|µs|us|s)/frame', t)
if not m: sys.exit('no timing in: ' + t[-300:])
v=float(m.group(1)); u=m.group(2)
print(v/1000 if u in ('µs','us') else v*1000 if u=='s' else v)"
}
