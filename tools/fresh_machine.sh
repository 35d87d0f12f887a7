#!/usr/bin/env bash
# Fresh-machine check: the README's two commands (bash tools/bootstrap.sh demo, then test) in a
# clean clone of the committed HEAD, inside bare Debian 12 (bookworm) and 13 (trixie) roots
# (debootstrap minbase plus python3 and git), run as root with an empty environment.
#
#   bash tools/fresh_machine.sh [bookworm] [trixie]      (as root; default: both)
#
# Prints, per distribution, each command's exit code, wall time and last line (pytest's summary
# for test). Exit 0: all passed; 1: a command failed; 75: inconclusive, the network failed
# (Debian's mirror or the package index), so CI can tell "broken" from "offline".
# The bare roots are built once and cached under $VIRBOT_ROOTS (default /var/cache/virbot-fresh),
# keyed by distribution; each check runs in a fresh copy, kept after a failure for a look.
set -euo pipefail
REPO=$(cd "$(dirname "$0")/.." && pwd)
CACHE=${VIRBOT_ROOTS:-/var/cache/virbot-fresh}
MIRROR=${DEBIAN_MIRROR:-http://deb.debian.org/debian}
INCLUDE=python3,git
JOB_TIMEOUT=${VIRBOT_FRESH_TIMEOUT:-2400}   # seconds per command: a hang is a failure, not a stall
LOGS=$CACHE/logs
# This workplace's package registry: pip's configuration (host file:file in the root) and the
# local indexes it names, bound read-only into the root at the same places.
PIP_FILES=(/etc/pip.conf:/etc/pip.conf "$HOME/.config/pip/pip.conf:/root/.config/pip/pip.conf")
PIP_DIRS=(/opt/wheels /opt/pypi /opt/pypi-more)
# Failures that mean the network, not the project, let the check down.
NETWORK_ERRORS='Temporary failure resolving|Could not resolve|Failed to fetch|Connection timed out|Network is unreachable|Max retries exceeded|ReadTimeoutError|ConnectionError|Could not connect'

say() { printf '[fresh-machine] %s\n' "$*" >&2; }
die() { say "error: $*"; exit 1; }

[ "$(id -u)" = 0 ] || die "needs root (debootstrap, chroot and mounts)"

# A private mount namespace: the chroot's mounts never reach the host's mount table and vanish
# with the process, even if the trap below does not get to run.
if [ -z "${VIRBOT_FRESH_NS:-}" ] && command -v unshare >/dev/null &&
   unshare --mount --propagation private true 2>/dev/null; then
  VIRBOT_FRESH_NS=1 exec unshare --mount --propagation private -- "$0" "$@"
fi

dists=("$@")
[ ${#dists[@]} -gt 0 ] || dists=(bookworm trixie)
for d in "${dists[@]}"; do
  case "$d" in bookworm|trixie) ;; *) die "unknown distribution '$d' (bookworm or trixie)" ;; esac
done

if ! command -v debootstrap >/dev/null; then
  say "installing debootstrap"
  { apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap; } \
    >/dev/null || die "could not install debootstrap"
fi
mkdir -p "$CACHE" "$LOGS"

# The check runs what is committed; say so when the set-up files differ from it.
if ! git -C "$REPO" diff --quiet HEAD -- tools/ pyproject.toml .ci/ README.md 2>/dev/null; then
  say "note: uncommitted set-up changes are not checked (the clone is of HEAD)"
fi

MOUNTED=()
mnt() {  # mnt TARGET MOUNT-ARGS...: mount and remember, for unmounting in reverse
  local target=$1; shift
  mount "$@" "$target" && MOUNTED+=("$target")
}
unmount_all() {
  local i
  for ((i = ${#MOUNTED[@]} - 1; i >= 0; i--)); do
    umount "${MOUNTED[i]}" 2>/dev/null || umount -l "${MOUNTED[i]}" 2>/dev/null || true
  done
  MOUNTED=()
}
kill_chroot_processes() {  # what the jobs left running (a browser, a server) holds the mounts
  local r=$1 p
  for p in /proc/[0-9]*; do
    [ "$(readlink "$p/root" 2>/dev/null)" = "$r" ] && kill -9 "${p#/proc/}" 2>/dev/null
  done
  return 0
}
CURRENT_ROOT=
cleanup() {
  [ -n "$CURRENT_ROOT" ] && kill_chroot_processes "$CURRENT_ROOT"
  unmount_all
}
trap cleanup EXIT
trap 'exit 130' INT TERM

mounted_under() { awk -v r="$1" '$2 == r || index($2, r "/") == 1 {found=1} END {exit !found}' /proc/self/mounts; }
remove_root() {  # rm -rf through a leftover bind mount (/dev, /opt/...) would delete the host's files
  mounted_under "$1" && die "$1 still has mounts; unmount them first"
  rm -rf "$1"
}

base_root() {  # sets BASE to the cached bare root of $1, building it once
  local dist=$1
  BASE=$CACHE/$dist-minbase-${INCLUDE//,/-}
  [ -d "$BASE" ] && return
  say "$dist: building the bare root with debootstrap (minbase, $INCLUDE)"
  rm -rf "$BASE.tmp"
  if ! debootstrap --variant=minbase --include="$INCLUDE" "$dist" "$BASE.tmp" "$MIRROR" \
       >"$LOGS/$dist-debootstrap.log" 2>&1; then
    say "$dist: debootstrap failed: $(tail -n 1 "$LOGS/$dist-debootstrap.log")"
    return 1
  fi
  mv "$BASE.tmp" "$BASE"  # only a complete root gets the cache's name
}

prepare_root() {  # sets RUN to a fresh copy of the bare root of $1, mounted and with the clone
  local dist=$1 f d
  RUN=$CACHE/run/$dist
  remove_root "$RUN"; mkdir -p "$CACHE/run"
  cp -a "$BASE" "$RUN"
  rm -f "$RUN/etc/resolv.conf"; cp -L /etc/resolv.conf "$RUN/etc/resolv.conf"
  # The machine's own certificate authorities (the package index may sit behind a proxy that
  # signs with one): Debian's ca-certificates adds these to the bundle pip.conf names.
  if compgen -G '/usr/local/share/ca-certificates/*.crt' >/dev/null; then
    mkdir -p "$RUN/usr/local/share/ca-certificates"
    cp /usr/local/share/ca-certificates/*.crt "$RUN/usr/local/share/ca-certificates/"
  fi
  CURRENT_ROOT=$RUN
  mnt "$RUN/proc" -t proc proc
  mnt "$RUN/sys" -t sysfs -o ro sysfs 2>/dev/null || mnt "$RUN/sys" --bind -o ro /sys
  mnt "$RUN/dev" --bind /dev
  mnt "$RUN/dev/pts" --bind /dev/pts
  mnt "$RUN/dev/shm" -t tmpfs -o mode=1777 shm   # the browser's shared memory, its own
  for f in "${PIP_FILES[@]}"; do
    local from=${f%%:*} to=$RUN${f#*:}
    [ -f "$from" ] || continue
    mkdir -p "$(dirname "$to")"; touch "$to"
    mnt "$to" --bind -o ro "$from"
  done
  for d in "${PIP_DIRS[@]}"; do
    [ -d "$d" ] || continue
    mkdir -p "$RUN$d"
    mnt "$RUN$d" --bind -o ro "$d"
  done
  git clone -q "$REPO" "$RUN/root/virbot-vr"
  COMMIT=$(git -C "$RUN/root/virbot-vr" rev-parse --short HEAD)
}

run_job() {  # run_job DIST JOB: one README command in the root; sets RC, SECS, LAST
  local dist=$1 job=$2 log=$LOGS/$1-$2.log t0
  t0=$(date +%s)
  set +e
  timeout --kill-after=30 "$JOB_TIMEOUT" chroot "$RUN" /usr/bin/env -i \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root \
    /bin/bash -c "cd /root/virbot-vr && bash tools/bootstrap.sh $job" </dev/null >"$log" 2>&1
  RC=$?
  set -e
  SECS=$(($(date +%s) - t0))
  if [ "$job" = test ]; then
    LAST=$(grep -E '(passed|failed|error|no tests ran).* in [0-9.]+s' "$log" | tail -n 1 || true)
  else
    LAST=$(grep -v '^\[bootstrap\]' "$log" | tail -n 1 || true)
  fi
  [ -n "$LAST" ] || LAST=$(tail -n 1 "$log")
  if [ "$RC" != 0 ] && grep -qE "$NETWORK_ERRORS" "$log"; then NETWORK=1; fi
  return 0
}

# All of the run is one function, read whole before it starts: bash reads a script as it goes,
# so editing this file during a run would otherwise change what the run does.
main() {
  REPORT=() FAILED=0 NETWORK=0
  for dist in "${dists[@]}"; do
    if ! base_root "$dist"; then
      if grep -qE "$NETWORK_ERRORS" "$LOGS/$dist-debootstrap.log"; then NETWORK=1; fi
      REPORT+=("$(printf '%-9s %-8s %-5s %4s %6s  %s' "$dist" - root 1 - "debootstrap failed")")
      FAILED=1; continue
    fi
    prepare_root "$dist"
    ok=1
    for job in demo test; do
      say "$dist: bash tools/bootstrap.sh $job (log: $LOGS/$dist-$job.log)"
      run_job "$dist" "$job"
      REPORT+=("$(printf '%-9s %-8s %-5s %4s %5ss  %s' "$dist" "$COMMIT" "$job" "$RC" "$SECS" "$LAST")")
      [ "$RC" = 0 ] || { ok=0; FAILED=1; }
    done
    kill_chroot_processes "$RUN"; unmount_all; CURRENT_ROOT=
    if [ $ok = 1 ]; then remove_root "$RUN"; else say "$dist: failed; its root is kept in $RUN"; fi
  done

  printf '%-9s %-8s %-5s %4s %6s  %s\n' distro commit job exit wall "last line"
  printf '%s\n' "${REPORT[@]}"
  if [ $FAILED = 1 ] && [ $NETWORK = 1 ]; then
    say "inconclusive: the network failed (see the logs in $LOGS)"; exit 75
  fi
  exit $FAILED
}
main
