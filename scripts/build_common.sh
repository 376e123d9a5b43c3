# Sourced by scripts/build.sh, sanitize.sh, fuzz.sh and test.sh: what they decide alike.
#   semslam_jobs              parallel jobs: $SEMSLAM_JOBS, else the core count capped by memory
#                             (a unity batch of libs/vio takes ~2 GB to compile; 2.5 GB per job
#                             keeps a machine whose nproc shows more cores than its memory can
#                             feed from running out of memory).
#   semslam_generator_args D  prints "-G Ninja" for a new build dir D when ninja is installed
#                             (scripts/deps.txt lists ninja-build); an existing dir keeps its
#                             generator. Ninja compiles a library's sources while the libraries it
#                             links are still being built, where Make finishes each target first and
#                             so runs the unity batches one layer at a time.
semslam_jobs() {
  if [[ -n "${SEMSLAM_JOBS:-}" ]]; then
    echo "$SEMSLAM_JOBS"
    return
  fi
  local cores mem_kb by_mem
  cores="$(nproc)"
  mem_kb="$(awk '/^MemAvailable:/ {print $2}' /proc/meminfo 2>/dev/null || true)"
  if [[ -n "$mem_kb" ]]; then
    by_mem=$((mem_kb / (2500 * 1024)))
    ((by_mem < 1)) && by_mem=1
    ((by_mem < cores)) && cores="$by_mem"
  fi
  echo "$cores"
}

semslam_generator_args() {
  if [[ ! -f "$1/CMakeCache.txt" ]] && command -v ninja >/dev/null; then echo "-G Ninja"; fi
}
