#!/usr/bin/env bash
# The containerized integration test: docker/compose.yaml for real, on images made here.
#
#   compose_test.sh --source-dir DIR [--log-dir DIR] [--keep]
#
#  1. a container engine: the Docker daemon that answers, else a private dockerd started here
#     (tests/containers/engine.sh);
#  2. the base image from tools/make-base-image.sh (debootstrap, tarball cached in
#     /var/cache/tlqr), then docker/Dockerfile built on it with --build-arg BASE=..., no pulls;
#  3. the compose setup up on its internal network (server + two `tlqr_client run`); checks the
#     network is internal with no address on the host's side, the image runs as non-root and
#     has a healthcheck;
#  4. once the server's log shows a plan for both clients and a replan (client1 is pushed at
#     step 3), the server container is killed, left down a while and started again; once it is
#     healthy, each client container (still in its run) must get a plan from it; then both
#     clients must exit 0, and their traces must show the whole run on a plan with at least one
#     replan in all (tests/netns/check_traces.py);
#  5. a trap tears everything down even on failure: the compose project (containers, network,
#     volume), the images built here, the private dockerd (by pid) and its state.
#
# Needs root and tools/install-deps.sh --with-containers. Env: TLQR_NET (the test network's
# first three octets, default 10.93.18), TLQR_CACHE_DIR, TLQR_OWN_DOCKERD, TLQR_DOCKER,
# TLQR_COMPOSE, TLQR_EPS, TLQR_STEP_MS (default 1500: the runs last ~30 s),
# TLQR_DOWN_S (seconds the server stays down, default 4).
set -euo pipefail

here="$(cd "$(dirname "$0")" && pwd)"
src=""
log_dir=""
keep=0
while [ $# -gt 0 ]; do
  case "$1" in
    --source-dir) src="$(cd "$2" && pwd)"; shift 2 ;;
    --log-dir) log_dir="$2"; shift 2 ;;
    --keep) keep=1; shift ;;
    *) echo "compose_test: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[ -n "$src" ] || src="$(cd "$here/../.." && pwd)"

t_start=$SECONDS
phase_t=$SECONDS
timings=()
phase() { timings+=("$1=$((SECONDS - phase_t))s"); phase_t=$SECONDS; }
say() { echo "compose_test: $*" >&2; }
fail() { say "FAIL: $*"; exit 1; }

[ "$(id -u)" -eq 0 ] || { echo "SKIP: the container test needs root (dockerd, debootstrap)"; exit 77; }
command -v python3 >/dev/null || fail "python3 missing: run tools/install-deps.sh --with-tests"

# shellcheck source=engine.sh
source "$here/engine.sh"

run_id="ct$$"
project="tlqr$run_id"
base_tag="tlqr-base:$run_id"
image="tlqr:$run_id"
build_image="tlqr-build:$run_id"
net="${TLQR_NET:-10.93.18}"
down_s="${TLQR_DOWN_S:-4}"
work="$(mktemp -d /var/tmp/tlqr-ctest.XXXXXX)"
mkdir -p "$work/traces" "$work/logs"
chmod 0777 "$work/traces"   # the containers run as user tlqr (uid 10001)
compose_env=(env TLQR_IMAGE="$image" TLQR_NET="$net" TLQR_TRACES="$work/traces"
             TLQR_EPS="${TLQR_EPS:-0.1}" TLQR_STEP_MS="${TLQR_STEP_MS:-1500}" TLQR_LOG_LEVEL=debug)
project_up=0
clients_paused=0  # docker pause'd clients: stopping them needs an unpause first
images_made=()

compose() { "${compose_env[@]}" "${COMPOSE[@]}" -p "$project" -f "$src/docker/compose.yaml" "$@"; }

cleanup() {
  local rc=$?
  set +e
  trap - EXIT INT TERM
  if [ "$clients_paused" = 1 ]; then
    for c in "${client_cids[@]}"; do "$DOCKER" unpause "$c" >/dev/null 2>&1; done
  fi
  if [ "$project_up" = 1 ]; then
    compose logs --no-color >"$work/logs/compose.log" 2>&1
    [ "$rc" -eq 0 ] || { say "last compose logs:"; tail -n 60 "$work/logs/compose.log" >&2; }
    if [ "$keep" = 0 ]; then compose down --volumes --remove-orphans >/dev/null 2>&1; fi
  fi
  if [ "$keep" = 0 ] && [ ${#images_made[@]} -gt 0 ]; then
    "$DOCKER" rmi -f "${images_made[@]}" >/dev/null 2>&1
  fi
  if [ -n "$log_dir" ]; then
    mkdir -p "$log_dir" && cp -r "$work/logs" "$work/traces" "$log_dir/" 2>/dev/null
  fi
  [ "$keep" = 1 ] || engine_stop
  [ "$keep" = 1 ] && say "kept: project $project, images ${images_made[*]}, work $work, DOCKER_HOST=${DOCKER_HOST:-}"
  [ "$keep" = 1 ] || rm -rf "$work"
  say "timings: ${timings[*]} total=$((SECONDS - t_start))s"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

# --- 1. engine -------------------------------------------------------------------------------
engine_start "$work" || fail "no container engine"
phase engine

# --- 2. images -------------------------------------------------------------------------------
images_made+=("$base_tag")
TLQR_BASE_TAG="$base_tag" TLQR_DOCKER="$DOCKER" "$src/tools/make-base-image.sh" >/dev/null ||
  fail "could not make the base image"
phase base_image

# The build context: the files git knows (tracked and untracked-but-not-ignored), so build
# folders and .git stay out; a plain source tree without git is sent whole but for build*/.
if git -C "$src" rev-parse --show-toplevel >/dev/null 2>&1; then
  (cd "$src" && git ls-files -z --cached --others --exclude-standard |
     while IFS= read -r -d '' f; do [ ! -e "$f" ] || printf '%s\0' "$f"; done |
     tar --null --no-recursion -T - -cf "$work/context.tar")
else
  tar -C "$src" --exclude='./build*' --exclude=./.git -cf "$work/context.tar" .
fi
build() {
  "$DOCKER" build --network host --pull=false -f docker/Dockerfile \
    --build-arg BASE="$base_tag" "$@" - <"$work/context.tar"
}
images_made+=("$build_image" "$image")
say "building the image (build stage compiles tlqr; several minutes on 2 cores)"
if ! { build --target build -t "$build_image" && build -t "$image"; } >"$work/logs/build.log" 2>&1; then
  tail -n 40 "$work/logs/build.log" >&2
  fail "docker build failed (log above)"
fi
phase image_build
say "image $image: $("$DOCKER" image inspect -f '{{.Size}}' "$image" | awk '{ printf "%.0f MB", $1 / 1e6 }')"
[ "$("$DOCKER" image inspect -f '{{.Config.User}}' "$image")" = tlqr ] || fail "the image does not run as user tlqr"
"$DOCKER" image inspect -f '{{json .Config.Healthcheck.Test}}' "$image" | grep -q tlqr_client ||
  fail "the image has no healthcheck"

# --- 3. up -----------------------------------------------------------------------------------
project_up=1
say "compose up (waits for the server's healthcheck)"
compose up -d --no-build >"$work/logs/up.log" 2>&1 || { cat "$work/logs/up.log" >&2; fail "compose up failed"; }
phase up
cid() { compose ps -q "$1"; }
server_cid="$(cid server)"
client_cids=("$(cid client1)" "$(cid client2)")
netname="$("$DOCKER" inspect -f '{{range $k, $v := .NetworkSettings.Networks}}{{$k}}{{end}}' "$server_cid")"
[ "$("$DOCKER" network inspect -f '{{.Internal}}' "$netname")" = true ] || fail "network $netname is not internal"
bridge="br-$("$DOCKER" network inspect -f '{{.Id}}' "$netname" | cut -c1-12)"
if ip link show "$bridge" >/dev/null 2>&1 && [ -n "$(ip -4 -o addr show dev "$bridge")" ]; then
  fail "the host's side of $netname ($bridge) has an IPv4 address: containers could reach the host"
fi
[ "$("$DOCKER" inspect -f '{{range .NetworkSettings.Networks}}{{.IPAddress}}{{end}}' "$server_cid")" = "$net.10" ] ||
  fail "the server is not at its fixed address $net.10"

# --- 4. kill and restart the server mid-run ---------------------------------------------------
# Both clients follow a plan and client1 (pushed at step 3) has had a replan once the
# server's debug log says so.
server_log_has() { "$DOCKER" logs "$server_cid" 2>&1 | grep -Fq "$1"; }
t0=$SECONDS
until server_log_has "reply client1/" && server_log_has "reply client2/" && server_log_has "replanned client1"; do
  [ $((SECONDS - t0)) -lt 120 ] || fail "within 120 s the server's log shows no plan for both clients and no replan"
  sleep 0.5
done
for c in "${client_cids[@]}"; do
  [ "$("$DOCKER" inspect -f '{{.State.Running}}' "$c")" = true ] ||
    fail "client $c finished before the server could be killed: the run is too short for this test"
done
phase plans_and_replan
say "killing the server container mid-run, for ${down_s} s"
compose kill server >/dev/null 2>&1 || fail "compose kill server failed"
sleep "$down_s"
# The clients have run on without their server for down_s; now they are frozen (docker
# pause, the cgroup freezer) while the server comes back, however long the machine needs
# for that, so that their runs cannot end before the restart is over (their steps are paced
# by sleeps, so a thawed run goes on where it stopped, without catching up).
for c in "${client_cids[@]}"; do
  [ "$("$DOCKER" inspect -f '{{.State.Running}}' "$c")" = true ] ||
    fail "client $c finished while the server was down: raise the client's steps or lower down_s"
  "$DOCKER" pause "$c" >/dev/null || fail "docker pause $c failed"
done
clients_paused=1
compose start server >/dev/null 2>&1 || fail "compose start server failed"
t0=$SECONDS
until [ "$("$DOCKER" inspect -f '{{.State.Health.Status}}' "$server_cid")" = healthy ]; do
  [ $((SECONDS - t0)) -lt $((90 * ${TLQR_TEST_TIME_SCALE:-1})) ] ||
    fail "the restarted server did not become healthy within $((90 * ${TLQR_TEST_TIME_SCALE:-1})) s"
  sleep 1
done
say "the restarted server is healthy after $((SECONDS - t0)) s"
for c in "${client_cids[@]}"; do "$DOCKER" unpause "$c" >/dev/null || fail "docker unpause $c failed"; done
clients_paused=0
# Recovery: from inside each client container, still in its run, the restarted server answers.
for i in 1 2; do
  c="${client_cids[$((i - 1))]}"
  [ "$("$DOCKER" inspect -f '{{.State.Running}}' "$c")" = true ] ||
    fail "client$i is not running after the restart (it was mid-run when frozen): see its log"
  "$DOCKER" exec "$c" tlqr_client plan /etc/tlqr/request.json -o /dev/null --timeout-ms 20000 \
    --client-id "client$i-after-restart" >"$work/logs/client$i-after-restart.log" 2>&1 ||
    { cat "$work/logs/client$i-after-restart.log" >&2; fail "client$i's container got no plan from the restarted server"; }
done
say "both client containers got plans from the restarted server"
phase restart

# --- 5. the clients finish; their exit codes and traces --------------------------------------
rcs=()
for c in "${client_cids[@]}"; do
  rc="$(timeout 600 "$DOCKER" wait "$c")" || fail "client $c did not finish within 600 s"
  rcs+=("$rc")
done
phase clients_done
for i in 0 1; do
  "$DOCKER" logs "${client_cids[$i]}" >"$work/logs/client$((i + 1)).log" 2>&1
done
"$DOCKER" logs "$server_cid" >"$work/logs/server.log" 2>&1
[ "${rcs[0]}" = 0 ] && [ "${rcs[1]}" = 0 ] ||
  { tail -n 30 "$work/logs/client1.log" "$work/logs/client2.log" >&2; fail "client exit codes ${rcs[*]} (want 0 0)"; }
python3 "$src/tests/netns/check_traces.py" "$work/traces/client1.json" "$work/traces/client2.json" || fail "the traces do not show plans, a replan and recovery"
phase checks
echo "compose_test: 1 passed, 0 failed"
