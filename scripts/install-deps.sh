#!/usr/bin/env bash
# Installs everything sleipnir needs to build, run and test, from Debian 12's archive only.
# Idempotent: packages already present are left alone. Runs apt-get as root, or through sudo.
#   --program: only what building and running the program needs (scripts/run-sim.sh): not the
#              independent peers the tests compare against (Python, Node.js and its npm packages,
#              can-utils) nor the fuzzing toolchain.
set -euo pipefail

program_only=0
for a in "$@"; do
  case "$a" in
    --program) program_only=1 ;;
    *) echo "install-deps: unknown option '$a' (expected --program)" >&2; exit 2 ;;
  esac
done

packages=(
  # toolchain
  build-essential cmake ninja-build pkg-config git
  # libraries the code links
  libeigen3-dev libopencv-dev libgeographiclib-dev libserial-dev libompl-dev
  libboost-serialization-dev libboost-filesystem-dev libboost-system-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libfmt-dev libspdlog-dev
  # Boost.Math (header-only: the campaign's exact Poisson bounds)
  libboost-dev
  # tests and benchmarks
  # Boost.Beast and Asio (headers) for the live view; tinyxml2 reads GPX and KML routes
  libboost-dev libtinyxml2-dev
  # tests and benchmarks (small; the configure step looks for them)
  libgtest-dev libgmock-dev libbenchmark-dev
)
checks=(
  # independent peers the tests compare against (CAN logs, python-can, OpenCV from Python)
  can-utils python3 python3-can python3-numpy python3-opencv python3-serial
  # Node.js runs the independent npm peers: candied (DBC), @mcap/core and @foxglove/ws-protocol
  # (scripts/install-node-deps.sh)
  nodejs
  # a one-node Slurm cluster for the campaign test (scripts/campaign-slurm.sh)
  slurm-wlm munge
  # fuzzing (libFuzzer with sanitizers)
  clang libclang-rt-14-dev
)
[ "$program_only" -eq 1 ] || packages+=("${checks[@]}")

# Debian 12's nodejs has no npm of its own: the npm package installs candied (scripts/install-node-deps.sh).
# A Node.js that brings its own npm (NodeSource's nodejs declares Conflicts: npm) needs no package.
command -v npm >/dev/null || packages+=(npm)

if [ "$(id -u)" -eq 0 ]; then sudo=""; else sudo="sudo"; fi

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

# npm packages the tests compare against (candied, @mcap/core, @foxglove/ws-protocol), from their lock files
[ "$program_only" -eq 1 ] || "$(dirname "$0")/install-node-deps.sh"

if [ "${#missing[@]}" -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${#missing[@]} packages: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"

# again, now that apt may have brought Node.js
[ "$program_only" -eq 1 ] || "$(dirname "$0")/install-node-deps.sh"
