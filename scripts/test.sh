#!/usr/bin/env bash
# Install, build, and run the whole test suite (unit, regression and end-to-end tests) with ctest.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2 --timeout 600
