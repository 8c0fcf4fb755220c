#!/usr/bin/env bash
# Set up pcseg from nothing: the Debian libraries Open3D needs, then a virtual
# environment in .venv with pcseg (and its test tools) installed. Idempotent:
# a second run only checks. Usage: bash scripts/setup.sh
set -euo pipefail
cd "$(dirname "$0")/.."

# Shared libraries the open3d wheel loads, and Xvfb for the viewer tests.
deb_packages=(libusb-1.0-0 libgl1 libgomp1 libegl1 xvfb)
missing=()
for pkg in "${deb_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "ok installed" || missing+=("$pkg")
done
if ! python3 -c 'import venv, ensurepip' 2>/dev/null; then missing+=(python3-venv); fi
if [ ${#missing[@]} -gt 0 ]; then
  if command -v apt-get >/dev/null && [ "$(id -u)" = 0 ]; then
    echo "setup: installing Debian packages: ${missing[*]}"
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq >/dev/null
    apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
  elif command -v dpkg-query >/dev/null; then
    echo "setup: please install these Debian packages first: sudo apt-get install ${missing[*]}" >&2
  fi
fi

python=${PYTHON:-python3}
"$python" -c 'import sys; sys.exit(sys.version_info < (3, 10))' || {
  echo "setup: pcseg needs Python 3.10 or newer ($("$python" --version 2>&1) found)" >&2; exit 1; }

stamp=.venv/.pcseg-installed
want=$(cat pyproject.toml | sha256sum | cut -d' ' -f1)
if [ ! -x .venv/bin/python ] || [ "$(cat "$stamp" 2>/dev/null)" != "$want" ]; then
  echo "setup: installing pcseg into .venv (first run takes a minute or two)"
  [ -x .venv/bin/python ] || "$python" -m venv .venv
  log=.venv/pip-install.log
  if ! { .venv/bin/python -m pip install --disable-pip-version-check --upgrade pip \
         && .venv/bin/python -m pip install --disable-pip-version-check -e '.[test]'; } >"$log" 2>&1; then
    tail -n 30 "$log" >&2
    echo "setup: pip install failed; the whole log is in $log" >&2
    exit 1
  fi
  echo "$want" > "$stamp"
fi
.venv/bin/python -c 'import open3d, robust_laplacian, sklearn, scipy, plyfile' \
  || { echo "setup: the environment in .venv is broken; remove .venv and run again" >&2; exit 1; }
