#!/usr/bin/env bash
# The main job: install, build, then run the paper's experiments in-process and write their outputs to out/.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/build.sh
./build/app/pma simulate --all --out out
echo "outputs (CSV, summary.json, time.png, phase.png per scenario): $(pwd)/out"
