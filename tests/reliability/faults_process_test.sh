#!/usr/bin/env bash
# Process faults on loopback, with recovery times measured:
#   kill:   while 4 clients ask for plans every 200 ms, the server is SIGKILLed and started
#           again 2 s later; every request must still be answered ok (same-id retries), and
#           the time from the restart to the first answer is the recovery time;
#   worker: a solver worker is SIGKILLed in the middle of a slow solve; that request must be
#           answered ok (the pool retries it on a fresh worker), the pool must be back to its
#           size with a new process, and the next request must be answered ok.
# Every process started here is stopped by pid in the trap. Writes faults_process.json.
#   faults_process_test.sh --server BIN --probe BIN --config XML --domain N --log-dir DIR
set -euo pipefail

while [ $# -gt 0 ]; do
  case "$1" in
    --server) server=$2 ;; --probe) probe=$2 ;; --config) config=$2 ;; --domain) domain=$2 ;;
    --log-dir) log_dir=$2 ;;
    *) echo "faults_process_test: unknown argument $1" >&2; exit 2 ;;
  esac
  shift 2
done
mkdir -p "$log_dir"
rm -f "$log_dir"/*.log "$log_dir"/*.jsonl
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/support/lib.sh"
tlqr_stop_on_exit

start_server() {  # start_server LOG [flags] -> server_pid
  local log=$1; shift
  "$server" --domain "$domain" --dds-config "$config" --log-level info "$@" >>"$log" 2>&1 &
  server_pid=$!
  pids+=("$server_pid")
}
wait_ready() {  # a plan answered within 30 s
  local t0=$SECONDS
  until "$probe" request --dds-config "$config" --domain "$domain" --client-id ready --timeout-ms 5000 \
      2>/dev/null | grep -q '"status": "ok"'; do
    [ $((SECONDS - t0)) -lt 30 ] || return 1
    sleep 0.2
  done
}

# --- kill: SIGKILL and restart while clients wait -------------------------------------------
start_server "$log_dir/kill-server.log" --workers 2
check "server answers" wait_ready
clients=()
for i in 1 2 3 4; do
  "$probe" periodic --seconds 12 --period-ms 200 --timeout-ms 40000 --retries 39 \
    --dds-config "$config" --domain "$domain" --client-id "kill-$i" >"$log_dir/kill-client$i.jsonl" \
    2>"$log_dir/kill-client$i.err" &
  clients+=("$!")
  pids+=("$!")
done
# The kill comes once every client has had an answer (mid-run, on an event, not after a
# guessed time); the bound scales with TLQR_TEST_TIME_SCALE.
t0=$SECONDS
until [ "$(for i in 1 2 3 4; do [ -s "$log_dir/kill-client$i.jsonl" ] && echo x; done | wc -l)" = 4 ]; do
  [ $((SECONDS - t0)) -lt $((30 * ${TLQR_TEST_TIME_SCALE:-1})) ] || { echo "FAIL - the clients got no first answer"; exit 1; }
  sleep 0.1
done
old_workers=$(pgrep -P "$server_pid" | tr '\n' ' ')
kill_ms=$(now_ms)
kill -KILL "$server_pid"
wait "$server_pid" 2>/dev/null || true
sleep 2
survivors=""
for w in $old_workers; do  # a zombie (state Z) waiting for its reaper is dead too
  st=$(awk '{print $3}' "/proc/$w/stat" 2>/dev/null || echo gone)
  [ "$st" = gone ] || [ "$st" = Z ] || survivors="$survivors $w"
done
restart_ms=$(now_ms)
start_server "$log_dir/kill-server.log" --workers 2
rcs=0
for c in "${clients[@]}"; do wait "$c" || rcs=$((rcs + 1)); done
check "all kill-test clients ran to the end" test "$rcs" -eq 0
check "the killed server had workers ($old_workers) and none survived it" \
  test -n "$old_workers" -a -z "$survivors"

# --- worker: SIGKILL a solver worker mid-solve ---------------------------------------------
kill -TERM "$server_pid"; wait "$server_pid" 2>/dev/null || true
start_server "$log_dir/worker-server.log" --workers 2
check "server answers (worker test)" wait_ready
workers_before=$(pgrep -P "$server_pid" | sort | tr '\n' ' ')
slow=$log_dir/slow-request.json
# Many deterministic starts on Ipopt: a solve of several seconds.
cat >"$slow" <<'EOF'
{"model": "car", "start": [-1.5, 0.5, 0.0], "goal": [-0.5, 1.0, 0.0], "horizon": 120, "dt": 0.12,
 "obstacles": [{"center": [-1.0, 0.75], "radius": 0.1}, {"center": [-0.8, 0.9], "radius": 0.05}],
 "solver": "ipopt", "starts": 4, "deadline_ms": 30000}
EOF
"$probe" request --request "$slow" --dds-config "$config" --domain "$domain" --client-id slow \
  --timeout-ms 90000 >"$log_dir/worker-slow.jsonl" 2>"$log_dir/worker-slow.err" &
slow_pid=$!
pids+=("$slow_pid")
# The busy worker: the child whose CPU time grows most over 0.5 s (an idle worker's does not
# grow at all; on a loaded machine the solving one may get well under a full core).
busy=""
for _ in $(seq 1 20); do
  declare -A t1=()
  for w in $(pgrep -P "$server_pid"); do t1[$w]=$(awk '{print $14 + $15}' "/proc/$w/stat" 2>/dev/null || echo 0); done
  sleep 0.5
  best=0
  for w in "${!t1[@]}"; do
    t2=$(awk '{print $14 + $15}' "/proc/$w/stat" 2>/dev/null || echo 0)
    if [ $((t2 - t1[$w])) -ge 3 ] && [ $((t2 - t1[$w])) -gt "$best" ]; then best=$((t2 - t1[$w])); busy=$w; fi
  done
  unset t1
  [ -z "$busy" ] || break
done
check "found the worker that is solving" test -n "$busy"
worker_kill_ms=$(now_ms)
[ -z "$busy" ] || kill -KILL "$busy"
restored_ms=""
for _ in $(seq 1 100); do
  now=$(pgrep -P "$server_pid" | sort | tr '\n' ' ')
  if [ "$(echo "$now" | wc -w)" -eq 2 ] && ! echo " $now" | grep -q " $busy "; then restored_ms=$(now_ms); break; fi
  sleep 0.05
done
check "the pool is back to 2 workers, the killed one replaced" test -n "$busy" -a -n "$restored_ms"
wait "$slow_pid" || true
slow_reply_ms=$(now_ms)
check "the request whose worker was killed is answered ok" grep -q '"status": "ok"' "$log_dir/worker-slow.jsonl"
"$probe" request --dds-config "$config" --domain "$domain" --client-id after --timeout-ms 20000 \
  >"$log_dir/worker-after.jsonl" 2>/dev/null || true
check "the next request is answered ok and correct" grep -q '"status": "ok", "correct": true' "$log_dir/worker-after.jsonl"
check "the server is still the same process" kill -0 "$server_pid"

python3 - "$log_dir" "$kill_ms" "$restart_ms" "$worker_kill_ms" "${restored_ms:-0}" "$slow_reply_ms" \
  "$workers_before" <<'EOF' || failures=$((failures + 1))
import glob, json, os, sys
d, kill_ms, restart_ms, wkill_ms, restored_ms, slow_reply_ms = sys.argv[1], *map(int, sys.argv[2:7])
rows = []
for f in sorted(glob.glob(os.path.join(d, "kill-client*.jsonl"))):
    rows += [json.loads(l) for l in open(f) if l.startswith("{") and '"periodic"' in l]
bad = [r for r in rows if r["status"] != "ok" or not r["correct"]]
after = [r["reply_ms"] for r in rows if r["reply_ms"] > restart_ms]
spanning = [r for r in rows if r["sent_ms"] < restart_ms and r["reply_ms"] > kill_ms]
slow = [json.loads(l) for l in open(os.path.join(d, "worker-slow.jsonl")) if l.startswith("{")]
out = {
    "kill_requests": len(rows), "kill_not_ok": len(bad),
    "kill_waiting_through_outage": len(spanning),
    "kill_down_ms": restart_ms - kill_ms,
    "kill_recovery_ms_after_restart": (min(after) - restart_ms) if after else None,
    "kill_worst_request_ms": max((r["reply_ms"] - r["sent_ms"]) for r in rows) if rows else None,
    "worker_pool_restored_ms": (restored_ms - wkill_ms) if restored_ms else None,
    "worker_killed_request_total_ms": slow[-1].get("ms") if slow else None,
    "worker_answer_after_kill_ms": slow_reply_ms - wkill_ms,
}
json.dump(out, open(os.path.join(d, "faults_process.json"), "w"))
print("faults (process):", json.dumps(out))
assert rows and not bad, f"{len(bad)} of {len(rows)} requests not ok: {bad[:3]}"
assert spanning, "no request was waiting while the server was down"
assert after, "nothing answered after the restart"
EOF
echo "faults_process_test: $failures failure(s)"
[ "$failures" -eq 0 ]
