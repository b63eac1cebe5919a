#!/bin/sh
# Installs the npm packages of tests/npm (MCAP and omgidl readers we did not write) into
# tests/npm/node_modules. Idempotent: `npm ci` with a lock file, else `npm install`;
# nothing happens when node_modules is already up to date with the lock file.
set -eu
dir=$(cd "$(dirname "$0")/../tests/npm" && pwd)
if ! command -v npm >/dev/null 2>&1; then
  echo "setup_npm: npm not found (apt-get install npm); the npm MCAP check will be skipped" >&2
  exit 0
fi
cd "$dir"
if [ -f package-lock.json ]; then
  # npm writes node_modules/.package-lock.json on every install: newer means up to date.
  if [ -f node_modules/.package-lock.json ] && [ node_modules/.package-lock.json -nt package-lock.json ] && [ node_modules/.package-lock.json -nt package.json ]; then
    exit 0
  fi
  npm ci --no-audit --no-fund
else
  npm install --no-audit --no-fund
fi
