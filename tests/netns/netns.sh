# shellcheck shell=bash
# Test hosts in network namespaces: N hosts, each with one veth ("eth0") to a bridge that lives
# in a namespace of its own, each with its own address in a private subnet that exists only
# inside these namespaces. Nothing is added to the machine's own namespace but the namespaces.
# Source it (needs root and iproute2; nftables for netns_loss), then:
#
#   netns_setup [SUBNET]            SUBNET: the first three octets (default 10.231.7); sets the
#                                   trap that runs netns_cleanup on exit
#   netns_add_host NAME INDEX       host NAME at SUBNET.INDEX/24
#   netns_addr NAME                 its address
#   netns_exec NAME CMD...          run CMD inside NAME, in the foreground
#   netns_spawn NAME LOG CMD...     run CMD inside NAME in the background, output to LOG; sets
#                                   NETNS_LAST_PID (also remembered for netns_cleanup)
#   netns_stop PID [SIGNAL]         signal (default TERM) one process we spawned and wait for it
#   netns_link_down NAME / netns_link_up NAME
#                                   pull / plug NAME's cable (its port on the bridge)
#   netns_loss NAME PERCENT         drop PERCENT % of the packets NAME sends and receives
#                                   (nftables numgen random; PERCENT 0 removes the rule)
#   netns_cyclone_config FILE [DOMAIN_TAG]
#                                   write a Cyclone DDS config: eth0 only, no multicast, every
#                                   host added so far as an explicit peer
#   netns_cleanup                   end what we spawned (by pid), delete our namespaces; then
#                                   netns_cleanup_hook, if the caller defined one
#
# Namespace names are "$NETNS_PREFIX-NAME" (default prefix tlqr<pid of the shell>), the bridge's
# "$NETNS_PREFIX-sw": runs at the same time do not meet.

NETNS_PREFIX="${NETNS_PREFIX:-tlqr$$}"
NETNS_SUBNET=""
NETNS_HOSTS=()
NETNS_PIDS=()
NETNS_LAST_PID=""
declare -A NETNS_ADDR=()

netns_log() { echo "netns: $*" >&2; }

# The arguments every netns scenario script takes (--server --client --request --scenario
# --log-dir) into the variables of those names; exits 77 (skip) without root, 1 when the
# server, client or request is missing, 2 on an unknown argument.
#   netns_scenario_args SCRIPT_NAME "$@"
netns_scenario_args() {
  local name=$1 f; shift
  server="" client="" request="" scenario="" log_dir=""
  while [ $# -gt 0 ]; do
    case "$1" in
      --server) server="$2"; shift 2 ;;
      --client) client="$2"; shift 2 ;;
      --request) request="$2"; shift 2 ;;
      --scenario) scenario="$2"; shift 2 ;;
      --log-dir) log_dir="$2"; shift 2 ;;
      *) echo "$name: unknown argument '$1'" >&2; exit 2 ;;
    esac
  done
  [ "$(id -u)" -eq 0 ] || { echo "SKIP: network namespaces need root"; exit 77; }
  for f in "$server" "$client" "$request"; do
    [ -n "$f" ] && [ -e "$f" ] || { echo "FAIL: missing program or request '$f'" >&2; exit 1; }
  done
}

_netns_sw() { echo "$NETNS_PREFIX-sw"; }
_netns_ns() { echo "$NETNS_PREFIX-$1"; }

netns_setup() {
  NETNS_SUBNET="${1:-10.231.7}"
  [ "$(id -u)" -eq 0 ] || { netns_log "network namespaces need root"; return 1; }
  command -v ip >/dev/null || { netns_log "ip (iproute2) is missing: run tools/install-deps.sh --with-tests"; return 1; }
  trap 'netns_cleanup' EXIT
  trap 'exit 130' INT
  trap 'exit 143' TERM
  local sw
  sw="$(_netns_sw)"
  ip netns add "$sw"
  ip -n "$sw" link set lo up
  ip -n "$sw" link add br0 type bridge
  ip -n "$sw" link set br0 up
}

netns_add_host() {
  local name="$1" index="$2" ns sw
  ns="$(_netns_ns "$name")"
  sw="$(_netns_sw)"
  ip netns add "$ns"
  NETNS_HOSTS+=("$name")
  ip -n "$ns" link set lo up
  # Both ends are created straight inside their namespaces.
  ip link add eth0 netns "$ns" type veth peer name "p-$name" netns "$sw"
  ip -n "$sw" link set "p-$name" master br0
  ip -n "$sw" link set "p-$name" up
  NETNS_ADDR[$name]="$NETNS_SUBNET.$index"
  ip -n "$ns" addr add "${NETNS_ADDR[$name]}/24" dev eth0
  ip -n "$ns" link set eth0 up
}

netns_addr() { echo "${NETNS_ADDR[$1]}"; }

netns_exec() {
  local name="$1"; shift
  ip netns exec "$(_netns_ns "$name")" "$@"
}

netns_spawn() {
  local name="$1" log="$2"; shift 2
  # ip netns exec execs the command itself: $! is the program's pid.
  ip netns exec "$(_netns_ns "$name")" "$@" >"$log" 2>&1 &
  NETNS_LAST_PID=$!
  NETNS_PIDS+=("$NETNS_LAST_PID")
}

netns_stop() {
  local pid="$1" sig="${2:-TERM}" i
  kill -CONT "$pid" 2>/dev/null  # a test may have frozen it (SIGSTOP)
  kill -"$sig" "$pid" 2>/dev/null || return 0
  for i in $(seq 1 100); do
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  kill -0 "$pid" 2>/dev/null && kill -KILL "$pid" 2>/dev/null
  wait "$pid" 2>/dev/null || true
}

netns_link_down() { ip -n "$(_netns_sw)" link set "p-$1" down; }
netns_link_up() { ip -n "$(_netns_sw)" link set "p-$1" up; }

netns_loss() {
  local name="$1" percent="$2" ns
  ns="$(_netns_ns "$name")"
  command -v nft >/dev/null || { netns_log "nft (nftables) is missing: run tools/install-deps.sh --with-tests"; return 1; }
  ip netns exec "$ns" nft delete table inet tlqr_loss 2>/dev/null || true
  [ "$percent" -gt 0 ] || return 0
  ip netns exec "$ns" nft -f - <<EOF
table inet tlqr_loss {
  chain in {
    type filter hook input priority 0; policy accept;
    iifname "eth0" numgen random mod 100 < $percent counter drop
  }
  chain out {
    type filter hook output priority 0; policy accept;
    oifname "eth0" numgen random mod 100 < $percent counter drop
  }
}
EOF
}

# Packets netns_loss dropped on NAME so far (in + out).
netns_loss_dropped() {
  ip netns exec "$(_netns_ns "$1")" nft list table inet tlqr_loss 2>/dev/null |
    awk '/counter packets/ { for (i = 1; i <= NF; i++) if ($i == "packets") n += $(i + 1) } END { print n + 0 }'
}

netns_cyclone_config() {
  local file="$1" tag="${2:-}" name
  {
    echo '<?xml version="1.0" encoding="UTF-8" ?>'
    echo '<CycloneDDS xmlns="https://cdds.io/config">'
    echo '  <Domain Id="any">'
    echo '    <General>'
    echo '      <Interfaces><NetworkInterface name="eth0"/></Interfaces>'
    echo '      <AllowMulticast>false</AllowMulticast>'
    echo '    </General>'
    echo '    <Discovery>'
    [ -z "$tag" ] || echo "      <Tag>$tag</Tag>"
    # Discovery tuned so a peer that comes back is found in about a second and a dead one is
    # dropped after 4 s (Cyclone's defaults: SPDP every 30 s, lease 10 s; the recovery after a
    # cable cut with both is measured in docs/benchmarks.md, reliability).
    # NETNS_DDS_DEFAULTS=1 leaves Cyclone's defaults (for comparisons).
    if [ "${NETNS_DDS_DEFAULTS:-0}" != 1 ]; then
      echo '      <SPDPInterval>1s</SPDPInterval>'
      echo '      <LeaseDuration>4s</LeaseDuration>'
    fi
    echo '      <ParticipantIndex>auto</ParticipantIndex>'
    echo '      <MaxAutoParticipantIndex>20</MaxAutoParticipantIndex>'
    echo '      <Peers>'
    for name in "${NETNS_HOSTS[@]}"; do
      echo "        <Peer Address=\"${NETNS_ADDR[$name]}\"/>"
    done
    echo '      </Peers>'
    echo '    </Discovery>'
    echo '  </Domain>'
    echo '</CycloneDDS>'
  } >"$file"
}

# netns_start_servers SERVER CFG WORK LEASE_MS HOST...: one tlqr_server per HOST (server id =
# host name, one worker, status every lease/4), logs in WORK/HOST.log; pids in NETNS_SERVER_PID.
declare -gA NETNS_SERVER_PID=()
netns_start_servers() {
  local bin=$1 cfg=$2 dir=$3 lease=$4 host
  shift 4
  for host in "$@"; do
    netns_spawn "$host" "$dir/$host.log" "$bin" --dds-config "$cfg" --server-id "$host" --workers 1 \
      --lease-ms "$lease" --status-period-ms $((lease / 4)) --log-level debug
    NETNS_SERVER_PID[$host]=$NETNS_LAST_PID
  done
}

# netns_live_count CLIENT CFG HOST: how many servers `tlqr_client status` on HOST lists as live.
netns_live_count() {
  netns_exec "$3" "$1" status --dds-config "$2" --json --wait-ms 1500 2>/dev/null |
    python3 -c 'import json,sys; print(sum(1 for s in json.load(sys.stdin)["servers"] if s["live"]))' 2>/dev/null ||
    echo 0
}

# netns_wait_live CLIENT CFG HOST N [SECONDS]: until HOST sees N live servers (true), or
# SECONDS (60) have passed (false).
netns_wait_live() {
  local t0=$SECONDS limit=${5:-60}
  until [ "$(netns_live_count "$1" "$2" "$3")" = "$4" ]; do
    [ $((SECONDS - t0)) -lt "$limit" ] || return 1
    sleep 0.5
  done
}

netns_cleanup() {
  local pid name
  for pid in "${NETNS_PIDS[@]}"; do
    kill -0 "$pid" 2>/dev/null && netns_stop "$pid" TERM
  done
  NETNS_PIDS=()
  if declare -F netns_cleanup_hook >/dev/null; then netns_cleanup_hook || true; fi
  for name in "${NETNS_HOSTS[@]}"; do
    ip netns del "$(_netns_ns "$name")" 2>/dev/null || true
  done
  NETNS_HOSTS=()
  [ -n "$NETNS_SUBNET" ] && ip netns del "$(_netns_sw)" 2>/dev/null || true
  NETNS_SUBNET=""
}
