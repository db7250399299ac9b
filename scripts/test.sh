#!/usr/bin/env bash
# Builds everything (installing missing packages first) and runs every test with ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/setup.sh
cd build
exec ctest --output-on-failure -j "$(nproc)" "$@"
