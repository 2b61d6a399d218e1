#!/usr/bin/env bash
# The compose scenario without containers, on network-namespace hosts (tests/netns/netns.sh):
# tlqr_server on host "server", `tlqr_client run` on hosts c1 and c2, DDS on each host's eth0
# with the three addresses as explicit peers and no multicast.
#
#   scenario_test.sh --server BIN --client BIN --request REQ.json --scenario restart|faults
#                    [--log-dir DIR]
#
#   restart: once both clients follow a plan the server is killed (SIGKILL), left down a while
#            and started again; both clients must exit 0 and their traces must show a plan, at
#            least one replan in all, and the clients carrying on after the restart.
#   faults:  c1 loses 20 % of its packets for the whole run and c2's cable is pulled for a while
#            mid-run; both clients must still exit 0 with a plan, and a replan in all.
#
# Needs root. Env: TLQR_EPS (default 0.3), TLQR_DOWN_S (default 4), TLQR_RUN_ARGS (more
# `tlqr_client run` flags).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
server="" client="" request="" scenario="" log_dir=""
while [ $# -gt 0 ]; do
  case "$1" in
    --server) server="$2"; shift 2 ;;
    --client) client="$2"; shift 2 ;;
    --request) request="$2"; shift 2 ;;
    --scenario) scenario="$2"; shift 2 ;;
    --log-dir) log_dir="$2"; shift 2 ;;
    *) echo "scenario_test: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ "$(id -u)" -eq 0 ] || { echo "SKIP: network namespaces need root"; exit 77; }
for f in "$server" "$client" "$request"; do
  [ -n "$f" ] && [ -e "$f" ] || { echo "FAIL: missing program or request '$f'" >&2; exit 1; }
done
case "$scenario" in restart|faults) ;; *) echo "FAIL: --scenario restart|faults" >&2; exit 2 ;; esac

# shellcheck source=netns.sh
source "$here/netns.sh"
say() { echo "scenario_test[$scenario]: $*" >&2; }
fail() { say "FAIL: $*"; [ -z "${work:-}" ] || tail -n 20 "$work"/*.log >&2 2>/dev/null; exit 1; }

t_start=$SECONDS
work="$(mktemp -d /tmp/tlqr-netns-$scenario.XXXXXX)"
netns_cleanup_hook() {
  [ -z "$log_dir" ] || { mkdir -p "$log_dir" && cp -r "$work"/. "$log_dir/"; }
  rm -rf "$work"
}
eps="${TLQR_EPS:-0.3}"
down_s="${TLQR_DOWN_S:-4}"
read -r -a run_args <<<"${TLQR_RUN_ARGS:-}"

if [ "$scenario" = restart ]; then subnet=10.231.10; else subnet=10.231.11; fi
netns_setup "$subnet"
netns_add_host server 10
netns_add_host c1 21
netns_add_host c2 22
cfg="$work/cyclonedds.xml"
netns_cyclone_config "$cfg" "tlqr-$scenario-$$"
# Only our explicit config: never Cyclone's default, never the caller's.
unset CYCLONEDDS_URI

start_server() {
  netns_spawn server "$work/server$1.log" "$server" --dds-config "$cfg"
  server_pid=$NETNS_LAST_PID
}
start_server 1

# The service answers across the namespace network.
t0=$SECONDS
until netns_exec c1 "$client" plan "$request" --dds-config "$cfg" --timeout-ms 5000 \
        -o "$work/plan.json" >"$work/plan.log" 2>&1; do
  [ $((SECONDS - t0)) -lt 60 ] || fail "no plan over the namespace network within 60 s"
  kill -0 "$server_pid" 2>/dev/null || fail "tlqr_server exited"
  sleep 1
done
say "plan over the namespace network after $((SECONDS - t0)) s"

client_pids=()
for i in 1 2; do
  netns_spawn "c$i" "$work/client$i.log" "$client" run "$request" --eps "$eps" --seed "$i" \
    --dds-config "$cfg" --trace "$work/client$i.json" "${run_args[@]}"
  client_pids+=("$NETNS_LAST_PID")
done

# Both clients follow a plan once their traces or logs say so.
t0=$SECONDS
until [ "$(grep -Eli 'plan|revision' "$work/client1.log" "$work/client2.log" 2>/dev/null | wc -l)" -eq 2 ]; do
  [ $((SECONDS - t0)) -lt 60 ] || fail "the clients got no plan within 60 s"
  sleep 0.2
done
for p in "${client_pids[@]}"; do
  kill -0 "$p" 2>/dev/null || fail "a client finished before the fault: the run is too short for this test"
done

extra=()
if [ "$scenario" = restart ]; then
  say "killing tlqr_server (pid $server_pid) for $down_s s"
  killed_at=$(date +%s.%N)
  netns_stop "$server_pid" KILL
  sleep "$down_s"
  start_server 2
  restarted_at=$(date +%s.%N)
  extra=(--killed-at "$killed_at" --restarted-at "$restarted_at")
else
  netns_loss c1 20
  say "c1: 20 % packet loss; c2: cable out for $down_s s"
  netns_link_down c2
  sleep "$down_s"
  netns_link_up c2
fi

rcs=()
for p in "${client_pids[@]}"; do
  rc=0
  t0=$SECONDS
  while kill -0 "$p" 2>/dev/null; do
    [ $((SECONDS - t0)) -lt 300 ] || fail "a client did not finish within 300 s"
    sleep 0.2
  done
  wait "$p" || rc=$?
  rcs+=("$rc")
done
[ "$scenario" != faults ] || say "c1 dropped $(netns_loss_dropped c1) packets"
[ "${rcs[0]}" = 0 ] && [ "${rcs[1]}" = 0 ] || fail "client exit codes ${rcs[*]} (want 0 0)"
kill -0 "$server_pid" 2>/dev/null || fail "tlqr_server died"
python3 "$here/check_traces.py" "${extra[@]}" "$work/client1.json" "$work/client2.json" ||
  fail "the traces do not show plans, a replan and recovery"
netns_stop "$server_pid" TERM
say "took $((SECONDS - t_start)) s"
echo "scenario_test[$scenario]: 1 passed, 0 failed"
