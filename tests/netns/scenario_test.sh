#!/usr/bin/env bash
# The compose scenario without containers, on network-namespace hosts (tests/netns/netns.sh):
# tlqr_server on host "server", `tlqr_client run` on hosts c1 and c2, DDS on each host's eth0
# with the three addresses as explicit peers and no multicast.
#
#   scenario_test.sh --server BIN --client BIN --request REQ.json --scenario restart|faults
#                    [--log-dir DIR]
#
#   Both: client1 is pushed at step 3; once the server's log shows a plan for both clients
#   and client1's replan, the fault comes:
#   restart: the server is killed (SIGKILL), left down a while and started again; each client
#            host must then get a plan from it while its run goes on;
#   faults:  c1 loses 20 % of its packets from then on and c2's cable is pulled for a while.
#   Then both clients must exit 0 and their traces must show the whole run on a plan with at
#   least one replan in all (check_traces.py).
#
# Needs root. Env: TLQR_EPS (default 0.1), TLQR_STEP_MS (default 1000), TLQR_DOWN_S
# (default 4), TLQR_RUN_ARGS (more `tlqr_client run` flags).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
# shellcheck source=netns.sh
source "$here/netns.sh"
netns_scenario_args scenario_test "$@"
case "$scenario" in restart|faults) ;; *) echo "FAIL: --scenario restart|faults" >&2; exit 2 ;; esac

say() { echo "scenario_test[$scenario]: $*" >&2; }
fail() { say "FAIL: $*"; [ -z "${work:-}" ] || tail -n 20 "$work"/*.log >&2 2>/dev/null; exit 1; }

t_start=$SECONDS
work="$(mktemp -d /tmp/tlqr-netns-$scenario.XXXXXX)"
netns_cleanup_hook() {
  [ -z "$log_dir" ] || { mkdir -p "$log_dir" && cp -r "$work"/. "$log_dir/"; }
  rm -rf "$work"
}
eps="${TLQR_EPS:-0.1}"
step_ms="${TLQR_STEP_MS:-1000}"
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
  netns_spawn server "$work/server$1.log" "$server" --dds-config "$cfg" --log-level debug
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
  push=()
  # client1 is pushed at step 3 so that the monitor surely replans
  [ "$i" = 2 ] || push=(--disturb-step 3 --disturb 0.3,0.3,0)
  netns_spawn "c$i" "$work/client$i.log" "$client" run "$request" --client-id "client$i" \
    --eps "$eps" --seed "$i" --step-ms "$step_ms" "${push[@]}" \
    --dds-config "$cfg" --trace "$work/client$i.json" "${run_args[@]}"
  client_pids+=("$NETNS_LAST_PID")
done

# Both clients follow a plan and client1 has had its replan once the server's log says so.
t0=$SECONDS
until grep -Fq "reply client1/" "$work/server1.log" && grep -Fq "reply client2/" "$work/server1.log" &&
      grep -Fq "replanned client1" "$work/server1.log"; do
  [ $((SECONDS - t0)) -lt 60 ] || fail "within 60 s the server's log shows no plan for both clients and no replan"
  sleep 0.2
done
for p in "${client_pids[@]}"; do
  kill -0 "$p" 2>/dev/null || fail "a client finished before the fault: the run is too short for this test"
done

if [ "$scenario" = restart ]; then
  say "killing tlqr_server (pid $server_pid) for $down_s s"
  netns_stop "$server_pid" KILL
  sleep "$down_s"
  # The clients have run on without a server for down_s; they are frozen (SIGSTOP) while the
  # server comes back, however long the machine takes for that, so that their runs cannot
  # end before the restart is over (steps are paced by sleeps: a thawed run goes on where it
  # stopped). The trap's stop sends SIGCONT before SIGTERM.
  for p in "${client_pids[@]}"; do
    kill -0 "$p" 2>/dev/null || fail "a client finished while the server was down: raise --steps or lower down_s"
    kill -STOP "$p"
  done
  start_server 2
  # Recovery: from each client host, mid-run, the restarted server answers.
  for i in 1 2; do
    netns_exec "c$i" "$client" plan "$request" --dds-config "$cfg" --timeout-ms 20000 \
      --client-id "client$i-after-restart" -o /dev/null >"$work/client$i-after-restart.log" 2>&1 ||
      fail "host c$i got no plan from the restarted server"
  done
  for p in "${client_pids[@]}"; do kill -CONT "$p"; done
  say "both client hosts got plans from the restarted server"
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
python3 "$here/check_traces.py" "$work/client1.json" "$work/client2.json" ||
  fail "the traces do not show plans, a replan and recovery"
netns_stop "$server_pid" TERM
say "took $((SECONDS - t_start)) s"
echo "scenario_test[$scenario]: 1 passed, 0 failed"
