#!/usr/bin/env bash
# Installs the Debian packages pdmkit needs (tools/debian-packages.txt). Safe to run again:
# packages already present are left alone. Uses sudo when not run as root.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
mapfile -t packages < <(sed 's/#.*//' "$here/debian-packages.txt" | awk 'NF {print $1}')

# The machine image may carry a Node.js build that bundles npm and conflicts with Debian's
# nodejs/npm packages; keep whatever Node.js is already there. A fresh Debian gets both
# packages (Debian's nodejs has no npm).
if command -v node >/dev/null && command -v npm >/dev/null; then
  mapfile -t packages < <(printf '%s\n' "${packages[@]}" | grep -vx -e 'nodejs' -e 'npm')
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} Debian packages present"
  exit 0
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
