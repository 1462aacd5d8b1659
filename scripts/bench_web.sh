#!/usr/bin/env bash
# What the web view costs the run it watches: a lockstep run recorded by `pma monitor` without the web view, then
# by `pma monitor --http` with 3 headless Chromium pages drawing it live, alternating, REPS times (bench/web_cost.py;
# domain 207, shared memory and loopback only). Target: the lockstep step grows by less than 5 %.
# Environment: BENCH_REPS (3), BENCH_BROWSERS (3), BENCH_CLIENTS (browser, or sse: the streams read without
# drawing, which isolates the monitor's own cost), BUILD (build-bench: configured and built here if it has no pma).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build=${BUILD:-build-bench}
if [ ! -x "$build/app/pma" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPMA_WERROR=ON -DPMA_BUILD_TESTS=OFF >/dev/null
  cmake --build "$build" -j2 --target pma
fi
unset FASTRTPS_DEFAULT_PROFILES_FILE
export SKIP_DEFAULT_XML_FILE=1
# Debian's Python, which has python3-selenium (a python3 earlier on PATH may not).
exec /usr/bin/python3 bench/web_cost.py --pma "$build/app/pma" --reps "${BENCH_REPS:-3}" \
  --browsers "${BENCH_BROWSERS:-3}" --clients "${BENCH_CLIENTS:-browser}" --work "$build/webbench"
