#!/usr/bin/env bash
# Runs the whole test suite (build/, as scripts/test.sh builds it) RUNS times in a row with LOADS
# busy CPU loops beside it, the way CI and a vehicle's computer are busy. Every run must pass: a
# test that waits on real time has to hold when the machine is slow (no retries anywhere).
#   scripts/test-under-load.sh            # 3 runs, 2 busy loops, ctest -j2
#   scripts/test-under-load.sh 1 4 -R DriveBench   # 1 run, 4 loops, extra arguments go to ctest
# The loads are plain shell busy loops (nothing to install); they end with the script.
set -euo pipefail
cd "$(dirname "$0")/.."
runs="${1:-3}"
loads="${2:-2}"
[ "$#" -gt 0 ] && shift
[ "$#" -gt 0 ] && shift
if ! [[ "$runs" =~ ^[0-9]+$ ]] || [ "$runs" -eq 0 ]; then
  echo "test-under-load: RUNS must be a whole number above zero, not '$runs'" >&2
  echo "usage: scripts/test-under-load.sh [RUNS (3)] [LOADS (2)] [ctest arguments...]" >&2
  exit 2
fi
if ! [[ "$loads" =~ ^[0-9]+$ ]]; then
  echo "test-under-load: LOADS must be a whole number, not '$loads'" >&2
  echo "usage: scripts/test-under-load.sh [RUNS (3)] [LOADS (2)] [ctest arguments...]" >&2
  exit 2
fi
[ -d build ] || { echo "test-under-load: no build/ here; run scripts/build.sh first" >&2; exit 2; }

pids=()
stop_loads() { for p in "${pids[@]}"; do kill "$p" 2>/dev/null || true; done; }
trap stop_loads EXIT
for ((i = 0; i < loads; i++)); do
  ( while :; do :; done ) &
  pids+=("$!")
done

for ((r = 1; r <= runs; r++)); do
  start=$(date +%s)
  echo "test-under-load: run $r of $runs with $loads busy loops (load average $(cut -d' ' -f1 /proc/loadavg))"
  if ! ctest --test-dir build --output-on-failure --timeout 600 -j "${CTEST_JOBS:-2}" "$@"; then
    echo "test-under-load: run $r of $runs FAILED" >&2
    exit 1
  fi
  echo "test-under-load: run $r passed in $(($(date +%s) - start)) s (load average $(cut -d' ' -f1 /proc/loadavg))"
done
echo "test-under-load: $runs runs in a row passed"
