#!/usr/bin/env bash
# Installs the Debian 12 packages in scripts/deps.txt that are missing (and only those), and the
# viewer page's npm packages (tools/view_scene/web) where npm is on the machine.
# Idempotent; works as root on a fresh machine, or through sudo.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
mapfile -t wanted < <(grep -v '^\s*#' "$here/deps.txt" | awk 'NF {print $1}')
missing=()
for pkg in "${wanted[@]}"; do
  status="$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)"
  [[ "$status" == "install ok installed" ]] || missing+=("$pkg")
done
# The viewer page's JavaScript (three.js + esbuild at the versions tools/view_scene/web/package-lock.json
# pins, bundled at build time; tools/view_scene/CMakeLists.txt) with the machine's npm, once.
web="$here/../tools/view_scene/web"
if [[ ! -d "$web/node_modules" ]]; then
  if command -v npm >/dev/null; then
    echo "[deps] npm ci in tools/view_scene/web (three.js, esbuild)"
    (cd "$web" && npm ci --no-audit --no-fund --loglevel=error) ||
      echo "[deps] npm ci failed: view_scene will have no page bundle and its tests skip" >&2
  else
    echo "[deps] npm not found: view_scene will have no page bundle and its tests skip" >&2
  fi
fi
if [[ ${#missing[@]} -eq 0 ]]; then
  echo "[deps] all ${#wanted[@]} packages present"
  exit 0
fi
echo "[deps] installing ${#missing[@]} missing packages: ${missing[*]}"
sudo_cmd=()
if [[ $(id -u) -ne 0 ]]; then
  command -v sudo >/dev/null || { echo "[deps] not root and no sudo: install ${missing[*]} by hand" >&2; exit 2; }
  sudo_cmd=(sudo)
fi
export DEBIAN_FRONTEND=noninteractive
if ! "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"; then
  "${sudo_cmd[@]}" apt-get update
  "${sudo_cmd[@]}" apt-get install -y --no-install-recommends "${missing[@]}"
fi
