#!/usr/bin/env bash
# Runs a command N times and counts the runs that fail: for flaky tests, out of CI.
#   tools/loop.sh N OUT_DIR COMMAND [ARG...]
# Each run's output (stdout and stderr) goes to OUT_DIR/run-<i>.log; the logs of runs that
# passed are deleted. Prints one line per failed run and "failed F of N" at the end; exits 1
# when any run failed. Examples (docs/development.md, "Tests"):
#   tools/loop.sh 100 /tmp/bl ctest --test-dir build -R '^reliability.burst_loss$' --output-on-failure
#   tools/loop.sh 100 /tmp/so ctest --test-dir build -R 'ScaleOut.EachRequestIsAnsweredOnceByItsOwner'
set -uo pipefail
[ $# -ge 3 ] || { echo "usage: $0 N OUT_DIR COMMAND [ARG...]" >&2; exit 2; }
n=$1 out=$2
shift 2
case "$n" in '' | *[!0-9]*) echo "loop: N must be a count, got '$n'" >&2; exit 2 ;; esac
mkdir -p "$out"
failed=0
for i in $(seq 1 "$n"); do
  start=$(date +%s)
  if "$@" >"$out/run-$i.log" 2>&1; then
    rm -f "$out/run-$i.log"
  else
    failed=$((failed + 1))
    echo "run $i of $n failed after $(($(date +%s) - start)) s: $out/run-$i.log"
  fi
done
echo "failed $failed of $n"
[ "$failed" = 0 ]
