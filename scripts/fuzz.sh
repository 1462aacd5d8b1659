#!/usr/bin/env bash
# Builds the libFuzzer targets of tests/fuzz/ with clang, ASan and UBSan into build-fuzz/ (only what they need: the
# loaders and the checks are compiled there, instrumented; Debian's libraries are not), then runs each target.
#
#   scripts/fuzz.sh --smoke [target...]          a few seconds each (FUZZ_SMOKE_SECONDS, default 8; seed 1): the
#                                                CI smoke (scripts/test.sh)
#   scripts/fuzz.sh --runs N [target...]         N inputs each (the campaigns of docs/hardening.md: --runs 1000000)
#   scripts/fuzz.sh --merge [target...]          minimises build-fuzz/corpus/<t> + tests/fuzz/corpus/<t> into the
#                                                committed corpus (tests/fuzz/corpus/<t>)
#
# One job at a time (the machine is shared). New inputs go to build-fuzz/corpus/<target>, never into the repository
# unless --merge is asked; a crash leaves its input in build-fuzz/artifacts/ and fails the script. Each target's
# output is in build-fuzz/logs/<target>.log; the last line per target is "target inputs cov ft seconds peak-rss".
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

mode=""
runs=0
targets=()
while [ $# -gt 0 ]; do
  case "$1" in
    --smoke) mode=smoke ;;
    --runs) mode=runs; runs="$2"; shift ;;
    --merge) mode=merge ;;
    -h|--help) sed -n '2,13p' "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1 (expected --smoke, --runs N or --merge)" >&2; exit 2 ;;
    *) targets+=("$1") ;;
  esac
  shift
done
if [ -z "$mode" ]; then
  echo "fuzz.sh: expected --smoke, --runs N or --merge" >&2
  exit 2
fi

all=(scenario start campaign demonstrations_csv demonstrations_mat gmr_model plant_samples state_intake gains
  disturbance_entries)
if [ ${#targets[@]} -eq 0 ]; then
  targets=("${all[@]}")
fi

if ! command -v clang++ >/dev/null; then
  echo "fuzz.sh: clang++ not found: scripts/install-deps.sh installs clang and libclang-rt-14-dev" >&2
  exit 2
fi

launcher=()
command -v ccache >/dev/null && launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
flags="-g -O1 -fno-omit-frame-pointer -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined"
start_build=$(date +%s)
if [ "${FUZZ_NO_BUILD:-0}" != 1 ]; then  # FUZZ_NO_BUILD=1: run the targets as last built
cmake -S . -B build-fuzz -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_FLAGS="$flags" -DCMAKE_CXX_FLAGS_RELEASE="" -DPMA_FUZZ=ON -DPMA_BUILD_TESTS=OFF \
  -DPMA_BUILD_BENCHMARKS=OFF "${launcher[@]}" >/dev/null
cmake --build build-fuzz -j2 --target fuzz_targets
fi
echo "fuzz.sh: build $(( $(date +%s) - start_build )) s"

mkdir -p build-fuzz/logs build-fuzz/artifacts
export ASAN_OPTIONS="detect_leaks=1:${ASAN_OPTIONS:-}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:${UBSAN_OPTIONS:-}"
# Per input: 10 s, 2 GB of RSS, no single allocation above 512 MB (bounded memory per input).
common=(-timeout=10 -rss_limit_mb=2048 -malloc_limit_mb=512 -max_len=8192 -print_final_stats=1
  -artifact_prefix="$PWD/build-fuzz/artifacts/")

failed=0
for t in "${targets[@]}"; do
  [ -n "$t" ] || continue
  # Absolute paths: a target that reads scenarios works in its own folder (tests/fuzz/fixtures.hpp).
  exe=$PWD/build-fuzz/tests/fuzz/fuzz_$t
  seeds=$PWD/tests/fuzz/corpus/$t
  work=$PWD/build-fuzz/corpus/$t
  log=$PWD/build-fuzz/logs/$t.log
  mkdir -p "$work"
  if [ "$mode" = merge ]; then
    fresh=$PWD/build-fuzz/merged/$t
    rm -rf "$fresh"
    mkdir -p "$fresh"
    "$exe" -merge=1 "${common[@]}" "$fresh" "$seeds" "$work" >"$log" 2>&1
    rm -f "$seeds"/*
    cp "$fresh"/* "$seeds"/
    echo "fuzz.sh: $t: $(ls "$seeds" | wc -l) inputs kept in $seeds"
    continue
  fi
  # matio (not instrumented) handles a refused allocation itself; scenario/mat_bounds checks a level-5 file's sizes
  # before matio reads it, but a 7.3 file goes to HDF5 unchecked. An allocation above -malloc_limit_mb still fails.
  null_ok=0
  [ "$t" = demonstrations_mat ] && null_ok=1
  if [ "$mode" = smoke ]; then
    budget=(-max_total_time="${FUZZ_SMOKE_SECONDS:-8}" -seed=1)
  else
    budget=(-runs="$runs")
  fi
  start=$(date +%s.%N)
  if ! ASAN_OPTIONS="allocator_may_return_null=$null_ok:$ASAN_OPTIONS" "$exe" "${common[@]}" "${budget[@]}" "$work" \
    "$seeds" >"$log" 2>&1; then
    echo "fuzz.sh: $t FAILED (see $log; the input is in build-fuzz/artifacts/)" >&2
    tail -n 40 "$log" >&2
    failed=1
    continue
  fi
  seconds=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
  # The figures: libFuzzer's last status line (#N ... cov: edges ft: features) and its final stats.
  status=$(grep -E '^#[0-9]+.* cov: [0-9]+ ft: [0-9]+' "$log" | tail -n 1 || true)
  inputs=$(grep -oE 'stat::number_of_executed_units: +[0-9]+' "$log" | grep -oE '[0-9]+$' || true)
  rss=$(grep -oE 'stat::peak_rss_mb: +[0-9]+' "$log" | grep -oE '[0-9]+$' || true)
  cov=$(echo "$status" | grep -oE 'cov: [0-9]+' | grep -oE '[0-9]+' || true)
  ft=$(echo "$status" | grep -oE 'ft: [0-9]+' | grep -oE '[0-9]+' || true)
  printf 'fuzz.sh: %-20s inputs %9s  cov %5s  ft %6s  %7.1f s  peak rss %s MB\n' "$t" "$inputs" "$cov" "$ft" \
    "$seconds" "$rss"
done
exit $failed
