#!/usr/bin/env bash
# Builds episode_bench (Release) into build-bench and runs it: steps/s of a full closed-loop episode, the library
# path against a straight loop doing the same mathematics, 5 repetitions reported as aggregates only, then the table
# of ratios library/straight of the median steps/s that the binary prints last. Pinned to CPU 1 when taskset can do
# it, so both runs of a pair see the same core. Extra arguments go to the benchmark (e.g. --benchmark_filter=Linear).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
build=build-bench
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPMA_WERROR=ON -DPMA_BUILD_TESTS=OFF \
  -DPMA_BUILD_BENCHMARKS=ON
cmake --build "$build" -j2 --target episode_bench
pin=()
if command -v taskset >/dev/null 2>&1 && taskset -c 1 true 2>/dev/null; then pin=(taskset -c 1); fi
"${pin[@]}" "$build/bench/episode_bench" --benchmark_repetitions=5 --benchmark_report_aggregates_only=true "$@"
