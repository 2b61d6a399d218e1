#!/usr/bin/env bash
# Overload, on loopback, one tlqr_server (2 workers, queue 64):
#   capacity: 8 closed-loop clients for CAP_S s -> what the server sustains (ok/s), p50/p99;
#   soak:     24 or more open-loop clients offering ~OVERLOAD x capacity for SOAK_S s;
#             no reply may be lost (busy and timeout are answers; like the client library, a
#             request without a reply after 5 s is resent under its id, and the resends are
#             counted: each one is a reply that did not arrive the first time), `busy` must show up (the
#             load really was above capacity), the server's memory must stay bounded (no
#             growth between the first and the second half of the soak);
#   after:    closed-loop clients again: every answer ok, latency back to normal.
# The server is stopped by pid in the trap. Writes load.json into the log dir.
#   load_test.sh --server BIN --load-gen BIN --config XML --domain N --log-dir DIR --request REQ
# REQ: tests/reliability/soak-request.json (K = 40, 32 starts: about 13 ms of solving, so
# that 2 workers saturate near 150 plans/s on a 2-core machine, a rate the load generator
# exceeds threefold without taking the cores from the server; with the 4-start request the
# capacity was 860 plans/s, and 2,000/s offered by 103 clients starved the server on 2 cores:
# its memory grew and the latency did not come back).
# Env: TLQR_SOAK_S (default 150), TLQR_CAP_S (10), TLQR_OVERLOAD (3).
set -euo pipefail
while [ $# -gt 0 ]; do
  case "$1" in
    --server) server=$2 ;; --load-gen) load_gen=$2 ;; --config) config=$2 ;; --domain) domain=$2 ;;
    --log-dir) log_dir=$2 ;; --request) request=$2 ;;
    *) echo "load_test: unknown argument $1" >&2; exit 2 ;;
  esac
  shift 2
done
soak_s=${TLQR_SOAK_S:-150}
cap_s=${TLQR_CAP_S:-10}
overload=${TLQR_OVERLOAD:-3}
soak_clients=24
mkdir -p "$log_dir"
STOP_WAIT_S=10
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/support/lib.sh"
tlqr_stop_on_exit

"$server" --domain "$domain" --dds-config "$config" --workers 2 --queue-capacity 64 --log-level warn \
  >"$log_dir/server.log" 2>&1 &
server_pid=$!
pids+=("$server_pid")
lg() { "$load_gen" --domain "$domain" --dds-config "$config" --server-pid "$server_pid" --request "$request" "$@"; }

# Capacity (closed loop).
lg --clients 8 --rate 0 --duration-s "$cap_s" --json "$log_dir/capacity.json" >/dev/null 2>"$log_dir/capacity.err"
cap=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["ok_per_s"])' "$log_dir/capacity.json")
# Offered load: OVERLOAD x capacity, at most 25 requests/s per client (the client library
# keeps 4096 replies per client: a soak must stay below that per client). A faster machine
# gets more clients, so that the soak is above capacity wherever it runs.
read -r soak_clients rate < <(python3 -c "
import math
offered = $overload * $cap
clients = max($soak_clients, math.ceil(offered / 25.0))
print(clients, max(1.0, min(25.0, math.ceil(offered / clients))))")
echo "load_test: capacity $cap plans/s; soak $soak_clients clients x $rate/s for $soak_s s"

# Soak (open loop), with the server's memory sampled every second.
(
  while kill -0 "$server_pid" 2>/dev/null; do
    kb=0
    for p in $server_pid $(pgrep -P "$server_pid"); do
      kb=$((kb + $(awk '/^VmRSS:/ {print $2}' "/proc/$p/status" 2>/dev/null || echo 0)))
    done
    echo "$(date +%s) $kb"
    sleep 1
  done
) >"$log_dir/rss.txt" &
sampler=$!
pids+=("$sampler")
soak_rc=0
lg --clients "$soak_clients" --rate "$rate" --duration-s "$soak_s" --timeout-ms 60000 --resend-ms 5000 \
  --json "$log_dir/soak.json" >/dev/null 2>"$log_dir/soak.err" || soak_rc=$?
kill "$sampler" 2>/dev/null || true

# After: normal service.
after_rc=0
lg --clients 4 --rate 0 --duration-s 5 --json "$log_dir/after.json" >/dev/null 2>"$log_dir/after.err" || after_rc=$?
kill -0 "$server_pid" || { echo "FAIL: the server died"; exit 1; }

python3 - "$log_dir" "$soak_rc" "$after_rc" <<'EOF'
import json, os, sys
d, soak_rc, after_rc = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
cap, soak, after = (json.load(open(os.path.join(d, f + ".json"))) for f in ("capacity", "soak", "after"))
rss = [int(l.split()[1]) for l in open(os.path.join(d, "rss.txt")) if l.strip()]
half = len(rss) // 2
out = {
    "capacity_ok_per_s": cap["ok_per_s"], "capacity_p50_ms": cap["ok_latency_ms"]["p50"],
    "capacity_p99_ms": cap["ok_latency_ms"]["p99"], "capacity_lost": cap["lost"],
    "soak_s": soak["duration_s"], "soak_clients": soak["clients"],
    "soak_offered_per_s": round(soak["sent"] / soak["wall_s"], 1),
    "soak_sent": soak["sent"], "soak_answered": soak["answered"], "soak_lost": soak["lost"],
    "soak_resends": soak["resends"],
    "soak_statuses": soak["statuses"], "soak_ok_per_s": soak["ok_per_s"],
    "soak_p50_ms": soak["latency_ms"]["p50"], "soak_p99_ms": soak["latency_ms"]["p99"],
    "server_rss_kb_first_half_max": max(rss[:half]) if half else None,
    "server_rss_kb_second_half_max": max(rss[half:]) if rss else None,
    "server_rss_kb_peak": soak["server_rss_kb"]["peak"],
    "after_ok": after["ok"], "after_lost": after["lost"], "after_statuses": after["statuses"],
    "after_p50_ms": after["ok_latency_ms"]["p50"],
}
json.dump(out, open(os.path.join(d, "load.json"), "w"))
print("load:", json.dumps(out))
fails = []
if cap["lost"] or soak["lost"] or after["lost"]: fails.append("replies lost")
if soak_rc or after_rc: fails.append(f"load_gen exit codes {soak_rc} {after_rc}")
if soak["busy"] == 0:
    fails.append(f"no busy reply: the soak was not above capacity (offered {out['soak_offered_per_s']}/s,"
                 f" capacity {cap['ok_per_s']}/s, served {soak['ok_per_s']}/s)")
if soak["statuses"].get("internal_error", 0): fails.append("internal errors under load")
if half and max(rss[half:]) > 1.25 * max(rss[:half]) + 20000: fails.append("server memory kept growing")
if after["statuses"] != {"ok": after["ok"]}: fails.append("not every answer after the soak was ok")
if after["ok_latency_ms"]["p50"] > 3 * cap["ok_latency_ms"]["p50"] + 50: fails.append("latency did not come back")
for f in fails: print("FAIL -", f)
sys.exit(1 if fails else 0)
EOF
