#!/usr/bin/env bash
# Prints the Debian packages that hold the shared libraries the given programs load
# (ldd, then dpkg -S), one a line. docker/Dockerfile installs exactly these in the
# runtime stage, so the runtime image follows whatever the programs link.
#
#   docker/runtime-packages.sh PROGRAM...
set -euo pipefail
[ $# -gt 0 ] || { echo "usage: $0 PROGRAM..." >&2; exit 2; }

owner() {
  # usrmerge: dpkg may know a library under /lib or under /usr/lib.
  local path="$1" real
  real="$(readlink -f "$path")"
  local candidates=("$path" "$real" "${path#/usr}" "${real#/usr}" "/usr$path" "/usr$real")
  local c
  for c in "${candidates[@]}"; do
    dpkg-query -S "$c" 2>/dev/null | head -n1 | cut -d: -f1 && return 0
  done
  echo "runtime-packages: no package owns $path" >&2
  return 1
}

ldd "$@" | awk '/=> \// { print $3 } /^[[:space:]]*\/[^ ]+ \(/ { print $1 }' | sort -u |
  while read -r lib; do owner "$lib"; done | sort -u
