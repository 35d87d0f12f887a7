#!/usr/bin/env bash
# One-command set-up for a fresh Debian 12/13 machine (as root, or with the Debian packages
# already present), then one job:  bash tools/bootstrap.sh demo | test | shell CMD...
# Idempotent: each step is skipped when what it installs is already there.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
VENV=${VIRBOT_VENV:-$ROOT/.venv}

say() { printf '[bootstrap] %s\n' "$*" >&2; }
die() { say "error: $*"; exit 1; }

DEBIAN_MAJOR=0
[ -r /etc/debian_version ] && DEBIAN_MAJOR=$(cut -d. -f1 </etc/debian_version)

# The distribution's own Python (the one its packages are built for); PYTHON= overrides.
case "$DEBIAN_MAJOR" in
  12) PY=${PYTHON:-python3.11} ;;
  13) PY=${PYTHON:-python3.13} ;;
  *)  PY=${PYTHON:-python3} ;;
esac

# Is something there? Judged by what a package provides, not by its name, which differs
# between distributions (libglib2.0-0 became libglib2.0-0t64 in Debian 13).
provides() {
  local kind=$1 what=$2
  case "$kind" in
    # awk reads to the end: grep -q would stop early, and under pipefail ldconfig's SIGPIPE
    # would read as "missing"
    lib)  /sbin/ldconfig -p | awk -v lib="$what" '$1 == lib {found=1} END {exit !found}' ;;
    cmd)  command -v "$what" >/dev/null ;;
    file) compgen -G "$what" >/dev/null ;;
    py)   command -v "$PY" >/dev/null && "$PY" -c "import $what" 2>/dev/null ;;
  esac
}

# What the suite needs: kind, what provides it, the Debian 12 package, the Debian 13 package.
NEEDS=(
  # the interpreter, and ensurepip for its venv (Debian splits it out into pythonX.Y-venv)
  "cmd  $PY                              ${PY##*/}            ${PY##*/}"
  "py   ensurepip                        ${PY##*/}-venv       ${PY##*/}-venv"
  # https for pip and apt (pip.conf points at this bundle)
  "file /etc/ssl/certs/ca-certificates.crt ca-certificates    ca-certificates"
  # Vulkan loader and Mesa's lavapipe for SAPIEN
  "lib  libvulkan.so.1                   libvulkan1           libvulkan1"
  "file /usr/share/vulkan/icd.d/lvp_icd*.json mesa-vulkan-drivers mesa-vulkan-drivers"
  # libGL and glib for SAPIEN's renderer and OpenCV
  "lib  libGL.so.1                       libgl1               libgl1"
  "lib  libglib-2.0.so.0                 libglib2.0-0         libglib2.0-0t64"
  # speech audio
  "cmd  espeak-ng                        espeak-ng            espeak-ng"
  "cmd  sox                              sox                  sox"
  # the viewer's browser tests: Debian's chromium, driven by Playwright's node driver,
  # which needs libatomic (not pulled in by anything else on a bare Debian 12)
  "file /usr/bin/chromium                chromium             chromium"
  "lib  libatomic.so.1                   libatomic1           libatomic1"
  "file /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf fonts-dejavu-core fonts-dejavu-core"
)

# Debian 12's Mesa 22.3 lavapipe cannot serve SAPIEN; Mesa >= 24.3 comes from backports.
mesa_too_old() {
  [ "$DEBIAN_MAJOR" = 12 ] || return 1
  local v; v=$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null || echo 0)
  ! dpkg --compare-versions "$v" ge 24.3
}

missing_packages() {
  local kind what p12 p13
  for need in "${NEEDS[@]}"; do
    read -r kind what p12 p13 <<<"$need"
    provides "$kind" "$what" && continue
    if [ "$DEBIAN_MAJOR" = 13 ]; then echo "$p13"; else echo "$p12"; fi
  done
}

add_backports() {
  [ -e /etc/apt/sources.list.d/virbot-backports.sources ] && return
  local mirror
  mirror=$(awk '/^URIs:/ {print $2; exit}' /etc/apt/sources.list.d/debian.sources 2>/dev/null || true)
  [ -n "$mirror" ] || mirror=$(awk '/^deb / {print $2; exit}' /etc/apt/sources.list 2>/dev/null || true)
  [ -n "$mirror" ] || mirror=http://deb.debian.org/debian
  say "adding bookworm-backports from $mirror"
  cat >/etc/apt/sources.list.d/virbot-backports.sources <<SRC
Types: deb
URIs: $mirror
Suites: bookworm-backports
Components: main
Signed-By: /usr/share/keyrings/debian-archive-keyring.gpg
SRC
}

apt_packages() {
  local missing; missing=$(missing_packages | tr '\n' ' ')
  local mesa=""; mesa_too_old && mesa="mesa-vulkan-drivers>=24.3 (bookworm-backports)"
  [ -z "${missing// /}" ] && [ -z "$mesa" ] && return
  if [ "$(id -u)" != 0 ]; then
    say "missing Debian packages: $missing$mesa; run as root once"
    return
  fi
  export DEBIAN_FRONTEND=noninteractive
  local apt=(apt-get -o Acquire::Retries=3 -qq)  # a mirror's hiccup is retried, not fatal
  [ "$DEBIAN_MAJOR" = 12 ] && add_backports
  say "installing Debian packages: $missing"
  "${apt[@]}" update || die "apt-get update failed"
  if [ "$DEBIAN_MAJOR" = 12 ]; then
    "${apt[@]}" install -y --no-install-recommends -t bookworm-backports \
      mesa-vulkan-drivers libvulkan1 >/dev/null || die "installing Mesa from bookworm-backports failed"
  fi
  # shellcheck disable=SC2086  # one word per package
  [ -z "${missing// /}" ] || "${apt[@]}" install -y --no-install-recommends $missing >/dev/null \
    || die "apt-get install $missing failed"
  missing=$(missing_packages | tr '\n' ' ')
  [ -z "${missing// /}" ] || die "still missing after apt-get install: $missing"
}

# sapien asks for opencv-python, the GUI build (Qt and its own copy of the libraries, ~200 MB),
# whose cv2/ would overlay the headless build's. Swap it for a metadata-only opencv-python
# that depends on the headless build: one cv2, and pip check stays clean.
dist_version() {
  "$VENV/bin/python" -c 'import importlib.metadata as m, sys
try: print(m.version(sys.argv[1]))
except m.PackageNotFoundError: pass' "$1"
}
opencv_headless_only() {
  local pip=("$VENV/bin/python" -m pip) gui hv
  gui=$(dist_version opencv-python)
  if [ -z "$gui" ] || [[ $gui == *+headless ]]; then return; fi
  hv=$(dist_version opencv-python-headless)
  say "replacing sapien's opencv-python (GUI) with the headless build $hv"
  # Both builds own the same cv2/ files: uninstalling the GUI one deletes them, so put the
  # headless build's back afterwards.
  "${pip[@]}" uninstall -q -y opencv-python
  "${pip[@]}" install -q --force-reinstall --no-deps "opencv-python-headless==$hv"
  local shim; shim=$(mktemp -d)
  cat >"$shim/pyproject.toml" <<TOML
[build-system]
requires = ["setuptools>=77"]
build-backend = "setuptools.build_meta"
[project]
name = "opencv-python"
version = "$hv+headless"
description = "Stand-in for sapien's opencv-python: the headless build provides cv2"
dependencies = ["opencv-python-headless==$hv"]
[tool.setuptools]
py-modules = []
TOML
  "${pip[@]}" install -q --no-deps "$shim"
  rm -rf "$shim"
}

python_env() {
  local stamp=$VENV/.virbot-installed
  if [ -e "$stamp" ] && [ "$stamp" -nt pyproject.toml ] && [ "$stamp" -nt "$ROOT/tools/bootstrap.sh" ]; then return; fi
  command -v "$PY" >/dev/null || die "$PY not found: install it, or name another with PYTHON="
  "$PY" -c 'import sys; sys.exit(sys.version_info < (3, 11))' || die "$PY is older than 3.11"
  if [ ! -x "$VENV/bin/python" ]; then
    say "creating the virtual environment in $VENV with $PY"
    "$PY" -m venv "$VENV" || die "$PY -m venv $VENV failed"
  fi
  say "installing the Python packages into $VENV"
  "$VENV/bin/python" -m pip install -q --upgrade pip >/dev/null
  "$VENV/bin/python" -m pip install -q -e ".[test]" || die "pip install -e .[test] failed"
  opencv_headless_only
  touch "$stamp"
}

apt_packages
python_env
export PATH="$VENV/bin:$PATH"
job=${1:-demo}; shift || true
case "$job" in
  demo)  exec virbot demo "$@" ;;
  test)  exec python -m pytest -q "$@" ;;
  shell) exec "$@" ;;
  *) say "unknown job '$job' (demo, test or shell CMD...)"; exit 2 ;;
esac
