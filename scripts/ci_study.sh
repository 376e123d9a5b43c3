#!/usr/bin/env bash
# The CI study: a small methods x sequences run on the project's generator, scored with eval_ate
# and gated against the committed baseline (configs/ci_study/baseline/compare_table.json), so a
# change that makes the odometry worse on these sequences fails CI (.ci/run runs it after the tests).
#   scripts/ci_study.sh                    run and gate (exit 4 naming method, sequence and metric)
#   scripts/ci_study.sh --update-baseline  run and replace the committed baseline by this run's table
# Environment: SEMSLAM_BUILD_DIR (default build/), SEMSLAM_CI_STUDY_OUT (default out/ci_study),
# SEMSLAM_CI_STUDY_MAX_REGRESSION (percent, default 10).
# Sequences (configs/ci_study/README.md says why these): indoor handheld 320x240, 120 frames,
# seed 1 clean and seed 2 with depth and colour noise.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
bin="${SEMSLAM_BUILD_DIR:-$root/build}/bin"
out="${SEMSLAM_CI_STUDY_OUT:-$root/out/ci_study}"
baseline="$root/configs/ci_study/baseline/compare_table.json"
max_regression="${SEMSLAM_CI_STUDY_MAX_REGRESSION:-10}"
update=0
case "${1:-}" in
  "") ;;
  --update-baseline) update=1 ;;
  *) echo "usage: scripts/ci_study.sh [--update-baseline]" >&2; exit 2 ;;
esac
for t in dataset vio_run eval_ate; do
  [[ -x "$bin/$t" ]] || { echo "[ci_study] $bin/$t not found: build first (scripts/build.sh)" >&2; exit 2; }
done
start=$(date +%s)
rm -rf "$out"
mkdir -p "$out"

# sequence name -> generator flags
declare -A sequences=(
  [synth_s1_clean]="--seed 1"
  [synth_s2_noisy]="--seed 2 --depth_noise --color_noise"
)
results=()
for name in $(printf '%s\n' "${!sequences[@]}" | sort); do
  echo "[ci_study] $name: generate, vio_run, eval_ate"
  # shellcheck disable=SC2086
  "$bin/dataset" --quiet synth --out "$out/$name" --frames 120 --width 320 --height 240 ${sequences[$name]}
  "$bin/vio_run" --dataset "$out/$name" --out "$out/vio_$name" --quiet
  "$bin/eval_ate" --gt "$out/$name" --est "$out/vio_$name/trajectory.txt" --names vio_run --sequence "$name" \
    --align se3 --no_plots --out "$out/ate_$name" --quiet
  results+=("$out/ate_$name")
done

if [[ "$update" == 1 ]]; then
  "$bin/eval_ate" --compare "${results[@]}" --out "$out/compare" --quiet
  mkdir -p "$(dirname "$baseline")"
  cp "$out/compare/compare_table.json" "$baseline"
  cp "$out/compare/compare.md" "$(dirname "$baseline")/compare.md"
  echo "[ci_study] baseline updated: $baseline ($(($(date +%s) - start)) s)"
  exit 0
fi
set +e
"$bin/eval_ate" --compare "${results[@]}" --baseline "$baseline" --max_regression "$max_regression" \
  --out "$out/compare" --quiet
rc=$?
set -e
echo "[ci_study] $( ((rc == 0)) && echo passed || echo "FAILED (exit $rc)"): $out/compare ($(($(date +%s) - start)) s)"
exit "$rc"
