#!/usr/bin/env bash
# Install, build, and run the whole test suite (unit, regression and end-to-end tests) with ctest, then the fuzz
# smoke: every fuzz target for a few seconds under ASan and UBSan (scripts/fuzz.sh --smoke, docs/hardening.md).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/build.sh
ctest --test-dir build --output-on-failure -j2 --timeout 600
FUZZ_SMOKE_SECONDS="${FUZZ_SMOKE_SECONDS:-5}" bash scripts/fuzz.sh --smoke
