#!/usr/bin/env bash
# Frame rate of view_scene's page in headless Chromium (software WebGL: SwiftShader), per
# --moving_faces budget, with the full mesh (the naive reference: what a moving camera drew before
# the stand-in) measured in the same page and run. Not a CTest (timing belongs in benchmarks).
# Usage: benchmarks/view_scene/bench_view_fps.sh MESH.ply [--up AXIS] [FRAMES] [BUDGET ...]
#   e.g. benchmarks/view_scene/bench_view_fps.sh /tmp/kitchen_1cm/mesh.ply --up -y 30 20000 40000 80000
# Prints a Markdown table: budget, faces drawn while moving and their frames per second, faces of
# the still view and theirs. Needs build/bin/view_scene (with its bundle) and Debian's chromium.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
mesh="${1:?usage: bench_view_fps.sh MESH.ply [--up AXIS] [FRAMES] [BUDGET ...]}"
shift
up=z
if [[ "${1:-}" == --up ]]; then up="$2"; shift 2; fi
frames="${1:-30}"
shift || true
budgets=("$@")
[[ ${#budgets[@]} -gt 0 ]] || budgets=(40000)
view_scene="${SEMSLAM_BIN_DIR:-$root/build/bin}/view_scene"
chromium="$(command -v chromium || command -v chromium-browser || true)"
[[ -x "$view_scene" ]] || { echo "bench_view_fps: $view_scene not built" >&2; exit 2; }
[[ -n "$chromium" ]] || { echo "bench_view_fps: chromium not installed (Debian package chromium)" >&2; exit 2; }
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT
echo "mesh $mesh, $frames frames per phase, window 1200x760, $(nproc) cores, load $(cut -d' ' -f1-3 /proc/loadavg), $(date -u +%Y-%m-%dT%H:%MZ)"
echo
echo "| --moving_faces | faces while moving | fps moving | faces still | fps still | ratio |"
echo "|---|---|---|---|---|---|"
for b in "${budgets[@]}"; do
  "$view_scene" --quiet --mesh "$mesh" --up="$up" --moving_faces "$b" --out "$work/view_$b"
  title="$(timeout 600 "$chromium" --headless --no-sandbox --use-angle=swiftshader --enable-unsafe-swiftshader \
    --window-size=1200,760 --virtual-time-budget=600000 --dump-dom \
    "file://$work/view_$b/index.html#bench=$frames" 2>/dev/null | grep -o '<title>[^<]*' || true)"
  # "view_scene: fps moving M (F faces), still S (G faces)"
  if [[ "$title" =~ moving\ ([0-9.]+)\ \(([0-9]+)\ faces\),\ still\ ([0-9.]+)\ \(([0-9]+)\ faces\) ]]; then
    m="${BASH_REMATCH[1]}" mf="${BASH_REMATCH[2]}" s="${BASH_REMATCH[3]}" sf="${BASH_REMATCH[4]}"
    echo "| $b | $mf | $m | $sf | $s | $(awk -v a="$m" -v b="$s" 'BEGIN { printf "%.1fx", a / b }') |"
  else
    echo "bench_view_fps: no frame rate from the page for budget $b (title: '${title#<title>}')" >&2
    exit 1
  fi
done
