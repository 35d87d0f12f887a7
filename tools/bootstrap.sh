#!/usr/bin/env bash
# One-command set-up for a fresh Debian 12/13 machine (as root, or with the Debian packages
# already present), then one job:  bash tools/bootstrap.sh demo | test | shell CMD...
# Idempotent: each step is skipped when what it installs is already there.
set -euo pipefail
cd "$(dirname "$0")/.."
ROOT=$PWD
VENV=${VIRBOT_VENV:-$ROOT/.venv}
PY=${PYTHON:-python3.11}

say() { printf '[bootstrap] %s\n' "$*" >&2; }

apt_packages() {
  # Debian packages: Vulkan (lavapipe) for SAPIEN, libGL/glib for the cv2 that sapien pulls,
  # espeak-ng + sox for speech audio, chromium for the viewer's browser checks.
  local want=(libvulkan1 mesa-vulkan-drivers libgl1 libglib2.0-0 espeak-ng sox chromium)
  local missing=()
  for p in "${want[@]}"; do dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p"); done
  local debian_major=0
  [ -r /etc/debian_version ] && debian_major=$(cut -d. -f1 </etc/debian_version)
  local need_mesa_upgrade=0
  if [ "$debian_major" = 12 ]; then
    # Debian 12's Mesa 22.3 lavapipe cannot serve SAPIEN; Mesa >= 24.3 comes from backports.
    local v; v=$(dpkg-query -W -f='${Version}' mesa-vulkan-drivers 2>/dev/null || echo 0)
    dpkg --compare-versions "$v" ge 24.3 || need_mesa_upgrade=1
  fi
  if [ ${#missing[@]} -eq 0 ] && [ $need_mesa_upgrade = 0 ]; then return; fi
  if [ "$(id -u)" != 0 ]; then
    say "missing Debian packages: ${missing[*]} (mesa upgrade: $need_mesa_upgrade); run as root once"
    return
  fi
  export DEBIAN_FRONTEND=noninteractive
  if [ "$debian_major" = 12 ] && [ ! -e /etc/apt/sources.list.d/virbot-backports.sources ]; then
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
  fi
  say "installing Debian packages"
  apt-get update -qq
  if [ "$debian_major" = 12 ]; then
    apt-get install -y -qq -t bookworm-backports mesa-vulkan-drivers libvulkan1 >/dev/null
  fi
  apt-get install -y -qq --no-install-recommends "${want[@]}" fonts-dejavu-core >/dev/null
}

python_env() {
  local stamp=$VENV/.virbot-installed
  if [ -e "$stamp" ] && [ "$stamp" -nt pyproject.toml ]; then return; fi
  say "creating the virtual environment in $VENV"
  [ -x "$VENV/bin/python" ] || "$PY" -m venv "$VENV"
  "$VENV/bin/python" -m pip install -q --upgrade pip >/dev/null
  "$VENV/bin/python" -m pip install -q -e ".[test]"
  # sapien depends on the GUI opencv-python, whose cv2/ overwrites the headless build's.
  "$VENV/bin/python" -m pip install -q --force-reinstall --no-deps opencv-python-headless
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
