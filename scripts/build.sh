#!/usr/bin/env bash
# Configures and builds semslam (Release) into ${SEMSLAM_BUILD_DIR:-build}.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${SEMSLAM_BUILD_DIR:-$root/build}"
jobs="${SEMSLAM_JOBS:-$(nproc)}"
# Ninja where installed (scripts/deps.txt lists ninja-build), for a new build dir only (an existing
# one keeps its generator): it compiles a library's sources while the libraries it links are still
# being built, where Make finishes each target first, which serialises the unity batches layer by layer.
generator=()
if [[ ! -f "$build/CMakeCache.txt" ]] && command -v ninja >/dev/null; then generator=(-G Ninja); fi
cmake -S "$root" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release
cmake --build "$build" -j "$jobs"
