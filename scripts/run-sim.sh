#!/usr/bin/env bash
# Quick start 1: install what the program needs, build the program alone, and run the main job
# (the site-visit trial in simulation on the shipped defaults). The test suite, the benchmarks and
# the peers the tests compare against (Node.js packages, Python modules) are scripts/test.sh's.
# Arguments go to `sleipnir sim`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh --program
SLEIPNIR_TARGETS=sleipnir scripts/build.sh
exec build/bin/sleipnir sim "$@"
