#!/usr/bin/env bash
# The main job: install, build, then
#   1. `pma run`: the paper's PMA experiment as separate plant, controller and monitor processes over DDS
#      (lockstep, shared memory only), writing out/dds/03_pma_reference_1/;
#   2. `pma simulate --all`: all of the paper's experiments in-process, with their ISE table and plots;
#   3. `pma optimize scenarios/campaigns/paper_tuning.yaml`: the tuning campaign (9 studies: every algorithm on the
#      paper's PMA scenario) over local `pma worker` processes, stored in out/campaign/paper_tuning_campaign/
#      (a second run resumes it: nothing stored is redone, the report is printed again).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/build.sh
./build/app/pma run --out out/dds
./build/app/pma simulate --all --out out/simulate
if [[ -e out/campaign/paper_tuning_campaign/campaign.sqlite ]]; then
  ./build/app/pma optimize --resume out/campaign/paper_tuning_campaign
else
  ./build/app/pma optimize scenarios/campaigns/paper_tuning.yaml --out out/campaign
fi
echo "outputs (trajectory.csv, summary.json, time.png, phase.png per run; runs.csv): $(pwd)/out"
