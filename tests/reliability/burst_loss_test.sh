#!/usr/bin/env bash
# Replies under packet loss with many requests in flight per client:
# one client sends 50 requests/s for 4 s without waiting and without resends, while Cyclone
# drops LOSS per mille of every packet the server and the client send (Cyclone's own
# Internal/Test/XmitLossiness: no root, no namespaces). Every request must get its reply.
# With the plan writer at keep-last 1 per client id, an unacknowledged reply was replaced by
# the next one to the same client and never retransmitted (32-41 of 200 lost at 20 %).
# A reply the server gave up when its writer stayed full (dds_write: Timeout, about one run
# in six on 2026-12-17, in the code of that morning too) was lost; the server now writes it
# again (WriteAgainWhileFull). The first replies were lost in about one run in ten, with no
# error at the server: they were written before the server's plan writer had matched the
# client's plan reader (discovery runs each way on its own; the loss slows it), and a
# transient-local writer gives a reader it matches later only the latest plan per client.
# The server now holds a reply until that match (docs/protocol.md, "Pitfalls"; test
# reliability.late_plan_reader). On failure the script says, for each lost reply, whether
# the server never received the request, received it and wrote nothing, or wrote the reply.
# Run it many times with tools/loop.sh. The server is stopped by pid in the trap.
#   burst_loss_test.sh --server BIN --load-gen BIN --config XML --domain N --log-dir DIR --request REQ
set -euo pipefail
while [ $# -gt 0 ]; do
  case "$1" in
    --server) server=$2 ;; --load-gen) load_gen=$2 ;; --config) config=$2 ;; --domain) domain=$2 ;;
    --log-dir) log_dir=$2 ;; --request) request=$2 ;;
    *) echo "burst_loss_test: unknown argument $1" >&2; exit 2 ;;
  esac
  shift 2
done
loss=${TLQR_LOSS_PERMILLE:-200}
mkdir -p "$log_dir"
rm -f "$log_dir/burst_loss.json" "$log_dir/trace.txt"  # never report an earlier run's figures
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/support/lib.sh"
tlqr_stop_on_exit
lossy="$log_dir/cyclonedds-lossy.xml"
sed "s|</Domain>|  <Internal><Test><XmitLossiness>$loss</XmitLossiness></Test></Internal>\n  </Domain>|" \
  "$config" >"$lossy"
grep -q XmitLossiness "$lossy"

"$server" --domain "$domain" --dds-config "$lossy" --workers 2 --queue-capacity 16 --log-level debug \
  >"$log_dir/server.log" 2>&1 &
server_pid=$!
pids+=("$server_pid")
rc=0
"$load_gen" --domain "$domain" --dds-config "$lossy" --server-pid "$server_pid" --request "$request" \
  --clients 1 --rate 50 --duration-s 4 --timeout-ms 20000 --json "$log_dir/burst_loss.json" --trace "$log_dir/trace.txt" \
  >"$log_dir/load_gen.out" 2>"$log_dir/load_gen.err" || rc=$?
cat "$log_dir/burst_loss.json"; echo
lost=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["lost"])' "$log_dir/burst_loss.json")
sent=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["sent"])' "$log_dir/burst_loss.json")
check "the server is alive" kill -0 "$server_pid"
check "requests were sent ($sent)" test "$sent" -ge 100
check "no reply lost at $loss per mille loss (lost $lost of $sent)" test "$lost" = 0
# Which side lost each one: the server's debug log names every request it queued and every
# reply it wrote, the load generator's trace every request it sent.
for id in $(awk '$2 == "lost" {print $4}' "$log_dir/trace.txt"); do
  if grep -q "reply [^ ]*/$id:" "$log_dir/server.log"; then side="the server wrote its reply"
  elif grep -q "/$id " "$log_dir/server.log"; then side="the server received it, wrote no reply"
  else side="the server never received it"; fi
  echo "lost $id (sent at $(awk -v id="$id" '$2 == "send" && $4 == id {print $1}' "$log_dir/trace.txt") ms): $side"
done
[ "$failures" = 0 ]
