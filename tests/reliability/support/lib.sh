# Shell scaffolding shared by the reliability test scripts. Source it, then:
#   pids+=("$pid")           for every process the script starts; on exit each gets SIGTERM,
#                            STOP_WAIT_S seconds (default 5) to end, then SIGKILL;
#   on_exit 'command'        more clean-up run after the processes are gone;
#   tlqr_stop_on_exit        installs the trap (scripts with their own trap, e.g. netns.sh's,
#                            use only check / now_ms);
#   check WHAT COMMAND...    runs COMMAND, prints ok/FAIL, counts failures in $failures.
# shellcheck shell=bash
pids=()
exit_hooks=()
failures=0
STOP_WAIT_S=${STOP_WAIT_S:-5}

on_exit() { exit_hooks+=("$1"); }

tlqr_stop_all() {
  local p h
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do
    for _ in $(seq 1 $((STOP_WAIT_S * 10))); do kill -0 "$p" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$p" 2>/dev/null || true
    wait "$p" 2>/dev/null || true
  done
  for h in "${exit_hooks[@]}"; do eval "$h"; done
}

tlqr_stop_on_exit() {
  trap tlqr_stop_all EXIT
  trap 'exit 130' INT
  trap 'exit 143' TERM
}

check() {
  local what=$1; shift
  if "$@"; then echo "ok   - $what"; else echo "FAIL - $what"; failures=$((failures + 1)); fi
}

now_ms() { date +%s%3N; }
