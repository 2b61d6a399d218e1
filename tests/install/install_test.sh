#!/usr/bin/env bash
# install.find_package: installs the build into a fresh prefix and uses it from outside.
#   install_test.sh BUILD_DIR CONSUMER_SRC RUN_DIR CXX DOMAIN
# 1. cmake --install BUILD_DIR --prefix RUN_DIR/prefix --strip (no root; nothing is rebuilt;
#    --strip only strips the programs);
# 2. the prefix holds the programs, the headers by layer, the generated IDL header and the
#    CMake package, and none of its CMake files names the build or the source tree;
# 3. the installed tlqr_client solves the installed examples/paper.json (status ok);
# 3b. the installed Python package (docs/python.md) imports from its dist-packages folder
#    alone and plans the paper scenario;
# 4. CONSUMER_SRC (find_package(tlqr REQUIRED)) configures and builds against the prefix
#    only; plan_paper plans the paper scenario with tlqr::core, request_paper asks the
#    installed tlqr_server (DDS domain DOMAIN, built-in loopback configuration) with
#    tlqr::client; both check the cost docs/problem.md gives. The server is stopped on exit.
set -euo pipefail
[ $# -eq 5 ] || { echo "usage: $0 BUILD_DIR CONSUMER_SRC RUN_DIR CXX DOMAIN" >&2; exit 2; }
build=$(cd "$1" && pwd) consumer=$2 run=$3 cxx=$4 domain=$5
source_dir=$(sed -n 's/^CMAKE_HOME_DIRECTORY:INTERNAL=//p' "$build/CMakeCache.txt")
unset CYCLONEDDS_URI   # the programs' built-in loopback configuration

fail() { echo "FAIL: $*" >&2; exit 1; }
server_pid=""
cleanup() {
  if [ -n "$server_pid" ] && kill -0 "$server_pid" 2>/dev/null; then
    kill -TERM "$server_pid"; wait "$server_pid" 2>/dev/null || true
  fi
}
trap cleanup EXIT

rm -rf "$run"
mkdir -p "$run"
prefix=$run/prefix
cmake --install "$build" --prefix "$prefix" --strip >"$run/install.log" || {
  tail -n 20 "$run/install.log" >&2; fail "cmake --install $build failed (build the programs first)"; }

for f in bin/tlqr_server bin/tlqr_client include/tlqr/planner/planner.hpp \
         include/tlqr/types/request.hpp include/tlqr/client/client.hpp include/tlqr/idl/tlqr.h \
         include/tlqr/runtime/version.hpp \
         share/tlqr/tlqr.idl share/tlqr/examples/paper.json; do
  [ -e "$prefix/$f" ] || fail "$f is not installed"
done
config=$(find "$prefix" -name tlqrConfig.cmake | head -n1)
[ -n "$config" ] || fail "no tlqrConfig.cmake under $prefix"
[ -e "$(dirname "$config")/tlqrConfigVersion.cmake" ] || fail "no tlqrConfigVersion.cmake"
if grep -rlF -e "$build" -e "$source_dir/" "$(dirname "$config")"; then
  fail "the installed CMake files above name the build or source tree"
fi

"$prefix/bin/tlqr_client" solve "$prefix/share/tlqr/examples/paper.json" -o "$run/plan.json" \
  >"$run/solve.log" 2>&1 || { cat "$run/solve.log" >&2; fail "installed tlqr_client solve failed"; }
grep -q '"status": *"ok"' "$run/plan.json" || fail "installed tlqr_client solve: status not ok"

python=$(sed -n 's/^Python_EXECUTABLE:[A-Z]*=//p' "$build/CMakeCache.txt")
package=$(find "$prefix" -path "*/dist-packages/tlqr/__init__.py" | head -n1)
[ -n "$package" ] || fail "the Python package tlqr is not installed under $prefix/lib/python3*/dist-packages"
ls "$(dirname "$package")"/_tlqr*.so >/dev/null || fail "the Python module _tlqr is not installed beside $package"
PYTHONPATH=$(dirname "$(dirname "$package")") "$python" -c '
import sys, tlqr
assert tlqr.__file__.startswith(sys.argv[1]), tlqr.__file__
plan = tlqr.solve(open(sys.argv[2]).read())
assert plan.ok and plan.states.shape == (21, 3), plan.message
' "$prefix" "$prefix/share/tlqr/examples/paper.json" || fail "the installed Python package does not plan"

cmake -S "$consumer" -B "$run/consumer" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_PREFIX_PATH="$prefix" >"$run/configure.log" 2>&1 || {
  cat "$run/configure.log" >&2; fail "the consumer project does not configure against $prefix"; }
found=$(sed -n 's/^tlqr_DIR:PATH=//p' "$run/consumer/CMakeCache.txt")
[ "$found" = "$(dirname "$config")" ] || fail "find_package(tlqr) found '$found', not $prefix"
cmake --build "$run/consumer" -j2 >"$run/build.log" 2>&1 || {
  tail -n 40 "$run/build.log" >&2; fail "the consumer project does not build against $prefix"; }

"$run/consumer/plan_paper" || fail "plan_paper (tlqr::core)"

"$prefix/bin/tlqr_server" --domain "$domain" --log-level warn >"$run/server.log" 2>&1 &
server_pid=$!
"$run/consumer/request_paper" "$domain" || { cat "$run/server.log" >&2; fail "request_paper (tlqr::client)"; }
rm -rf "$prefix"   # hundreds of MB of static libraries; the logs stay in $run
echo "PASS: installed into $prefix; the consumer found it and planned the paper scenario"
