#!/usr/bin/env bash
# Runs the test suite: setup if needed, configure, build, ctest. Prints ctest's summary.
# Warnings are errors here (LDRN_WERROR=ON); a plain cmake configure leaves them warnings.
# Options: LDRN_TEST_LABELS (ctest -L regex; default excludes 'slow'), BUILD_DIR, JOBS.
set -euo pipefail
cd "$(dirname "$0")/.."
deploy/setup.sh
BUILD_DIR=${BUILD_DIR:-build}
JOBS=${JOBS:-$(nproc)}
# Release (-O3, no debug info): the build a packager makes, so the tests run on it and one build
# serves both (.ci/run); a debugger wants its own RelWithDebInfo or Debug build dir.
cmake -S . -B "$BUILD_DIR" -DCMAKE_BUILD_TYPE=Release -DBUILD_TESTING=ON -DLDRN_WERROR=ON >/dev/null
cmake --build "$BUILD_DIR" -j "$JOBS"
cd "$BUILD_DIR"
if [ -n "${LDRN_TEST_LABELS:-}" ]; then
  ctest --output-on-failure -j "$JOBS" -L "$LDRN_TEST_LABELS"
else
  ctest --output-on-failure -j "$JOBS" -LE slow
fi
