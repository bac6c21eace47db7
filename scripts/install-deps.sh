#!/usr/bin/env bash
# Installs flexframe's build and test dependencies from Debian packages, and the viewer's two
# front-end packages from npm (viewer/package-lock.json). Idempotent and quiet: what is present is
# left alone; apt-get and npm run only when something is missing.
set -euo pipefail
packages=(cmake g++ make libeigen3-dev libsundials-dev libsuitesparse-dev libgtest-dev
  libbenchmark-dev libcli11-dev gnuplot-nox calculix-ccx python3 python3-scipy
  nlohmann-json3-dev libopenmpi-dev openmpi-bin nodejs chromium)
# Debian's nodejs comes without npm (NodeSource's has it built in)
command -v npm >/dev/null 2>&1 || packages+=(npm)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  echo "installing: ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
# The viewer's front-end packages from npm, at the versions viewer/package-lock.json pins: three.js
# (inlined into the viewer page at build time) and playwright-core (drives Chromium in its test).
viewer="$(cd "$(dirname "$0")/.." && pwd)/viewer"
if [ ! -f "$viewer/node_modules/three/package.json" ] ||
  [ ! -f "$viewer/node_modules/playwright-core/package.json" ] ||
  [ "$viewer/package-lock.json" -nt "$viewer/node_modules/.package-lock.json" ]; then
  echo "installing the viewer's npm packages (npm ci in viewer/)"
  (cd "$viewer" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
fi
