#!/usr/bin/env bash
# Set up lfo on a fresh Debian machine, idempotently: system packages + a .venv at the repo root.
#   bash scripts/setup.sh          # install
# Re-running is cheap: apt and pip skip what is already there.
set -euo pipefail
cd "$(dirname "$0")/.."

SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
APT_PACKAGES=(libosmesa6 libegl1 libegl-mesa0 libgl1 ffmpeg chromium fonts-dejavu-core)  # libegl-mesa0: EGL without a GPU (software)
missing=()
for p in "${APT_PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  echo "setup: installing system packages: ${missing[*]}"
  $SUDO apt-get update -q
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q "${missing[@]}"
fi

PY=${PYTHON:-python3}
[ -x .venv/bin/python ] || "$PY" -m venv .venv
.venv/bin/python -m pip install -q --upgrade pip
# The CPU build of torch (a file on disk on our machines); a plain `torch` would pull a CUDA build.
.venv/bin/python -c "import torch" 2>/dev/null || .venv/bin/python -m pip install -q "torch==2.13.0"
.venv/bin/python -m pip install -q -e ".[test]"
echo "setup: done (.venv ready; activate with 'source .venv/bin/activate')"
