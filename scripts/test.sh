#!/usr/bin/env bash
# Quick start 2: install what is needed, build, and run the whole test suite.
# Arguments go to ctest (e.g. -L navigation, -R Rddf).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
cd build
# No retries: every test is deterministic (the OMPL fallback plans on an iteration cap with seeded
# sampling, so its path no longer depends on the machine's load).
ctest --output-on-failure --timeout 600 -j "$(nproc)" "$@"
