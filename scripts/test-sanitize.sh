#!/usr/bin/env bash
# Runs the whole test suite in a sanitizer build (make test-sanitize):
#   scripts/test-sanitize.sh BUILD JOBS [CTEST_ARGS...]   (make passes -LE stress-full, as make test does)
# Every sanitizer report is fatal (halt_on_error, abort_on_error: the test fails) and printed with its
# stack.  The sanitizers write to files in BUILD/sanitizer-logs/, not to stderr: tests compare isfc's
# stderr exactly, and ASan's one-time warning when an exception unwinds more than 64 MiB of stack (the
# depth-limit tests do, by design) would otherwise break them.  The reports are printed at the end.
set -uo pipefail
build="$(cd "$1" && pwd)"; jobs="$2"; shift 2
root="$(cd "$(dirname "$0")/.." && pwd)"
logs="$build/sanitizer-logs"
rm -rf "$logs" && mkdir -p "$logs"
common="halt_on_error=1:abort_on_error=1:print_stacktrace=1"
export ASAN_OPTIONS="$common:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1:log_path=$logs/asan"
export UBSAN_OPTIONS="$common:log_path=$logs/ubsan"
export LSAN_OPTIONS="suppressions=$root/tests/lsan.supp:print_suppressions=0"
(cd "$build" && ctest --output-on-failure -j "$jobs" --timeout 1800 "$@")
rc=$?
reports=$(grep -l -E "ERROR: (Address|Leak|UndefinedBehavior)Sanitizer|runtime error:" "$logs"/* 2>/dev/null || true)
for f in $reports; do
  echo "==== sanitizer report $f"
  cat "$f"
done
warnings=$(cat "$logs"/* 2>/dev/null | grep -c "WARNING: ASan is ignoring requested __asan_handle_no_return" || true)
echo "test-sanitize: $(echo $reports | wc -w) sanitizer reports, $warnings processes unwound an exception over more than 64 MiB of stack (ASan's cleanup skipped; see docs/fuzzing.md)"
[ -z "$reports" ] || rc=1
exit $rc
