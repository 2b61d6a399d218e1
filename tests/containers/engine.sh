# shellcheck shell=bash
# A container engine for one test run: the Docker daemon that already answers, or else a
# private Debian docker.io dockerd started here in the background and stopped again by
# engine_stop, which also undoes what it set up. Source it, then:
#
#   engine_start WORKDIR     sets DOCKER (client), COMPOSE (compose command, an array) and
#                            DOCKER_HOST; ENGINE_OWN=1 when the daemon is ours (ENGINE_PID)
#   engine_stop              ends only our daemon (by pid), unmounts and removes its folders,
#                            deletes bridges it left, restores the sysctls it touched
#
# The private daemon: its own socket, data and exec roots under WORKDIR and /run, no default
# bridge (--bridge=none), no iptables rules, no IP forwarding, no masquerading. Its containerd
# is the one dockerd starts and stops itself. TLQR_DOCKER picks the client binary,
# TLQR_COMPOSE the compose command ("docker-compose" or "docker compose"); TLQR_OWN_DOCKERD=1
# starts a private daemon even when one already answers.

engine_log() { echo "engine: $*" >&2; }

_engine_sysctls=(net/ipv4/ip_forward net/bridge/bridge-nf-call-iptables
                 net/bridge/bridge-nf-call-ip6tables net/ipv6/conf/all/forwarding)

_engine_pick_clients() {
  DOCKER="${TLQR_DOCKER:-}"
  if [ -z "$DOCKER" ]; then
    # Debian's client matches Debian's daemon; a newer client elsewhere on PATH may lack
    # the legacy builder.
    if [ -x /usr/bin/docker ]; then DOCKER=/usr/bin/docker; else DOCKER="$(command -v docker || true)"; fi
  fi
  [ -n "$DOCKER" ] || { engine_log "no docker client: run tools/install-deps.sh --with-containers"; return 1; }
  if [ -n "${TLQR_COMPOSE:-}" ]; then
    read -r -a COMPOSE <<<"$TLQR_COMPOSE"
  elif command -v docker-compose >/dev/null; then
    COMPOSE=(docker-compose)
  elif "$DOCKER" compose version >/dev/null 2>&1; then
    COMPOSE=("$DOCKER" compose)
  else
    engine_log "no docker-compose nor 'docker compose': run tools/install-deps.sh --with-containers"
    return 1
  fi
}

engine_start() {
  local work="$1"
  ENGINE_OWN=0
  ENGINE_PID=""
  _engine_pick_clients || return 1
  if [ "${TLQR_OWN_DOCKERD:-0}" != 1 ] && "$DOCKER" info >/dev/null 2>&1; then
    engine_log "using the running Docker daemon (${DOCKER_HOST:-default socket})"
    return 0
  fi
  command -v dockerd >/dev/null || { engine_log "no dockerd: run tools/install-deps.sh --with-containers"; return 1; }
  [ "$(id -u)" -eq 0 ] || { engine_log "starting dockerd needs root"; return 1; }
  ENGINE_WORK="$work/dockerd"
  # containerd's socket paths must stay short: the exec root lives in /run.
  ENGINE_EXEC_ROOT="$(mktemp -d /run/tlqr-dk.XXXXXX)"
  mkdir -p "$ENGINE_WORK/data"
  ENGINE_SOCK="$ENGINE_EXEC_ROOT/docker.sock"
  local s
  ENGINE_SYSCTL_SAVED=()
  for s in "${_engine_sysctls[@]}"; do
    [ -r "/proc/sys/$s" ] && ENGINE_SYSCTL_SAVED+=("$s=$(cat "/proc/sys/$s")")
  done
  ENGINE_LINKS_BEFORE="$(ip -o link show | awk -F': ' '{ print $2 }' | cut -d@ -f1 | sort)"
  dockerd --host "unix://$ENGINE_SOCK" --data-root "$ENGINE_WORK/data" \
    --exec-root "$ENGINE_EXEC_ROOT" --pidfile "$ENGINE_EXEC_ROOT/dockerd.pid" \
    --bridge=none --iptables=false --ip6tables=false --ip-forward=false --ip-masq=false \
    --storage-driver=overlay2 >"$ENGINE_WORK/dockerd.log" 2>&1 &
  ENGINE_PID=$!
  ENGINE_OWN=1
  export DOCKER_HOST="unix://$ENGINE_SOCK"
  local t0=$SECONDS
  until "$DOCKER" info >/dev/null 2>&1; do
    if ! kill -0 "$ENGINE_PID" 2>/dev/null || [ $((SECONDS - t0)) -gt 60 ]; then
      engine_log "dockerd did not come up; its log:"
      tail -n 30 "$ENGINE_WORK/dockerd.log" >&2
      return 1
    fi
    sleep 0.5
  done
  engine_log "started dockerd pid $ENGINE_PID in $((SECONDS - t0)) s (socket $ENGINE_SOCK)"
}

engine_stop() {
  [ "${ENGINE_OWN:-0}" = 1 ] || return 0
  local -    # best effort from here on, whatever the caller's set -e / pipefail
  set +e +o pipefail
  ENGINE_OWN=0
  if [ -n "$ENGINE_PID" ] && kill -0 "$ENGINE_PID" 2>/dev/null; then
    kill -TERM "$ENGINE_PID" 2>/dev/null || true
    local i
    for i in $(seq 1 60); do
      kill -0 "$ENGINE_PID" 2>/dev/null || break
      sleep 0.5
    done
    if kill -0 "$ENGINE_PID" 2>/dev/null; then
      engine_log "dockerd $ENGINE_PID ignored TERM for 30 s: KILL"
      kill -KILL "$ENGINE_PID" 2>/dev/null || true
    fi
    wait "$ENGINE_PID" 2>/dev/null || true
  fi
  # Whatever its shutdown left mounted (overlays, shm, netns files) under our roots.
  local m root
  for root in "$ENGINE_EXEC_ROOT" "$ENGINE_WORK"; do
    [ -n "$root" ] || continue
    awk '{ print $5 }' /proc/self/mountinfo | grep -F "$root" | sort -r | while read -r m; do
      umount -l "$m" 2>/dev/null || true
    done
  done
  # Bridges of networks it did not get to remove.
  local l
  for l in $(ip -o link show type bridge | awk -F': ' '{ print $2 }' | cut -d@ -f1); do
    case "$l" in br-*) grep -qx "$l" <<<"$ENGINE_LINKS_BEFORE" || ip link del "$l" 2>/dev/null || true ;; esac
  done
  local kv
  for kv in "${ENGINE_SYSCTL_SAVED[@]}"; do
    local key="${kv%%=*}" val="${kv#*=}"
    [ "$(cat "/proc/sys/$key" 2>/dev/null)" = "$val" ] || echo "$val" >"/proc/sys/$key" 2>/dev/null || true
  done
  rm -rf "$ENGINE_WORK" "$ENGINE_EXEC_ROOT"
  unset DOCKER_HOST
  engine_log "stopped dockerd and removed its state"
}
