#!/usr/bin/env bash
# The single list of Debian packages that building, testing and running tlqr needs.
# Run as root (CI does); idempotent.
set -euo pipefail

packages=(
  build-essential cmake pkg-config git
  coinor-libipopt-dev libeigen3-dev
  cyclonedds-dev cyclonedds-tools
  nlohmann-json3-dev libcli11-dev libspdlog-dev libtomlplusplus-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  gnuplot-nox procps iproute2
)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
