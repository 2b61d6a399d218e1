#!/usr/bin/env bash
# Make a Debian bookworm base image locally (no image registry needed) and import it.
#
#   tools/make-base-image.sh [--tag TAG] [--cache-dir DIR] [--tarball-only] [--refresh]
#
# 1. debootstrap --variant=minbase bookworm into a temporary folder, with the Debian mirror
#    read from this machine's apt sources at run time (never written into the repository);
# 2. give the tree the machine's Debian apt sources (bookworm, -updates, -security, main) and
#    the apt Acquire settings the machine itself needs, then pack it as a tarball kept in the
#    cache folder (default /var/cache/tlqr, env TLQR_CACHE_DIR) so later runs skip step 1;
# 3. `docker import` the tarball as TAG (default tlqr-base:bookworm, env TLQR_BASE_TAG).
#
# The docker client is $TLQR_DOCKER (default: Debian's /usr/bin/docker, else `docker` on PATH);
# DOCKER_HOST is honoured, so a private dockerd works. Needs root (debootstrap). Prints the tag.
set -euo pipefail

tag="${TLQR_BASE_TAG:-tlqr-base:bookworm}"
cache_dir="${TLQR_CACHE_DIR:-/var/cache/tlqr}"
max_age_days="${TLQR_BASE_MAX_AGE_DAYS:-30}"
suite=bookworm
tarball_only=0
refresh=0

while [ $# -gt 0 ]; do
  case "$1" in
    --tag) tag="$2"; shift 2 ;;
    --cache-dir) cache_dir="$2"; shift 2 ;;
    --tarball-only) tarball_only=1; shift ;;
    --refresh) refresh=1; shift ;;
    -h|--help) sed -n '2,16p' "$0"; exit 0 ;;
    *) echo "make-base-image: unknown argument '$1' (see --help)" >&2; exit 2 ;;
  esac
done

log() { echo "make-base-image: $*" >&2; }
die() { log "$*"; exit 1; }

# Prints "URI SUITE" for every enabled Debian 'deb' source of this machine whose suite is
# bookworm, bookworm-updates or bookworm-security (one-line .list and deb822 .sources files).
debian_sources() {
  local files=()
  [ -f /etc/apt/sources.list ] && files+=(/etc/apt/sources.list)
  local f
  for f in /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] && files+=("$f")
  done
  [ ${#files[@]} -gt 0 ] || return 0
  awk -v want="^${suite}(-updates|-security)?\$" '
    function flush(   n, m, i, j, us, ss) {
      if (types ~ /(^| )deb( |$)/ && enabled != "no") {
        n = split(uris, us, " "); m = split(suites, ss, " ")
        for (i = 1; i <= n; i++) for (j = 1; j <= m; j++) if (ss[j] ~ want) print us[i], ss[j]
      }
      types = ""; uris = ""; suites = ""; enabled = ""
    }
    FNR == 1 { flush() }
    /^[[:space:]]*#/ { next }
    FILENAME ~ /\.sources$/ {
      if ($0 ~ /^[[:space:]]*$/) { flush(); next }
      key = tolower($1); sub(/:$/, "", key); $1 = ""; sub(/^ +/, "")
      if (key == "types") types = $0
      else if (key == "uris") uris = $0
      else if (key == "suites") suites = $0
      else if (key == "enabled") enabled = tolower($0)
      next
    }
    $1 == "deb" {
      i = 2; if ($i ~ /^\[/) { while ($i !~ /\]$/) i++; i++ }
      if ($(i + 1) ~ want) print $i, $(i + 1)
    }
    END { flush() }
  ' "${files[@]}" | sed 's#/*  *# #' | awk '!seen[$0]++'
}

host_apt_settings() {
  # Acquire settings (proxies, validity checks) that apt on this machine relies on.
  cat /etc/apt/apt.conf /etc/apt/apt.conf.d/* 2>/dev/null |
    grep -E '^[[:space:]]*Acquire::(Check-Valid-Until|Check-Date|https?::Proxy|Retries)' || true
}

make_tarball() {
  local out="$1"
  local sources mirror work
  sources="$(debian_sources)"
  mirror="$(awk -v s="$suite" '$2 == s { print $1; exit }' <<<"$sources")"
  [ -n "$mirror" ] || die "no enabled 'deb ... $suite' source in /etc/apt/sources.list{,.d}: cannot pick a mirror"
  command -v debootstrap >/dev/null || die "debootstrap is missing: run tools/install-deps.sh --with-containers"
  [ "$(id -u)" -eq 0 ] || die "debootstrap needs root"
  mkdir -p "$cache_dir"
  work="$(mktemp -d "$cache_dir/rootfs.XXXXXX")"
  # shellcheck disable=SC2064
  trap "rm -rf '$work'" EXIT
  log "debootstrap --variant=minbase $suite (mirror from the apt sources); takes about a minute"
  local t0=$SECONDS
  if ! debootstrap --variant=minbase "$suite" "$work/root" "$mirror" >"$work/debootstrap.log" 2>&1; then
    tail -n 30 "$work/debootstrap.log" >&2
    die "debootstrap failed (log above)"
  fi
  log "debootstrap took $((SECONDS - t0)) s"
  awk '{ print "deb " $1 " " $2 " main" }' <<<"$sources" >"$work/root/etc/apt/sources.list"
  host_apt_settings >"$work/root/etc/apt/apt.conf.d/90tlqr-host"
  printf 'APT::Install-Recommends "false";\nAPT::Install-Suggests "false";\n' \
    >"$work/root/etc/apt/apt.conf.d/90tlqr-norecommends"
  rm -rf "$work"/root/var/lib/apt/lists/* "$work"/root/var/cache/apt/archives/*.deb \
    "$work"/root/var/log/* "$work/root/debootstrap"
  : >"$work/root/etc/resolv.conf"
  : >"$work/root/etc/hostname"
  tar -C "$work/root" --numeric-owner --xattrs -cf "$work/base.tar" .
  mv -f "$work/base.tar" "$out"
  rm -rf "$work"
  trap - EXIT
}

tarball="$cache_dir/${suite}-minbase-$(dpkg --print-architecture).tar"
mkdir -p "$cache_dir"
exec 9>"$cache_dir/.make-base-image.lock"
flock 9   # two runs at once share one debootstrap
if [ "$refresh" -eq 1 ] || [ ! -s "$tarball" ] ||
   [ -n "$(find "$tarball" -mtime +"$max_age_days" 2>/dev/null)" ]; then
  make_tarball "$tarball"
else
  log "using cached $tarball"
fi
flock -u 9

if [ "$tarball_only" -eq 1 ]; then
  echo "$tarball"
  exit 0
fi
docker_cli="${TLQR_DOCKER:-}"
if [ -z "$docker_cli" ]; then
  if [ -x /usr/bin/docker ]; then docker_cli=/usr/bin/docker; else docker_cli=docker; fi
fi
"$docker_cli" import --change 'CMD ["/bin/bash"]' "$tarball" "$tag" >/dev/null
log "imported $tarball as $tag"
echo "$tag"
