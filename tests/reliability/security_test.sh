#!/usr/bin/env bash
# DDS Security: a PKI made now into a temp dir (tools/security/make-pki.sh), a
# tlqr_server with the secured profile, then:
#   - secured clients get correct plans (tlqr_client and the client library);
#   - an intruder (identity from another CA) and a plain participant (no security) read no
#     plan while plans are being sent, match no server writer, and get no request answered;
#   - a client whose permissions do not allow writing requests is refused (locally, before
#     anything is sent), and no client may create a plan writer;
#   - client partitions (--client-partitions): a reads its own plans; b reads none of a's,
#     and may not even subscribe to a's partition or to every client's;
#   - the server received only the secured clients' requests (listed with their participants);
#   - what security costs: closed-loop round trips, plain server vs secured server.
# The server is stopped by pid in the trap, whatever happens.
set -euo pipefail

while [ $# -gt 0 ]; do
  case "$1" in
    --server) server=$2 ;; --client) client=$2 ;; --probe) probe=$2 ;; --load-gen) load_gen=$2 ;;
    --make-pki) make_pki=$2 ;; --plain-config) plain_config=$2 ;; --domain) domain=$2 ;;
    --log-dir) log_dir=$2 ;; --bench-s) bench_s=$2 ;; --bench-domains) bench_domains=$2 ;;
    *) echo "security_test: unknown argument $1" >&2; exit 2 ;;
  esac
  shift 2
done
bench_s=${bench_s:-2}
# The cost rounds' plain and secured servers, each on a domain of its own (PLAIN,SECURED).
bench_domains=${bench_domains:-$((domain + 1)),$((domain + 2))}
plain_domain=${bench_domains%,*} secure_domain=${bench_domains#*,}
mkdir -p "$log_dir"
tmp=$(mktemp -d /tmp/tlqr-sec.XXXXXX)
source "$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)/support/lib.sh"
on_exit 'rm -rf "$tmp"'  # private keys never outlive the test
tlqr_stop_on_exit

field() {
  python3 -c 'import json,sys
try: print(json.loads(sys.argv[1]).get(sys.argv[2], ""))
except ValueError: print("")' "$1" "$2"
}
lastjson() { grep '^{' "$1" | tail -n 1 || true; }

bash "$make_pki" "$tmp/pki" >"$log_dir/make-pki.log"
pki=$tmp/pki
req=$tmp/request.json
cat >"$req" <<'EOF'
{"model": "car", "start": [-1.5, 0.5, 0.0], "goal": [-0.5, 1.0, 0.0], "horizon": 20, "dt": 0.7,
 "obstacles": [{"center": [-1.0, 0.75], "radius": 0.1}], "deadline_ms": 5000}
EOF

start_server() {  # start_server CONFIG DOMAIN LOG [LOG LEVEL [FLAG...]] -> server_pid
  "$server" --domain "$2" --dds-config "$1" --workers 1 --log-level "${4:-info}" "${@:5}" >"$3" 2>&1 &
  server_pid=$!
  pids+=("$server_pid")
}
stop_server() {  # stop_server PID: SIGTERM (drain), wait
  kill -TERM "$1" 2>/dev/null || true
  for _ in $(seq 1 100); do kill -0 "$1" 2>/dev/null || break; sleep 0.1; done
  kill -0 "$1" 2>/dev/null && kill -KILL "$1"
  wait "$1" 2>/dev/null || true
}

# debug: the server logs every request sample it receives, with its writer's participant.
# --client-partitions: each client's plans in its partition tlqr/client/<client id>, which
# only its identity may read (tools/security/make-pki.sh); the clients use ids a and b.
start_server "$pki/cyclonedds-server.xml" "$domain" "$log_dir/server.log" debug --client-partitions
secure_pid=$server_pid

# 1. A secured client gets a correct plan, twice (tlqr_client; the client library).
rc=0
"$client" plan "$req" --domain "$domain" --dds-config "$pki/cyclonedds-client-a.xml" --client-id a --timeout-ms 20000 \
  -o "$tmp/plan-a.json" 2>"$log_dir/client-a.err" || rc=$?
check "secured tlqr_client gets a plan (exit 0)" test "$rc" -eq 0
check "its plan has status ok" grep -q '"status": "ok"' "$tmp/plan-a.json"
"$probe" request --dds-config "$pki/cyclonedds-client-b.xml" --domain "$domain" --client-id b \
  --timeout-ms 20000 >"$tmp/b.json" 2>"$log_dir/client-b.err" || true
b=$(lastjson "$tmp/b.json")
check "secured client library gets a correct ok plan" test "$(field "$b" status)/$(field "$b" correct)" = "ok/True"
legit_requests=2

# 2. While a secured client keeps asking, the intruder and a plain participant listen.
"$probe" listen --seconds 6 --dds-config "$pki/cyclonedds-intruder.xml" --domain "$domain" \
  >"$tmp/intruder-listen.json" 2>"$log_dir/intruder-listen.err" &
intruder_listen=$!
"$probe" listen --seconds 6 --dds-config "$plain_config" --domain "$domain" \
  >"$tmp/plain-listen.json" 2>"$log_dir/plain-listen.err" &
plain_listen=$!
"$probe" listen --seconds 6 --dds-config "$pki/cyclonedds-readonly.xml" --domain "$domain" \
  --partition "" --partition "tlqr/client/*" >"$tmp/readonly-listen.json" 2>"$log_dir/readonly-listen.err" &
readonly_listen=$!
# Two identities: a reads its own partition; b reads its own, a's, and every client's.
listen_as() {  # listen_as IDENTITY NAME PARTITION...
  local identity=$1 name=$2
  shift 2
  local args=()
  for p in "$@"; do args+=(--partition "$p"); done
  "$probe" listen --seconds 6 --dds-config "$pki/cyclonedds-client-$identity.xml" --domain "$domain" \
    "${args[@]}" >"$tmp/$name.json" 2>"$log_dir/$name.err" &
  pids+=("$!")
  partition_listeners+=("$!")
}
partition_listeners=()
listen_as a a-own "tlqr/client/a"
listen_as b b-own "" "tlqr/client/b"
listen_as b b-in-a "tlqr/client/a"
listen_as b b-all "tlqr/client/*"
pids+=("$intruder_listen" "$plain_listen" "$readonly_listen")
sleep 2
for i in 1 2 3; do
  "$client" plan "$req" --domain "$domain" --dds-config "$pki/cyclonedds-client-a.xml" --client-id a --timeout-ms 20000 \
    -o /dev/null 2>>"$log_dir/client-a.err" && legit_requests=$((legit_requests + 1))
done
wait "$intruder_listen" "$plain_listen" "$readonly_listen" "${partition_listeners[@]}" || true
il=$(lastjson "$tmp/intruder-listen.json")
pl=$(lastjson "$tmp/plain-listen.json")
rl=$(lastjson "$tmp/readonly-listen.json")
check "intruder (foreign CA) read no plan" test "$(field "$il" plans)" = 0
check "intruder matched no plan writer" test "$(field "$il" matched_writers)" = 0
check "plain participant read no plan" test "$(field "$pl" plans)" = 0
check "plain participant matched no plan writer" test "$(field "$pl" matched_writers)" = 0
check "read-only client may read plans (it is allowed to)" test "$(field "$rl" plans)" -ge 1
for f in a-own b-own b-in-a b-all; do echo "listener $f: $(lastjson "$tmp/$f.json")"; done
check "client a reads its own plans in its partition" test "$(field "$(lastjson "$tmp/a-own.json")" plans)" -ge 1
b_clients=" $(field "$(lastjson "$tmp/b-own.json")" clients) "
check "client b, in its own and the default partition, reads none of a's plans (it read those of:$b_clients)" \
  bash -c "[[ '$b_clients' != *' a '* ]]"
for f in b-in-a b-all; do
  j=$(lastjson "$tmp/$f.json")
  check "client b subscribing to ${f#b-} partition(s) reads no plan and matches no writer" \
    test "$(field "$j" plans)/$(field "$j" matched_writers)" = "0/0"
  check "... because its permissions refuse the subscription" test "$(field "$j" created)" = False
done

# 3. Requests from outside the deployment are not answered.
"$probe" request --dds-config "$pki/cyclonedds-intruder.xml" --domain "$domain" --client-id intruder \
  --timeout-ms 6000 >"$tmp/intruder-req.json" 2>"$log_dir/intruder-req.err" &
p1=$!
"$probe" request --dds-config "$plain_config" --domain "$domain" --client-id plain \
  --timeout-ms 6000 >"$tmp/plain-req.json" 2>"$log_dir/plain-req.err" &
p2=$!
pids+=("$p1" "$p2")
wait "$p1" "$p2" || true
check "intruder's request unanswered (timeout)" test "$(field "$(lastjson "$tmp/intruder-req.json")" status)" = timeout
check "plain participant's request unanswered (timeout)" test "$(field "$(lastjson "$tmp/plain-req.json")" status)" = timeout
"$probe" writer --seconds 3 --dds-config "$pki/cyclonedds-intruder.xml" --domain "$domain" --client-id intruder \
  >"$tmp/intruder-writer.json" 2>/dev/null || true
iw=$(lastjson "$tmp/intruder-writer.json")
check "intruder's raw request writer matched no reader and got no reply" \
  test "$(field "$iw" matched_readers)/$(field "$iw" replies)" = "False/0"

# 4. Permissions: the read-only client may not write requests; no client may write plans.
rc=0
"$client" plan "$req" --domain "$domain" --dds-config "$pki/cyclonedds-readonly.xml" --timeout-ms 5000 \
  -o /dev/null 2>"$log_dir/readonly-client.err" || rc=$?
check "read-only tlqr_client is refused (exit $rc, not 0)" test "$rc" -ne 0
check "... with 'Not Allowed By Security'" grep -q "Not Allowed By Security" "$log_dir/readonly-client.err"
"$probe" writer --seconds 1 --dds-config "$pki/cyclonedds-readonly.xml" --domain "$domain" \
  >"$tmp/ro-writer.json" 2>/dev/null || true
check "read-only participant cannot create a request writer" \
  test "$(field "$(lastjson "$tmp/ro-writer.json")" created)" = False
"$probe" plan-writer --dds-config "$pki/cyclonedds-client-a.xml" --domain "$domain" \
  >"$tmp/a-planwriter.json" 2>/dev/null || true
check "a client cannot create a plan writer" test "$(field "$(lastjson "$tmp/a-planwriter.json")" created)" = False

# 5. The server saw exactly the secured clients' requests: every request sample it received
# (its debug log: client id, request id, the writer's participant GUID), counted by request
# id, since a client resends a request under its id while no reply came (a busy machine makes
# those retries; they are one request). None may come from the intruder's or the plain
# participant's client ids; the list is printed whatever the outcome.
stop_server "$secure_pid"
samples=$(sed -n 's/.*stopped: \([0-9]*\) requests.*/\1/p' "$log_dir/server.log" | tail -n 1)
received=$tmp/received.txt
sed -n 's/.*received request \([^ ]*\) from participant \([^ ]*\) .*/\1 \2/p' "$log_dir/server.log" \
  | sort | uniq -c >"$received"
echo "requests the secured server received (samples, client/request id, participant):"
sed 's/^/  /' "$received"
distinct=$(wc -l <"$received")
check "server received only the $legit_requests secured requests (got $distinct distinct request ids in ${samples:-no} samples)" \
  test "$distinct" = "$legit_requests"
check "no request from the intruder's or the plain participant's client ids reached the server" \
  bash -c "! grep -Eq ' (intruder|plain)/' '$received'"
check "every received request names its writer's participant" bash -c "! grep -q ' unknown\$' '$received'"

# 6. What security costs: closed-loop round trips (1 client), plain vs secured server, in
# alternating rounds so that the machine's load hits both alike; and the time a new client
# needs to find the server (discovery, plus the authentication handshake when secured).
start_server "$plain_config" "$plain_domain" "$log_dir/bench-plain-server.log"
start_server "$pki/cyclonedds-server.xml" "$secure_domain" "$log_dir/bench-secure-server.log" info --client-partitions
rm -f "$log_dir"/bench-*.json
for round in 1 2 3 4; do
  "$load_gen" --clients 1 --rate 0 --duration-s "$bench_s" --request "$req" --domain "$plain_domain" \
    --dds-config "$plain_config" --json "$log_dir/bench-plain-$round.json" >/dev/null 2>>"$log_dir/bench.err" || true
  "$load_gen" --clients 1 --rate 0 --duration-s "$bench_s" --request "$req" --domain "$secure_domain" \
    --dds-config "$pki/cyclonedds-client-a.xml" --client-id-prefix a/ --json "$log_dir/bench-secure-$round.json" >/dev/null \
    2>>"$log_dir/bench.err" || true
done
python3 - "$log_dir" <<'EOF' || failures=$((failures + 1))
import glob, json, os, statistics, sys
d = sys.argv[1]
def load(kind):
    return [json.load(open(f)) for f in sorted(glob.glob(os.path.join(d, f"bench-{kind}-*.json")))]
p, s = load("plain"), load("secure")
med = lambda rs, f: round(statistics.median(f(r) for r in rs), 2)
cost = {"rounds": len(p),
        "plain_p50_ms": med(p, lambda r: r["ok_latency_ms"]["p50"]),
        "secure_p50_ms": med(s, lambda r: r["ok_latency_ms"]["p50"]),
        "plain_p99_ms": med(p, lambda r: r["ok_latency_ms"]["p99"]),
        "secure_p99_ms": med(s, lambda r: r["ok_latency_ms"]["p99"]),
        "plain_discovery_ms": med(p, lambda r: r["discovery_ms"]),
        "secure_discovery_ms": med(s, lambda r: r["discovery_ms"]),
        "plain_ok": sum(r["ok"] for r in p), "secure_ok": sum(r["ok"] for r in s),
        "lost": sum(r["lost"] for r in p + s)}
cost["added_p50_ms"] = round(cost["secure_p50_ms"] - cost["plain_p50_ms"], 2)
cost["added_discovery_ms"] = round(cost["secure_discovery_ms"] - cost["plain_discovery_ms"], 1)
json.dump(cost, open(os.path.join(d, "security-cost.json"), "w"))
print("security cost:", json.dumps(cost))
assert len(p) == 4 and len(s) == 4, "a bench round did not run"
assert cost["plain_ok"] >= 10 and cost["secure_ok"] >= 10, "too few round trips measured"
assert cost["lost"] == 0, "lost replies"
EOF

echo "security_test: $failures failure(s)"
[ "$failures" -eq 0 ]
