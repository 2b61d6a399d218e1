#!/usr/bin/env bash
# The single list of Debian packages that building, running and testing tlqr needs.
# Run as root (CI does); idempotent.
#
#   tools/install-deps.sh                    what building and running the programs needs
#                                            (tools/demo.sh, tools/build.sh --programs-only)
#   tools/install-deps.sh --with-tests       + the test and benchmark packages (tools/build.sh)
#   tools/install-deps.sh --with-containers  + tests + the container test tooling (tools/test.sh, CI)
#   tools/install-deps.sh --build-only       only what compiling the programs needs (docker/Dockerfile)
#   tools/install-deps.sh --containers-only  only the container test tooling
#
# The container tooling (docker.io, docker-compose, debootstrap: about 100 MB) is kept apart:
# on a machine with systemd, installing docker.io also enables and starts a Docker daemon.
set -euo pipefail

build_packages=(
  build-essential cmake pkg-config
  coinor-libipopt-dev liblapack-dev libblas-dev libeigen3-dev   # ipopt.pc links -llapack -lblas
  cyclonedds-dev cyclonedds-tools
  nlohmann-json3-dev libcli11-dev libspdlog-dev libtomlplusplus-dev
  libginac-dev   # models defined in the request: parsing and exact derivatives
  pybind11-dev python3-pybind11 python3-dev python3-numpy   # the Python package (python/)
)
# What the programs run at run time besides their shared libraries: gnuplot with its
# pngcairo terminal draws `tlqr_client run --plot`, `tlqr_client plot` and the evaluation
# figures (headless: the -nox build). Not needed to compile, so not in --build-only.
runtime_packages=(
  gnuplot-nox
)
test_packages=(
  git   # not needed to compile: kept out of the image's build stage
  libgtest-dev libgmock-dev libbenchmark-dev
  procps iproute2
  nftables   # tests/netns: packet loss on the namespace hosts
  clang libclang-rt-14-dev   # tests/fuzz: libFuzzer and the sanitizers
  openssl                    # tools/security/make-pki.sh: CAs, identities, signed documents
  python3                    # tests/layers: the include check
  nodejs                     # tests/ros2: Foxglove's ROS 2 CDR, npm ci from its lock file
  linux-perf                 # profiling the benchmarks (docs/benchmarks.md "Fleet")
  python3-pytest python3-matplotlib   # tests/python, examples/python
)
container_packages=(
  docker.io docker-compose debootstrap   # tests/containers, tools/make-base-image.sh
  iproute2 procps util-linux             # flock, mountpoint, ip
)

packages=()
case "${1:-}" in
  "") packages=("${build_packages[@]}" "${runtime_packages[@]}") ;;
  --with-tests) packages=("${build_packages[@]}" "${runtime_packages[@]}" "${test_packages[@]}") ;;
  --with-containers) packages=("${build_packages[@]}" "${runtime_packages[@]}" "${test_packages[@]}"
                               "${container_packages[@]}") ;;
  --build-only) packages=("${build_packages[@]}") ;;
  --containers-only) packages=("${container_packages[@]}") ;;
  -h|--help) sed -n '2,14p' "$0"; exit 0 ;;
  *) echo "install-deps: unknown argument '$1' (see --help)" >&2; exit 2 ;;
esac
mapfile -t packages < <(printf '%s\n' "${packages[@]}" | awk '!seen[$0]++')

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
