#!/usr/bin/env bash
# Configures and builds semslam (Release) into ${SEMSLAM_BUILD_DIR:-build}.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SEMSLAM_BUILD_DIR:-$root/build}"
source "$root/scripts/build_common.sh"
jobs="$(semslam_jobs)"
read -r -a generator <<<"$(semslam_generator_args "$build")"
cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$jobs"
