#!/usr/bin/env bash
# Runs the libFuzzer target for a bounded time over a scratch copy of the committed corpus.
#   run_fuzz.sh FUZZER CORPUS_DIR DICT SECONDS WORK_DIR [UNIT_TIMEOUT_S (10)]
# Exit 0 when no crash, leak, sanitizer report or timeout was found; the failing input is left
# in WORK_DIR/artifacts (add it to tests/fuzz/corpus once fixed).
set -euo pipefail
fuzzer="$1" corpus="$2" dict="$3" seconds="$4" work="$5" unit_timeout="${6:-10}"
[ -x "$fuzzer" ] || { echo "run_fuzz: $fuzzer is not built" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work/corpus" "$work/artifacts"
cp "$corpus"/* "$work/corpus/"
export ASAN_OPTIONS="detect_leaks=1:abort_on_error=0:allocator_may_return_null=1"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
# Third-party allocations that are not leaks of ours (each one explained in the file).
export LSAN_OPTIONS="suppressions=$(cd "$(dirname "$0")" && pwd)/lsan.supp:print_suppressions=0"
# -jobs/-workers stay at 1: the machine has 2 cores and other tests run beside this one.
"$fuzzer" "$work/corpus" -dict="$dict" -max_total_time="$seconds" -timeout="$unit_timeout" -report_slow_units="$unit_timeout" \
  -rss_limit_mb=2048 -max_len=16384 -seed=7 -print_final_stats=1 \
  -artifact_prefix="$work/artifacts/" 2>&1 | tail -n 40
status=${PIPESTATUS[0]}
if [ "$status" -ne 0 ] || [ -n "$(ls -A "$work/artifacts")" ]; then
  echo "run_fuzz: FAILED (exit $status); inputs in $work/artifacts:" >&2
  ls -l "$work/artifacts" >&2
  exit 1
fi
echo "run_fuzz: no finding in ${seconds} s; corpus grew to $(ls "$work/corpus" | wc -l) inputs"
