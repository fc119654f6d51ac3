#!/usr/bin/env bash
# Builds the libFuzzer targets (fuzz/*_fuzz.cpp) with clang, ASan and UBSan into build-fuzz/ and
# runs each for a fixed time budget. A crash leaves its input in fuzz-out/<target>/ and fails the run.
#   scripts/fuzz.sh                 # every target, 60 s each
#   scripts/fuzz.sh 300 nmea_fuzz   # one target, 5 minutes
# Seeds: fuzz/seeds/<target>/ if present; the corpus grows in build-fuzz/corpus/<target>/.
set -euo pipefail
cd "$(dirname "$0")/.."
budget="${1:-60}"
[ "$#" -gt 0 ] && shift
targets=("$@")
if [ "${#targets[@]}" -eq 0 ]; then
  for f in fuzz/*_fuzz.cpp; do targets+=("$(basename "$f" .cpp)"); done
fi
command -v clang++ >/dev/null || { echo "fuzz: clang++ not found (scripts/install-deps.sh installs it)" >&2; exit 1; }
CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSLEIPNIR_BUILD_FUZZ=ON \
  -DSLEIPNIR_BUILD_TESTS=OFF -DSLEIPNIR_BUILD_BENCH=OFF -DSLEIPNIR_WERROR=OFF >/dev/null
cmake --build build-fuzz --parallel "${FUZZ_JOBS:-2}" --target "${targets[@]}"
status=0
for t in "${targets[@]}"; do
  corpus="build-fuzz/corpus/$t"
  mkdir -p "$corpus" "fuzz-out/$t"
  seeds=()
  [ -d "fuzz/seeds/$t" ] && seeds+=("fuzz/seeds/$t")
  echo "fuzz: $t for ${budget}s"
  if ! "build-fuzz/fuzz/$t" -max_total_time="$budget" -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="fuzz-out/$t/" "$corpus" "${seeds[@]}" 2>"fuzz-out/$t/log.txt"; then
    echo "fuzz: $t FAILED, see fuzz-out/$t/" >&2
    status=1
  fi
  grep -E "stat::number_of_executed_units|stat::peak_rss_mb" "fuzz-out/$t/log.txt" | sed "s/^/fuzz: $t /" || true
done
exit "$status"
