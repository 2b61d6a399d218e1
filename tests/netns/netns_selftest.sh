#!/usr/bin/env bash
# Checks tests/netns/netns.sh itself with Cyclone DDS's ddsperf (cyclonedds-tools): DDS crosses
# the namespace hosts with explicit peers and no multicast, a pulled cable stops it and a plugged
# one lets it go on, and netns_loss really drops packets while reliable DDS still gets through.
#   netns_selftest.sh        (root; about 20 s)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
[ "$(id -u)" -eq 0 ] || { echo "SKIP: network namespaces need root"; exit 77; }
command -v ddsperf >/dev/null || { echo "FAIL: ddsperf missing: run tools/install-deps.sh" >&2; exit 1; }
# shellcheck source=netns.sh
source "$here/netns.sh"

work="$(mktemp -d /tmp/tlqr-netns-selftest.XXXXXX)"
[ -z "${KEEP:-}" ] || echo "logs in $work"
netns_cleanup_hook() { [ -n "${KEEP:-}" ] || rm -rf "$work"; }
fail() { echo "FAIL: $*" >&2; exit 1; }

netns_setup 10.231.9
netns_add_host a 10
netns_add_host b 21
netns_add_host c 22
netns_cyclone_config "$work/cdds.xml" "selftest$$"
export CYCLONEDDS_URI="file://$work/cdds.xml"

[ -z "$(ip -4 -o addr show | grep -F ' 10.231.9.')" ] || fail "the test subnet leaked into the machine's namespace"

netns_spawn a "$work/pong.log" ddsperf -D 40 pong
pong=$NETNS_LAST_PID

# 1. plain round trips from b
netns_exec b ddsperf -D 3 -Qminmatch:1 -Qinitwait:10 ping 20Hz >"$work/ping1.log" 2>&1 ||
  { cat "$work/ping1.log"; fail "no round trips between the namespace hosts"; }
grep -q ' cnt ' "$work/ping1.log" || { cat "$work/ping1.log"; fail "ping printed no round trips"; }
echo "ok: round trips b -> a"

# 2. pull b's cable from 3 s to 6 s into a 10 s ping: stats stop, then go on
netns_spawn b "$work/ping2.log" ddsperf -D 10 -Qminmatch:1 -Qinitwait:10 ping 20Hz
ping2=$NETNS_LAST_PID
for _ in $(seq 1 100); do grep -q ' cnt ' "$work/ping2.log" && break; sleep 0.1; done
sleep 2
netns_link_down b
t_down=$SECONDS
sleep 3
netns_link_up b
wait "$ping2" || true
# lines look like "[pid] 7.000  host:1 size 12 mean ... cnt 123"; $2 is seconds since start
awk '/ cnt / && $0 !~ / cnt 0$/ { print int($2) }' "$work/ping2.log" | sort -n | uniq >"$work/seconds"
before=$(awk '$1 <= 3' "$work/seconds" | wc -l)
after=$(awk '$1 >= 8' "$work/seconds" | wc -l)
[ "$before" -ge 1 ] && [ "$after" -ge 1 ] || { cat "$work/ping2.log"; fail "round trips did not resume after the cable was plugged in (before=$before after=$after)"; }
gaps=$(awk 'NR > 1 && $1 - prev > 1 { n++ } { prev = $1 } END { print n + 0 }' "$work/seconds")
[ "$gaps" -ge 1 ] || { cat "$work/ping2.log"; fail "no gap while b's cable was out"; }
echo "ok: cable pulled for 3 s at $((t_down)) s: round trips stopped and resumed"

# 3. 30 % loss on c: reliable DDS still gets round trips, and the rule dropped packets
netns_loss c 30
netns_exec c ddsperf -D 4 -Qminmatch:1 -Qinitwait:10 ping 20Hz >"$work/ping3.log" 2>&1 ||
  { cat "$work/ping3.log"; fail "no round trips with 30 % loss"; }
dropped=$(netns_loss_dropped c)
[ "$dropped" -gt 0 ] || fail "netns_loss dropped nothing"
netns_loss c 0
echo "ok: 30 % loss on c: $dropped packets dropped, round trips still made"

netns_stop "$pong"
echo "netns selftest: 3 passed, 0 failed"
