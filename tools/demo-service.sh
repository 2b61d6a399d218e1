#!/usr/bin/env bash
# The service's main job on the paper scenario: starts a tlqr_server, runs `tlqr_client run`
# against it with enough noise to trigger replanning, prints the summary (cost, solve time,
# NMSE, replans) and stops the server it started (by pid, also on failure).
#
#   tools/demo-service.sh [BUILD_DIR] [EPS] [SEED]      (default: build 0.1 7)
#
# DDS: CYCLONEDDS_URI if set, else the programs' built-in loopback-only configuration.
set -euo pipefail
build=${1:-build}
eps=${2:-0.1}
seed=${3:-7}
here=$(cd "$(dirname "$0")/.." && pwd)
request=${TLQR_DEMO_REQUEST:-$here/examples/paper.json}
[ -f "$request" ] || request=$(cd "$here/.." && pwd)/shared/examples/paper.json
domain=${TLQR_DEMO_DOMAIN:-42}
out=$(mktemp -d)

"$build/server/tlqr_server" --domain "$domain" --log-level info >"$out/server.log" 2>&1 &
server_pid=$!
trap 'kill -TERM "$server_pid" 2>/dev/null || true; wait "$server_pid" 2>/dev/null || true' EXIT

"$build/client/tlqr_client" run "$request" --domain "$domain" --eps "$eps" --seed "$seed" \
  --trace "$out/trace.json" -o "$out/plan.json"
echo "trace: $out/trace.json  plan: $out/plan.json  server log: $out/server.log"
