#!/usr/bin/env bash
# ASan + UBSan build of the libraries, tools, unit tests and fuzz targets (clang-14, one build
# dir shared with scripts/fuzz.sh: ${SEMSLAM_ASAN_BUILD_DIR:-build-asan}), then ctest there.
#   -fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer -O1 -gline-tables-only (test sources -O0)
#   (cmake/SemslamSanitizers.cmake, SEMSLAM_FUZZ=ON: the libraries also carry libFuzzer's
#   coverage instrumentation, so scripts/fuzz.sh reuses every object).
# Excluded from the test run (each with its reason):
#   label realdata  the real-data tests (fuse_tsdf / vio / eval on ../shared/data) run 3-10x slower
#                   under ASan and would take most of CI's budget; SEMSLAM_SANITIZE_REALDATA=1 runs them.
#   label lint      source scanners (Python), nothing a sanitizer can see.
#   label no_sanitize tests that cannot hold under a sanitizer by design: ASan reserves terabytes
#                   of virtual memory, so a test that runs a tool under `ulimit -v` must carry it.
#   benchmarks      not built (SEMSLAM_BUILD_BENCHMARKS=OFF).
#   EXCLUDED        tests that cannot hold in this build for a reason that is not a sanitizer
#                   report, each with its reason (see below).
# Usage: scripts/sanitize.sh [extra ctest args...]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SEMSLAM_ASAN_BUILD_DIR:-$root/build-asan}"
source "$root/scripts/build_common.sh"
jobs="$(semslam_jobs)"

# ---- EXCLUDED: one ctest regex per line, each with its reason. ----
EXCLUDED=(
  # Not a sanitizer report: clang-14 -O1 rounds Sim3d::Exp 2.3e-12 away where the test allows
  # 2.0e-12 (1e-12 relative); the Release build (GCC) runs and passes it in scripts/test.sh.
  'Sim3d\.ExpLogAndGroupAxioms'
  # Not a sanitizer report: the test compares PatchMatch depth from a dataset and from its COLMAP
  # round trip (poses through text, last bits differ), whose search diverges chaotically on a few
  # pixels; the 98 % agreement is the Release (GCC -O3) build's, clang-14 -O1 gives 97.9 % (the
  # 2026-12-25 CI run). The Release build runs and passes it in scripts/test.sh; the COLMAP model
  # readers it goes through are fuzzed under this build (fuzz targets colmap_text, colmap_binary).
  'MvsDepthCli\.ColmapWorkspaceFromDatasetConvertGivesTheDatasetsDepth'
  # Sequence-level like the vio tests left out above (rendered frames, ORB on every keyframe, a
  # vocabulary query per keyframe): 160-254 s each under ASan against 1-3 s in Release, where
  # scripts/test.sh runs them. vio_loop_closure_test's vocabulary reader (bounded parsing) and
  # pose-graph tests stay here.
  'LoopDetector\.AcceptsTheRevisitWithItsTruePose'
  'LoopDetector\.NoLoopWithoutRevisits'
  'LoopDatabase\.RetrievesTheKeyframeOfTheSameView'
  'LoopDetector\.RelocalizesANewSegmentAgainstRecentKeyframes'
)

"$root/scripts/install_deps.sh"
cxx="${SEMSLAM_CLANG_CXX:-clang++-14}"
command -v "$cxx" >/dev/null || { echo "[sanitize] $cxx not found (scripts/deps.txt lists clang-14)" >&2; exit 2; }

start=$(date +%s)
mkdir -p "$build"
read -r -a generator <<<"$(semslam_generator_args "$build")"
cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$cxx" \
  -DSEMSLAM_FUZZ=ON -DSEMSLAM_BUILD_BENCHMARKS=OFF >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
# What is built and run (the CI budget of 40 min on 2 cores holds a Release build + the whole suite
# and this build): every library, the tools the selected tests run, the unit tests of the layers
# that parse, evaluate and fuse, and every fuzz target. Left out (SEMSLAM_SANITIZE_ALL=1 builds
# and runs everything): the sequence-level vio tests (vio_frontend/odometry/run/synth: minutes of
# tracking each, 10x slower under ASan), the segmentation tests (OpenCV dnn inference), the synth
# rendering tests, and the all-tool CLI suites (bad_input_matrix_test, tool_contract_test), which
# the Release suite of scripts/test.sh runs. Tests of unbuilt binaries carry no label and are not
# selected by -L unit below.
sanitize_targets=(
  core_test io_test io_map_bounds_test datasets_test dataset_tool_test pipeline_test
  eval_association_test eval_alignment_test eval_trajectory_metrics_test eval_ate_cli_test eval_ate_tum_equality_test
  eval_reconstruction_parts_test eval_reconstruction_test eval_completeness_cli_test
  mapping_test octree_test fuse_tsdf_cli_test vio_factors_test vio_marginalization_test vio_imu_test vio_loop_closure_test mvs_test
  eval_object_metrics_test eval_objects_cli_test eval_objects eval_depth_metrics_test
  dataset eval_ate eval_completeness fuse_tsdf mvs_depth
)
while read -r t; do
  [[ -n "$t" ]] && sanitize_targets+=("fuzz_$t" "fuzz_replay_$t")
done <"$build/fuzz/targets.txt"
if [[ "${SEMSLAM_SANITIZE_ALL:-0}" == 1 ]]; then
  cmake --build "$build" -j "$jobs"
else
  cmake --build "$build" -j "$jobs" --target "${sanitize_targets[@]}"
fi
built=$(date +%s)
echo "[sanitize] build: $((built - start)) s"

exclude_labels="lint|no_sanitize"
[[ "${SEMSLAM_SANITIZE_REALDATA:-0}" == 1 ]] || exclude_labels="realdata|$exclude_labels"
exclude_tests=""
if [[ ${#EXCLUDED[@]} -gt 0 ]]; then
  exclude_tests="$(IFS='|'; echo "${EXCLUDED[*]}")"
  echo "[sanitize] excluded (reasons in scripts/sanitize.sh): $exclude_tests"
fi

# halt_on_error / abort_on_error: a report fails the test; detect_leaks: LeakSanitizer at exit.
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
symbolizer=/usr/lib/llvm-14/bin/llvm-symbolizer
[[ -x "$symbolizer" ]] && export ASAN_SYMBOLIZER_PATH="${ASAN_SYMBOLIZER_PATH:-$symbolizer}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"
if [[ -f "$root/scripts/lsan.supp" ]]; then export LSAN_OPTIONS="${LSAN_OPTIONS:-suppressions=$root/scripts/lsan.supp:print_suppressions=0}"; fi

cd "$build"
set +e
ctest --output-on-failure -j "$jobs" --timeout 1800 -L unit -LE "$exclude_labels" ${exclude_tests:+-E "$exclude_tests"} "$@" 2>&1 |
  tee ctest-sanitize.log
rc=${PIPESTATUS[0]}
set -e
echo "[sanitize] tests: $(($(date +%s) - built)) s; $(grep -E 'tests passed|tests failed' ctest-sanitize.log | tail -1)"
exit "$rc"
