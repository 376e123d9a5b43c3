#!/usr/bin/env bash
# The CI study: a small methods x sequences run on the project's generator through the Snakemake
# workflow (workflow/Snakefile, workflow/config/ci.yaml), scored with eval_ate, eval_completeness
# (fuse_tsdf) and eval_objects (map_objects), each gated against its committed baseline
# (configs/ci_study/baseline/{,reconstruction_,objects_}compare_table.json), so a change that makes
# the odometry, the reconstruction or the object map worse on these sequences fails CI (.ci/run
# runs it after the tests).
#   scripts/ci_study.sh                    run and gate (exit 4 naming method, sequence and metric)
#   scripts/ci_study.sh --update-baseline  run and replace the committed baselines by this run's tables
# Environment: SEMSLAM_BUILD_DIR (default build/), SEMSLAM_CI_STUDY_OUT (default out/ci_study).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
source "$root/scripts/build_common.sh"
bin="${SEMSLAM_BUILD_DIR:-$root/build}/bin"
out="${SEMSLAM_CI_STUDY_OUT:-$root/out/ci_study}"
baseline_dir="$root/configs/ci_study/baseline"
update=0
case "${1:-}" in
  "") ;;
  --update-baseline) update=1 ;;
  *) echo "usage: scripts/ci_study.sh [--update-baseline]" >&2; exit 2 ;;
esac
command -v snakemake >/dev/null || { echo "[ci_study] snakemake not found (scripts/deps.txt lists it)" >&2; exit 2; }
for t in dataset vio_run eval_ate fuse_tsdf eval_completeness map_objects eval_objects; do
  [[ -x "$bin/$t" ]] || { echo "[ci_study] $bin/$t not found: build first (scripts/build.sh)" >&2; exit 2; }
done
start=$(date +%s)
rm -rf "$out"
cd "$root"
# snakemake TARGET...: --config takes every word after it, so the targets come first.
smk() {
  snakemake "$@" -s workflow/Snakefile --configfile workflow/config/ci.yaml --cores "$(semslam_jobs)" --quiet \
    --config "bin=$bin" "out=$out" "baseline=$baseline_dir/compare_table.json"
}
if [[ "$update" == 1 ]]; then
  smk "$out/compare/compare_table.json" "$out/reconstruction_compare/compare_table.json" \
    "$out/objects_compare/compare_table.json"
  mkdir -p "$baseline_dir"
  cp "$out/compare/compare_table.json" "$out/compare/compare.md" "$baseline_dir/"
  for kind in reconstruction objects; do
    cp "$out/${kind}_compare/compare_table.json" "$baseline_dir/${kind}_compare_table.json"
    cp "$out/${kind}_compare/compare.md" "$baseline_dir/${kind}_compare.md"
  done
  echo "[ci_study] baseline updated: $baseline_dir ($(($(date +%s) - start)) s)"
  exit 0
fi
smk "$out/compare/compare_table.json"
if ! smk "$out/gate/regression_table.json"; then
  echo "[ci_study] FAILED: a regression gate (lines above; $out/logs/*gate.log)" >&2
  exit 4
fi
echo "[ci_study] passed: $(grep -c '' "$out/compare/compare.csv" 2>/dev/null || echo '?') table lines in $out/compare ($(($(date +%s) - start)) s)"
