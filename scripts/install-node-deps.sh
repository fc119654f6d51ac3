#!/usr/bin/env bash
# Installs the npm packages the tests compare against (tools/*/package-lock.json), exactly as
# locked: tools/dbc-check holds candied, an independent DBC reader. Skipped when already present.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! command -v npm >/dev/null; then
  echo "install-node-deps: npm not found; the DBC cross-check test will skip" >&2
  exit 0
fi
for dir in tools/dbc-check; do
  if [ ! -f "$dir/node_modules/.package-lock.json" ] || ! cmp -s <(node -e "console.log(require('./$dir/package-lock.json').packages['node_modules/candied'].version)") <(node -e "console.log(require('./$dir/node_modules/candied/package.json').version)" 2>/dev/null); then
    echo "install-node-deps: npm ci in $dir"
    if ! (cd "$dir" && npm ci --no-audit --no-fund --loglevel=error); then
      echo "install-node-deps: npm ci failed in $dir; the tests that need it will skip and say so" >&2
    fi
  fi
done
