#!/usr/bin/env bash
# Runs each libFuzzer target of tests/fuzz for a bounded time (make fuzz, make fuzz-smoke).
#   scripts/fuzz.sh BUILD_DIR SECONDS [TARGET...]
# First replays every target's regressions and seed corpus (ctest -L fuzz), then fuzzes each target for
# SECONDS, starting from the committed seeds plus what earlier runs found (BUILD_DIR/corpus/<target>,
# kept between runs).  A crash, leak, sanitizer report, JIT/interpreter mismatch or timeout leaves its
# input in BUILD_DIR/artifacts/<target>/ and fails the run; such an input belongs in
# tests/fuzz/regressions/<target>/ once fixed (docs/fuzzing.md).
set -euo pipefail
build="$1"; seconds="$2"; shift 2
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(fuzz_frontend fuzz_diff fuzz_vm)
root="$(cd "$(dirname "$0")/.." && pwd)"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:halt_on_error=1:print_stacktrace=1}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-halt_on_error=1:abort_on_error=1:print_stacktrace=1}"

(cd "$build" && ctest -L fuzz --output-on-failure --timeout 600)

status=0
for t in "${targets[@]}"; do
  work="$build/corpus/$t"; art="$build/artifacts/$t"
  mkdir -p "$work" "$art"
  extra=()
  [ "$t" = fuzz_frontend ] && extra=(-dict="$root/tests/fuzz/isf.dict")
  [ "$t" = fuzz_vm ] && extra=(-dict="$root/tests/fuzz/vm.dict")
  seeds=("$root/tests/fuzz/corpus/$t")
  # the peer models (data beside the project, read-only) seed fuzz_vm when they are there
  [ "$t" = fuzz_vm ] && [ -d "$root/../shared/models" ] && seeds+=("$root/../shared/models")
  echo "fuzz: $t for ${seconds} s (corpus $work, crashes to $art)"
  # -timeout: one input taking longer than 20 s is a hang; -rss_limit_mb: memory stays bounded.
  if ! "$build/fuzz/$t" -max_total_time="$seconds" -timeout=20 -rss_limit_mb=3072 -max_len=8192 \
      -print_final_stats=1 "${extra[@]}" -artifact_prefix="$art/" "$work" "${seeds[@]}" \
      > "$build/$t.log" 2>&1; then
    echo "fuzz: $t FAILED; the tail of $build/$t.log:"
    tail -60 "$build/$t.log"
    status=1
  else
    grep -E "DONE|^stat::(number_of_executed_units|average_exec_per_sec|peak_rss_mb)" "$build/$t.log" | tr '\n' ' '; echo
  fi
done
exit $status
