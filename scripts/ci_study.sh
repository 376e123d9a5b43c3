#!/usr/bin/env bash
# The CI study: a small methods x sequences run on the project's generator through the Snakemake
# workflow (workflow/Snakefile, workflow/config/ci.yaml), scored with eval_ate and gated against
# the committed baseline (configs/ci_study/baseline/compare_table.json), so a change that makes the
# odometry worse on these sequences fails CI (.ci/run runs it after the tests).
#   scripts/ci_study.sh                    run and gate (exit 4 naming method, sequence and metric)
#   scripts/ci_study.sh --update-baseline  run and replace the committed baseline by this run's table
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
for t in dataset vio_run eval_ate; do
  [[ -x "$bin/$t" ]] || { echo "[ci_study] $bin/$t not found: build first (scripts/build.sh)" >&2; exit 2; }
done
start=$(date +%s)
rm -rf "$out"
cd "$root"
# snakemake TARGET: --config takes every word after it, so the target comes first.
smk() {
  snakemake "$1" -s workflow/Snakefile --configfile workflow/config/ci.yaml --cores "$(semslam_jobs)" --quiet \
    --config "bin=$bin" "out=$out" "baseline=$baseline_dir/compare_table.json"
}
smk "$out/compare/compare_table.json"
if [[ "$update" == 1 ]]; then
  mkdir -p "$baseline_dir"
  cp "$out/compare/compare_table.json" "$out/compare/compare.md" "$baseline_dir/"
  echo "[ci_study] baseline updated: $baseline_dir ($(($(date +%s) - start)) s)"
  exit 0
fi
if ! smk "$out/gate/regression_table.json"; then
  echo "[ci_study] FAILED: the regression gate (lines above; $out/logs/gate.log)" >&2
  exit 4
fi
echo "[ci_study] passed: $(grep -c '' "$out/compare/compare.csv" 2>/dev/null || echo '?') table lines in $out/compare ($(($(date +%s) - start)) s)"
