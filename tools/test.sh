#!/usr/bin/env bash
# Installs, builds and runs every test (unit, multi-process DDS, network-namespace hosts and
# containers). Needs root for the namespace and container tests. CI runs exactly this.
#   tools/test.sh [ctest args...]     e.g. -LE containers to leave the container test out
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
build_dir=${BUILD_DIR:-$root/build}
bash "$root/tools/build.sh" --with-containers
cd "$build_dir"
ctest --output-on-failure --timeout 1800 "$@"
