#!/usr/bin/env bash
# The seed papers' table analogues from one command, each a Snakemake study of workflow/Snakefile
# (workflow/config/<study>[_quick].yaml) whose paper_table rule writes out/reproduce/<study>/tables/
# (Markdown, CSV, LaTeX, JSON beside the paper's own numbers, with the command, data and seeds),
# then one report over all studies run so far (out/reproduce/report/index.html and report.md).
#   scripts/reproduce.sh [cdsfusion|semantic_octomap|object_mot|terrain_mvs|all] [--quick] [--cores N]
# cdsfusion:   CDSFusion Tables 1-5 (ATE, success, front-end ms; VO / VIO over handheld, wheeled
#              slow/normal/fast, UAV) and 6-7 (segmentation and semantic map s per frame)
# semantic_octomap: 002 Table 2 (ATE with and without the dynamic-class mask; imported TUM
#              estimates of RGBDSLAM / ORB-SLAM) and its OctoMap timing figures (bench_octree)
# object_mot:  003 Tables 1-3 (AP / AR at 3D IoU 0.25 / 0.5, box centre and yaw errors) and the MOT
#              metrics (MOTA, IDF1, ID switches, static-box jitter) of map_objects, by eval_objects
# terrain_mvs: 004 Tables 1-2 (mvs_depth error within 1 %, outliers, RMSE, density, s per keyframe
#              over flying heights and relief; dynamic search domain against the global range)
# `all` runs every study above.
# Installs what is missing and builds first (as scripts/demo.sh). Environment: SEMSLAM_BUILD_DIR,
# SEMSLAM_MODELS_ROOT (default ../shared/models: the segmentation model of Tables 6-7).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$root/scripts/build_common.sh"
build="${SEMSLAM_BUILD_DIR:-$root/build}"
models_root="${SEMSLAM_MODELS_ROOT:-$root/../shared/models}"
available=(cdsfusion semantic_octomap object_mot terrain_mvs)

usage() { echo "usage: scripts/reproduce.sh [cdsfusion|semantic_octomap|object_mot|terrain_mvs|all] [--quick] [--cores N]" >&2; exit 2; }
study="all" quick=0 cores="$(semslam_jobs)"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --quick) quick=1 ;;
    --cores) [[ $# -ge 2 ]] || usage; cores="$2"; shift ;;
    cdsfusion|semantic_octomap|object_mot|terrain_mvs|all) study="$1" ;;
    -h|--help) sed -n '2,15p' "${BASH_SOURCE[0]}"; exit 0 ;;
    *) usage ;;
  esac
  shift
done
studies=("$study")
[[ "$study" == all ]] && studies=("${available[@]}")

if [[ "${SEMSLAM_SKIP_BUILD:-0}" != 1 ]]; then
  "$root/scripts/install_deps.sh"
  "$root/scripts/build.sh"
fi
command -v snakemake >/dev/null || { echo "[reproduce] snakemake not found (scripts/deps.txt lists it)" >&2; exit 2; }

cd "$root"
start=$(date +%s)
for s in "${studies[@]}"; do
  cfg="workflow/config/$s.yaml"
  [[ "$quick" == 1 ]] && cfg="workflow/config/${s}_quick.yaml"
  out="$(python3 -c 'import sys, yaml; print(yaml.safe_load(open(sys.argv[1]))["out"])' "$cfg")"
  command_line="scripts/reproduce.sh $s$([[ "$quick" == 1 ]] && echo ' --quick')"
  echo "[reproduce] $s: $cfg -> $out"
  t0=$(date +%s)
  rm -rf "$out"
  snakemake -s workflow/Snakefile --configfile "$cfg" --cores "$cores" --quiet \
    --config "bin=$build/bin" "models_root=$models_root" "shared_root=$root/../shared" "config_file=$cfg" \
    "command=$command_line"
  echo "[reproduce] $s: done in $(($(date +%s) - t0)) s: $out/tables/$s.md"
done
python3 workflow/scripts/report.py --root out/reproduce --out out/reproduce/report
echo "[reproduce] ${studies[*]}: $(($(date +%s) - start)) s; report: out/reproduce/report/index.html"
