#!/usr/bin/env bash
# Installs the npm packages the tests compare against (tools/*/package-lock.json), exactly as
# locked: tools/dbc-check holds candied, an independent DBC reader; tools/foxglove-check holds
# @mcap/core (an MCAP reader), @foxglove/ws-protocol and ws (a Foxglove WebSocket client) and
# @foxglove/schemas. Skipped where every locked package is installed at its locked version.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v npm >/dev/null; then
  echo "install-node-deps: npm not found; the cross-check tests that need it will skip" >&2
  exit 0
fi
# Whether each direct dependency in DIR's lock file is installed at the locked version.
installed_as_locked() {
  node -e '
    const dir = process.argv[1];
    const lock = require(`./${dir}/package-lock.json`);
    for (const name of Object.keys(lock.packages[""].dependencies || {})) {
      let have;
      try { have = require(`./${dir}/node_modules/${name}/package.json`).version; } catch (e) { process.exit(1); }
      if (have !== lock.packages[`node_modules/${name}`].version) process.exit(1);
    }' "$1" 2>/dev/null
}
for dir in tools/dbc-check tools/foxglove-check; do
  if [ ! -f "$dir/node_modules/.package-lock.json" ] || ! installed_as_locked "$dir"; then
    echo "install-node-deps: npm ci in $dir"
    if ! (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error); then
      echo "install-node-deps: npm ci failed in $dir; the tests that need it will skip and say so" >&2
    fi
  fi
done
