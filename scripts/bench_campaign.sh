#!/usr/bin/env bash
# Tuning campaign benchmark (not a test), three parts:
#  1. Quality: bench/tuning_bench: the best ISE of a dense 32^4 log grid over the default box of
#     scenarios/03_pma_reference_1.yaml, then the evaluations each algorithm needs (seeds 1..5, 1000 evaluations)
#     to come within 1% of it, from the paper's gains (1, 20, 100, 0.1) and from (1, 1, 1, 1).
#  2. The machine's own ceiling for two processes: one in-process `pma optimize` alone, then two at once.
#  3. Scaling: the same campaign run by `pma optimize` with 1, 2 and 4 local workers, for each backend; the wall
#     time and evaluations/s `pma optimize` prints (from its start, worker start-up and discovery included), and
#     the speed-up over 1 worker, from the same script run:
#       inproc, 8 studies (multistart_bfo seeds 1..8) x 200 evaluations, h = 2e-5 (150 000 steps, ~3 ms an episode);
#       inproc, the same with the paper's h = 0.01 (300 steps, ~6 us an episode: messaging-bound);
#       dds,    8 studies x 50 evaluations, h = 0.01 (a 300-step lockstep run through a plant and a controller
#               process per worker, over shared memory: CPU-bound, every hop a wake-up of another process), with
#               the local workers pinned (the default with one worker per CPU) and with --no-pin;
#       dds,    8 studies x 50 evaluations, h = 0.01, t_final = 1 (100 steps), over loopback UDP with an emulated
#               link latency of BENCH_LATENCY_US (1000) on every message (`--emulate-latency`: the loop as it runs
#               across machines; latency-bound), with 1, 2, 4 and 8 workers.
# Every DDS process uses domain 230-232, shared memory or loopback UDP only. Environment: BENCH_GRID (32),
# BENCH_SEEDS (5), BENCH_WORKERS ("1 2 4"), BENCH_LATENCY_WORKERS ("1 2 4 8"), BENCH_LATENCY_US (1000).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build=build-bench
grid=${BENCH_GRID:-32}
seeds=${BENCH_SEEDS:-5}
latency_us=${BENCH_LATENCY_US:-1000}
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPMA_WERROR=ON -DPMA_BUILD_TESTS=OFF \
  -DPMA_BUILD_BENCHMARKS=ON >/dev/null
cmake --build "$build" -j2 --target tuning_bench pma
pma=$build/app/pma
out=$build/bench-campaign-out
rm -rf "$out"
mkdir -p "$out"
unset FASTRTPS_DEFAULT_PROFILES_FILE
export SKIP_DEFAULT_XML_FILE=1

echo "== 1. evaluations to within 1% of the dense grid's best"
"$build/bench/tuning_bench" --grid "$grid" --seeds "$seeds"
echo
"$build/bench/tuning_bench" --grid "$grid" --seeds "$seeds" --start 1,1,1,1
echo

# campaign NAME BACKEND STUDIES EVALUATIONS H [SET]: writes the campaign file, prints its path; SET is one more
# scenario override ("t_final=1").
campaign() {
  local file=$out/$1.yaml
  {
    echo "campaign: {name: $1, capacity: 2}"
    echo "defaults:"
    echo "  scenario: $PWD/scenarios/03_pma_reference_1.yaml"
    echo "  backend: $2"
    echo "  set: [\"h=$5\"${6:+, \"$6\"}]"
    echo "  optimizer: {max_evaluations: $4}"
    echo "studies:"
    echo "  - name: ms"
    echo "    algorithm: multistart_bfo"
    echo -n "    seed: ["
    seq -s, 1 "$3" | tr -d '\n'
    echo "]"
  } >"$file"
  echo "$file"
}

echo "== 2. what the machine gives two processes: the same in-process tuning (no DDS, no pool) alone, then two at once"
tune_alone() {
  "$pma" optimize scenarios/03_pma_reference_1.yaml --set h=0.00002 --max-evals 300 --no-plots -q \
    --out "$out/baseline-$1" >/dev/null
}
t0=$(date +%s.%N)
tune_alone a
t1=$(date +%s.%N)
tune_alone b &
other=$!
tune_alone c
wait "$other"
t2=$(date +%s.%N)
awk -v a="$t0" -v b="$t1" -v c="$t2" \
  'BEGIN { printf "one: %.2f s, two at once: %.2f s, throughput ratio (the ceiling of 2 workers): %.2f\n\n", b - a, c - b, 2 * (b - a) / (c - b) }'

echo "== 3. campaign wall time against workers ($(nproc) cores)"
printf '| campaign | workers | evaluations | wall [s] | evaluations/s | speed-up vs 1 worker |\n|---|---|---|---|---|---|\n'
# run_set NAME FILE "COUNTS" [pma optimize options...]
run_set() {
  local name=$1 file=$2 base="" counts
  read -r -a counts <<<"$3"
  shift 3
  for w in "${counts[@]}"; do
    local domain=$((229 + (w > 2 ? 3 : w)))
    local log=$out/$name-w$w.log
    "$pma" optimize "$file" --workers "$w" --domain "$domain" --out "$out/$name-w$w" --no-plots -q "$@" >"$log" 2>&1 ||
      { echo "campaign $name with $w workers failed:" >&2; tail -20 "$log" >&2; exit 1; }
    local line evals wall rate
    line=$(grep -E '^[0-9]+ evaluations in ' "$log" | tail -1)
    evals=$(sed -E 's/^([0-9]+) evaluations in ([0-9.]+) s \(([0-9.]+)\/s\).*/\1/' <<<"$line")
    wall=$(sed -E 's/^([0-9]+) evaluations in ([0-9.]+) s \(([0-9.]+)\/s\).*/\2/' <<<"$line")
    rate=$(sed -E 's/^([0-9]+) evaluations in ([0-9.]+) s \(([0-9.]+)\/s\).*/\3/' <<<"$line")
    [[ -z $base ]] && base=$wall
    printf '| %s | %s | %s | %s | %s | %.2f |\n' "$name" "$w" "$evals" "$wall" "$rate" \
      "$(awk -v a="$base" -v b="$wall" 'BEGIN { print a / b }')"
  done
}
workers=${BENCH_WORKERS:-1 2 4}
run_set "inproc, 3 ms episodes" "$(campaign inproc_heavy inproc 8 200 0.00002)" "$workers"
run_set "inproc, 6 us episodes" "$(campaign inproc_paper inproc 8 100 0.01)" "$workers"
run_set "dds shm, 300-step lockstep" "$(campaign dds dds 8 50 0.01)" "$workers"
run_set "dds shm, 300-step lockstep, --no-pin" "$(campaign dds dds 8 50 0.01)" "$workers" --no-pin
run_set "dds udp + ${latency_us} us link, 100-step lockstep" "$(campaign dds_link dds 8 50 0.01 t_final=1)" \
  "${BENCH_LATENCY_WORKERS:-1 2 4 8}" --transport loopback --emulate-latency "$latency_us"
