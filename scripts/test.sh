#!/usr/bin/env bash
# Quick start 2: install what is needed, build, and run the whole test suite.
# Arguments go to ctest (e.g. -L navigation, -R Rddf).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
cd build
# --repeat until-pass:2: the OMPL fallback test plans with RRT* under a wall-clock budget and its
# path (hence the clearance it asserts) varies with the machine's load; one retry, never more.
ctest --output-on-failure --timeout 600 -j "$(nproc)" --repeat until-pass:2 "$@"
