#!/usr/bin/env bash
# Installs flexframe's build and test dependencies from Debian packages. Idempotent and quiet:
# packages already present are left alone; apt-get runs only when something is missing.
set -euo pipefail
packages=(cmake g++ make libeigen3-dev libsundials-dev libsuitesparse-dev libgtest-dev
  libbenchmark-dev libcli11-dev gnuplot-nox calculix-ccx python3 python3-scipy
  nlohmann-json3-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  exit 0
fi
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
echo "installing: ${missing[*]}"
$SUDO apt-get update -qq
DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
