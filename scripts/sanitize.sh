#!/usr/bin/env bash
# Builds the test suites with sanitizers, each in its own build folder, and runs them:
#   scripts/sanitize.sh asan [FOLDER...]   AddressSanitizer + UndefinedBehaviorSanitizer (build-asan/)
#   scripts/sanitize.sh tsan [FOLDER...]   ThreadSanitizer (build-tsan/)
#   scripts/sanitize.sh                    both, over their default folders
# FOLDER is a test folder (tests/FOLDER -> FOLDER_tests: core drivers control vehicle ...); the
# default for asan is every folder, for tsan the ones whose code runs threads (the camera worker
# in vehicle, the campaign pool in eval, the slcan and pty tests' peers in drivers and sim, the
# parallel stereo matchers in perception). Every finding stops the test that hit it
# (-fno-sanitize-recover=all, halt_on_error) and fails the run with the sanitizer's report in
# ctest's output. Suppressions, each with its reason, are in scripts/sanitizers/.
# Extra ctest arguments: SANITIZE_CTEST_ARGS="-R Slcan". Build jobs: SANITIZE_JOBS (default: nproc).
set -euo pipefail
cd "$(dirname "$0")/.."
kinds=("${1:-all}")
[ "$#" -gt 0 ] && shift
[ "${kinds[0]}" = all ] && kinds=(asan tsan)
jobs="${SANITIZE_JOBS:-$(nproc)}"
launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)

status=0
for kind in "${kinds[@]}"; do
  case "$kind" in
    asan) flags="address,undefined" folders=("$@") ;;
    tsan) flags="thread" folders=("$@")
          [ "${#folders[@]}" -eq 0 ] && folders=(drivers vehicle eval sim perception) ;;
    *) echo "sanitize: unknown sanitizer '$kind': use asan, tsan or all" >&2; exit 2 ;;
  esac
  dir="build-$kind"
  start=$(date +%s)
  # RelWithDebInfo: optimised as the vehicle runs (timing-sensitive tests stay meaningful), with
  # line numbers in the reports.
  cmake -S . -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DSLEIPNIR_SANITIZE="$flags" \
    -DSLEIPNIR_BUILD_BENCH=OFF -DSLEIPNIR_WERROR=ON "${launcher[@]}" >/dev/null
  targets=()
  regex=()
  for f in "${folders[@]}"; do
    [ -d "tests/$f" ] || { echo "sanitize: no test folder tests/$f" >&2; exit 2; }
    targets+=("${f}_tests")
    [ "$f" = apps ] && targets+=(sleipnir sleipnir-vehicle)
    [ "$f" = eval ] && targets+=(sleipnir)  # the Slurm campaign test runs the program
  done
  if [ "${#targets[@]}" -gt 0 ]; then
    cmake --build "$dir" --parallel "$jobs" --target "${targets[@]}"
    regex=(-L "^($(IFS='|'; echo "${folders[*]}"))\$")
  else
    cmake --build "$dir" --parallel "$jobs"
  fi
  built=$(date +%s)
  export ASAN_OPTIONS="detect_leaks=1:abort_on_error=1:strict_string_checks=1:detect_stack_use_after_return=1"
  export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1:suppressions=$PWD/scripts/sanitizers/ubsan.supp"
  export LSAN_OPTIONS="suppressions=$PWD/scripts/sanitizers/lsan.supp:print_suppressions=0"
  export TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$PWD/scripts/sanitizers/tsan.supp"
  # shellcheck disable=SC2086
  if ! ctest --test-dir "$dir" --output-on-failure --timeout 1200 -j "${CTEST_JOBS:-2}" "${regex[@]}" ${SANITIZE_CTEST_ARGS:-}; then
    echo "sanitize: $kind FAILED (the reports are above)" >&2
    status=1
  fi
  echo "sanitize: $kind: built in $((built - start)) s, tests ran in $(($(date +%s) - built)) s"
done
exit "$status"
