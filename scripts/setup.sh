#!/usr/bin/env bash
# Set up ClimbTime from nothing, idempotently: Debian packages, a venv in .venv, pinned Python
# packages, the project itself (editable). Fast when nothing changed (a stamp records the hash of
# the requirement files and the options). The Dockerfile runs this same script.
#
#   ./scripts/setup.sh                           development and CI: runtime + SfM extra + pytest, ruff, chromium
#   ./scripts/setup.sh --runtime                 what `climbtime` needs to run: runtime + SfM extra, no dev tools
#   ./scripts/setup.sh --runtime --without-sfm   planar walls only (no pycolmap / open3d, ~1 GB less)
set -euo pipefail
cd "$(dirname "$0")/.."

runtime=0 sfm=1
for arg in "$@"; do
  case "$arg" in
    --runtime) runtime=1 ;;
    --without-sfm) sfm=0 ;;
    -h|--help) sed -n '2,8p' "$0" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "setup: unknown option $arg (see --help)" >&2; exit 2 ;;
  esac
done
if [ "$runtime" -eq 0 ] && [ "$sfm" -eq 0 ]; then
  echo "setup: --without-sfm needs --runtime (development and CI test the SfM wall)" >&2; exit 2
fi

# Debian packages: for open3d's import (SfM extra) libusb, libGL and libEGL (it links them; nothing
# renders, so no Vulkan); chromium for the report's browser test (development only).
APT_PACKAGES=()
[ "$sfm" -eq 1 ] && APT_PACKAGES+=(libusb-1.0-0 libgl1 libegl1)
[ "$runtime" -eq 0 ] && APT_PACKAGES+=(chromium)
missing=()
for pkg in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed" || missing+=("$pkg")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${missing[*]}"
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi

PYTHON="${PYTHON:-$(command -v python3.11 || command -v python3)}"
"$PYTHON" -c 'import sys; assert sys.version_info[:2] == (3, 11), sys.version' \
  || { echo "setup: Python 3.11 is required (set PYTHON=/path/to/python3.11)"; exit 1; }
[ -x .venv/bin/python ] || "$PYTHON" -m venv .venv

requirements=(-r requirements-dev.txt)
[ "$runtime" -eq 1 ] && requirements=(-r requirements.txt)
[ "$runtime" -eq 1 ] && [ "$sfm" -eq 1 ] && requirements+=(-r requirements-sfm.txt)
stamp=.venv/.climbtime-requirements
want=$( (echo "runtime=$runtime sfm=$sfm"; cat requirements.txt requirements-sfm.txt requirements-dev.txt pyproject.toml) \
  | sha256sum | cut -d' ' -f1)
if [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setup: installing Python packages into .venv (${requirements[*]})"
  .venv/bin/python -m pip install -q --upgrade pip
  .venv/bin/python -m pip install -q "${requirements[@]}"
  .venv/bin/python -m pip install -q --no-deps -e .
  echo "$want" > "$stamp"
fi
# An editable install leaves the project's own modules uncompiled, and where PYTHONDONTWRITEBYTECODE
# is set (many container images, this CI) every process compiled them again: 0.3 s of every start
# (`climbtime`, each batch's fork server). Up-to-date files are skipped; a changed one is compiled
# in memory until the next setup.
.venv/bin/python -m compileall -q -j 0 pipeline >/dev/null
echo "setup: ready (.venv/bin/climbtime)"
