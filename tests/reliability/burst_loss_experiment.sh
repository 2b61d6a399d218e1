#!/usr/bin/env bash
# Not a ctest test (it fails until the plan writer keeps more than one sample per client):
# one client with many requests outstanding, 20 % packet loss on namespace hosts, no resends.
# The plan writer is reliable KEEP_LAST(1) per client id (common/dds/qos.cpp PlanWriter), so a
# reply not yet acknowledged is replaced by the next reply to the same client and never
# retransmitted. Measured: 41 of 200 replies never arrived (0 of 3196 on loopback, no loss).
#   burst_loss_experiment.sh BUILD_DIR     (root; BUILD_DIR has server/tlqr_server and
#                                           tests/reliability/load_gen)
set -euo pipefail
B=$(cd "$1" && pwd)
here="$(cd "$(dirname "$0")" && pwd)"
# shellcheck source=../netns/netns.sh
source "$here/../netns/netns.sh"
NETNS_PREFIX="tlqrbl$$"
netns_setup 10.231.29
netns_add_host srv 10
netns_add_host cli 21
cfg=$(mktemp /tmp/tlqr-burst.XXXXXX.xml)
netns_cleanup_hook() { rm -f "$cfg"; }
netns_cyclone_config "$cfg" "burst-$$"
netns_spawn srv /dev/null "$B/server/tlqr_server" --dds-config "$cfg" --workers 2 --queue-capacity 4 --log-level warn
sleep 2
netns_loss cli 20
netns_exec cli "$B/tests/reliability/load_gen" --clients 1 --rate 50 --duration-s 4 --timeout-ms 15000 \
  --request "$here/load-request.json" --dds-config "$cfg" || true
echo "dropped packets: $(netns_loss_dropped cli)"
