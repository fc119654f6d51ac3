#!/usr/bin/env bash
# Quick start 1: install what is needed, build, and run the main job (the site-visit trial in
# simulation on the shipped defaults). Arguments go to `sleipnir sim`.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
scripts/build.sh
exec build/bin/sleipnir sim "$@"
