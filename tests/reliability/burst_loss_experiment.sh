#!/usr/bin/env bash
# The namespace-host variant of reliability.burst_loss (fixed: the plan writer now keeps every
# unacknowledged reply per client; this script is kept to reproduce on real veth links):
# one client with many requests outstanding, 20 % packet loss on namespace hosts, no resends.
# With the old plan writer (reliable KEEP_LAST(1) per client id) a reply not yet acknowledged was
# replaced by the next reply to the same client and never retransmitted: 41 of 200 never arrived.
#   burst_loss_experiment.sh BUILD_DIR     (root; BUILD_DIR has server/tlqr_server and
#                                           testkit/load_gen)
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
netns_exec cli "$B/testkit/load_gen" --clients 1 --rate 50 --duration-s 4 --timeout-ms 15000 \
  --request "$here/load-request.json" --dds-config "$cfg" || true
echo "dropped packets: $(netns_loss_dropped cli)"
