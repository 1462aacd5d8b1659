#!/usr/bin/env bash
# The main job: install, build, then
#   1. `pma run`: the paper's PMA experiment as separate plant, controller and monitor processes over DDS
#      (lockstep, shared memory only), writing out/dds/03_pma_reference_1/;
#   2. `pma simulate --all`: all of the paper's experiments in-process, with their ISE table and plots.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/build.sh
./build/app/pma run --out out/dds
./build/app/pma simulate --all --out out/simulate
echo "outputs (trajectory.csv, summary.json, time.png, phase.png per run; runs.csv): $(pwd)/out"
