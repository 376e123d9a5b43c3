#!/usr/bin/env bash
# One command: install what is missing, build, run the whole CTest suite.
# Real-data tests (label "realdata") read ../shared/data and skip with a reason when it is absent.
# scripts/test.sh --sanitize [ctest args]: the ASan + UBSan build and tests instead (scripts/sanitize.sh).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
if [[ "${1:-}" == "--sanitize" ]]; then
  shift
  exec "$root/scripts/sanitize.sh" "$@"
fi
build="${SEMSLAM_BUILD_DIR:-$root/build}"
"$root/scripts/install_deps.sh"
"$root/scripts/build.sh"
source "$root/scripts/build_common.sh"
cd "$build"
set +e
ctest --output-on-failure -j "$(semslam_jobs)" --timeout 900 2>&1 | tee ctest.log
rc=${PIPESTATUS[0]}
set -e
echo "[test] $(grep -E 'tests passed|tests failed' ctest.log | tail -1)"
exit "$rc"
