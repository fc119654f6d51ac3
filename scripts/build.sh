#!/usr/bin/env bash
# Configures and builds sleipnir into ./build (Release, Ninja). Extra arguments go to CMake's configure step.
# SLEIPNIR_TARGETS="sleipnir" builds only those targets (scripts/run-sim.sh: the program, not the tests).
set -euo pipefail
cd "$(dirname "$0")/.."
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
launcher=()
# A compiler cache, when the machine has one, makes rebuilds after a pull or a branch switch quick.
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache -DCMAKE_C_COMPILER_LAUNCHER=ccache)
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DSLEIPNIR_WERROR="$werror" "${launcher[@]}" "$@" >/dev/null
targets=()
for t in ${SLEIPNIR_TARGETS:-}; do targets+=(--target "$t"); done
cmake --build build --parallel "$(nproc)" "${targets[@]}"
