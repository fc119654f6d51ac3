#!/usr/bin/env bash
# Configures and builds sleipnir into ./build (Release, Ninja). Extra arguments go to CMake's configure step.
set -euo pipefail
cd "$(dirname "$0")/.."
werror=OFF
[ "${CI:-}" = "true" ] && werror=ON
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DSLEIPNIR_WERROR="$werror" "$@" >/dev/null
cmake --build build --parallel "$(nproc)"
