#!/usr/bin/env bash
# Builds the libFuzzer targets of fuzz/ (clang-14, ASan + UBSan) and runs each for SECONDS.
# Usage: scripts/fuzz.sh [SECONDS]     (default 60 per target)
# Environment:
#   SEMSLAM_FUZZ_BUILD_DIR  build dir (default build-fuzz/; .ci/run shares build-asan/ with
#                           scripts/sanitize.sh, whose configuration is the same)
#   SEMSLAM_FUZZ_TARGETS    space-separated subset of targets (default: all, BUILD/fuzz/targets.txt)
#   SEMSLAM_FUZZ_PARALLEL   targets fuzzed at once (default 1; CI uses the core count)
#   SEMSLAM_FUZZ_TIMEOUT_S  per-input timeout (default 10 s: a slow input is a bug too)
# Each target fuzzes a copy of fuzz/corpus/<target>/ + fuzz/regressions/<target>/ in
# BUILD/fuzz-work/<target>/ (the repository's corpus never changes) with -rss_limit_mb=2048,
# -malloc_limit_mb=2048 and its dictionary. Prints per target the executions, the coverage (cov:,
# ft: of libFuzzer's last stats line) and the crash inputs; exits 1 on any crash, leak, timeout,
# out-of-memory or sanitizer report, naming the saved input.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
[[ "$seconds" =~ ^[0-9]+$ && "$seconds" -gt 0 ]] || { echo "usage: scripts/fuzz.sh [SECONDS > 0]" >&2; exit 2; }
build="${SEMSLAM_FUZZ_BUILD_DIR:-$root/build-fuzz}"
source "$root/scripts/build_common.sh"
jobs="$(semslam_jobs)"
parallel="${SEMSLAM_FUZZ_PARALLEL:-1}"
timeout_s="${SEMSLAM_FUZZ_TIMEOUT_S:-10}"
"$root/scripts/install_deps.sh"
cxx="${SEMSLAM_CLANG_CXX:-clang++-14}"
command -v "$cxx" >/dev/null || { echo "[fuzz] $cxx not found (scripts/deps.txt lists clang-14)" >&2; exit 2; }

start=$(date +%s)
mkdir -p "$build"
read -r -a generator <<<"$(semslam_generator_args "$build")"
cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_COMPILER="$cxx" \
  -DSEMSLAM_FUZZ=ON -DSEMSLAM_BUILD_BENCHMARKS=OFF >"$build/configure.log" 2>&1 ||
  { cat "$build/configure.log"; exit 1; }
mapfile -t all_targets < <(awk 'NF' "$build/fuzz/targets.txt")
read -r -a targets <<<"${SEMSLAM_FUZZ_TARGETS:-${all_targets[*]}}"
cmake --build "$build" -j "$jobs" --target $(printf 'fuzz_%s ' "${targets[@]}")
echo "[fuzz] build: $(($(date +%s) - start)) s; ${#targets[@]} targets, ${seconds} s each, ${parallel} at once"

work="$build/fuzz-work"
mkdir -p "$work"
export ASAN_OPTIONS="${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1}"
symbolizer=/usr/lib/llvm-14/bin/llvm-symbolizer
[[ -x "$symbolizer" ]] && export ASAN_SYMBOLIZER_PATH="${ASAN_SYMBOLIZER_PATH:-$symbolizer}"
export UBSAN_OPTIONS="${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}"

dict_for() {
  case "$1" in
    ply) echo ply ;;
    calibration_yaml | model_config | config_loader | dataset_euroc) echo yaml ;;
    *) echo text_numbers ;;
  esac
}

# Fuzzes one target; writes $dir/log and $dir/rc.
run_target() {
  local t="$1" dir="$work/$1"
  rm -rf "$dir"
  # Scratch files of the readers: in memory when /dev/shm is there (3-4x the executions of a disk).
  local tmp="$dir/tmp"
  [[ -w /dev/shm ]] && tmp="/dev/shm/semslam-fuzz.$$.$t"
  mkdir -p "$dir/corpus" "$dir/artifacts" "$tmp"
  cp "$root/fuzz/corpus/$t/"* "$dir/corpus/"
  if [[ -d "$root/fuzz/regressions/$t" ]]; then cp "$root/fuzz/regressions/$t/"* "$dir/corpus/" 2>/dev/null || true; fi
  local dict="$root/fuzz/dict/$(dict_for "$t").dict"
  local rc=0
  SEMSLAM_FUZZ_TMP="$tmp" "$build/fuzz/fuzz_$t" -max_total_time="$seconds" -rss_limit_mb=2048 \
    -malloc_limit_mb=2048 -timeout="$timeout_s" -print_final_stats=1 -dict="$dict" \
    -artifact_prefix="$dir/artifacts/" "$dir/corpus" >"$dir/log" 2>&1 || rc=$?
  echo "$rc" >"$dir/rc"
  rm -rf "$tmp"
}

for t in "${targets[@]}"; do
  run_target "$t" &
  while [[ $(jobs -rp | wc -l) -ge "$parallel" ]]; do wait -n || true; done
done
wait || true

failed=0
printf '[fuzz] %-24s %12s %8s %8s %8s  %s\n' target executions cov ft corpus result
for t in "${targets[@]}"; do
  dir="$work/$t"
  rc="$(cat "$dir/rc" 2>/dev/null || echo 1)"
  execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$dir/log" | tail -1)"
  stats="$(grep -E '^#[0-9]+.*cov: ' "$dir/log" | tail -1 || true)"
  cov="$(sed -n 's/.* cov: \([0-9]*\).*/\1/p' <<<"$stats")"
  ft="$(sed -n 's/.* ft: \([0-9]*\).*/\1/p' <<<"$stats")"
  corp="$(sed -n 's/.* corp: \([0-9]*\).*/\1/p' <<<"$stats")"
  mapfile -t crashes < <(find "$dir/artifacts" -type f ! -name 'slow-unit-*' | sort)
  result=ok
  if [[ "$rc" != 0 || ${#crashes[@]} -gt 0 ]] || grep -qE 'ERROR: (AddressSanitizer|LeakSanitizer|libFuzzer)|runtime error:' "$dir/log"; then
    result="FAILED (exit $rc)"
    failed=1
  fi
  printf '[fuzz] %-24s %12s %8s %8s %8s  %s\n' "$t" "${execs:-?}" "${cov:-?}" "${ft:-?}" "${corp:-?}" "$result"
  if [[ "$result" != ok ]]; then
    grep -m1 -E 'ERROR: |runtime error:|contract violated|terminate called|==ERROR' "$dir/log" | sed 's/^/[fuzz]     /' || true
    grep -m3 -E '^ +#[0-9]+ .* in semslam' "$dir/log" | sed 's/^/[fuzz]     /' || true
    for c in "${crashes[@]}"; do echo "[fuzz]     input: $c"; done
    echo "[fuzz]     log: $dir/log"
  fi
done
echo "[fuzz] total: $(($(date +%s) - start)) s"
if [[ "$failed" != 0 ]]; then
  echo "[fuzz] FAILED: reproduce with $build/fuzz/fuzz_<target> <input>; add the input to fuzz/regressions/<target>/ with the fix" >&2
  exit 1
fi
