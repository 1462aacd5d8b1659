#!/usr/bin/env bash
# DDS loop benchmark: the bare Fast DDS ping-pong (bench/dds_pingpong.cpp: raw API, the project's state and command
# topics and types, its QoS profiles (transport/qos_profiles.xml) and an SHM-only transport) against the lockstep
# `pma run` between a plant and a controller process (no monitor), REPS repetitions alternating the two, then a
# table: round trips/s and round-trip p50/p99; lockstep steps/s and per-step p50/p99 (the plant's LoopStatistics);
# their ratios; peak RSS of plant and controller.
# Product owner's targets: lockstep p50 / ping-pong p50 <= 1.2, >= 5000 lockstep steps/s, <= 40 MB per participant.
#
# The lockstep scenario: scenarios/03_pma_reference_1.yaml diverges with t_final = 100 (state bound passed at step
# 3218), so the default is scenarios/01_open_loop.yaml (the same plant, reference and dimension with u = 0; its
# state stays bounded for the 10 000 steps). `pma run` prints no period p50: `dds_pingpong summary` reads the
# plant's EpisodeSummary from the domain during the run (it only reads pma/summary: no per-step traffic).
#
# Every DDS process here uses its own domain id in 200-229 and shared memory only (no network traffic):
# ping-pong repetition r on domain 199 + r, lockstep repetition r on 209 + r (its one retry on 219 + r).
# Environment: BENCH_REPS (3), BENCH_SAMPLES (10000), BENCH_WARMUP (1000), BENCH_SCENARIO, BENCH_SETS
# (the --set arguments, default "t_final=100").
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

reps=${BENCH_REPS:-3}
samples=${BENCH_SAMPLES:-10000}
warmup=${BENCH_WARMUP:-1000}
scenario=${BENCH_SCENARIO:-scenarios/01_open_loop.yaml}
read -r -a sets <<<"${BENCH_SETS:-t_final=100}"
build=build-ddsbench
out=$build/bench-dds-out
if ((reps < 1 || reps > 10)); then echo "BENCH_REPS must be 1..10 (domains 200-229)" >&2; exit 2; fi

cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release -DPMA_WERROR=ON -DPMA_BUILD_TESTS=OFF >/dev/null
cmake --build "$build" -j2 --target dds_pingpong pma
bin=$build/bench/dds_pingpong
pma=$build/app/pma

# SHM only and the shipped QoS profiles: DdsNode and dds_pingpong build their transports in code, and no user XML
# may replace a transport or redefine a profile (docs/dds.md, "QoS").
unset FASTRTPS_DEFAULT_PROFILES_FILE
export SKIP_DEFAULT_XML_FILE=1

rm -rf "$out"
mkdir -p "$out"
background=()  # PIDs of the background processes this script started (the pong, the summary reader)
stop_pid() {   # SIGTERM, up to 5 s, then SIGKILL: only this PID
  local pid=$1
  kill -0 "$pid" 2>/dev/null || return 0
  kill -TERM "$pid" 2>/dev/null || true
  for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || return 0; sleep 0.1; done
  kill -KILL "$pid" 2>/dev/null || true
}
cleanup() { local pid; for pid in "${background[@]}"; do stop_pid "$pid"; done; }
trap cleanup EXIT

field() { sed -n "s/.*[[:space:]]$1=\([^[:space:]]*\).*/\1/p" "$2"; }  # field NAME FILE: NAME=value
rss() { sed -n 's/.*peak RSS \([0-9.]*\) MiB.*/\1/p' "$1" | tail -n 1; }

run_args=()
for s in "${sets[@]}"; do run_args+=(--set "$s"); done
run_id=$(sed -n 's/^name:[[:space:]]*\([^[:space:]#]*\).*/\1/p' "$scenario" | head -n 1)

for r in $(seq "$reps"); do
  # Ping-pong: a fresh pong every repetition (one pong serves one ping, see bench/dds_pingpong.cpp).
  d=$((199 + r))
  "$bin" pong --domain "$d" --timeout 300 2>"$out/pong$r.log" &
  pong=$!
  background+=("$pong")
  timeout 120 "$bin" ping --domain "$d" --samples "$samples" --warmup "$warmup" >"$out/ping$r.txt"
  stop_pid "$pong"
  cat "$out/ping$r.txt"

  # Lockstep: plant + controller (no monitor); the summary reader on the same domain gives the period p50.
  # One retry on a fresh domain when the run fails: the plant can publish step 0 before the controller has
  # processed START, and the controller drops samples of a run it does not know yet ("no command for step 0").
  for attempt in 1 2; do
    d=$((199 + 10 * attempt + r))
    "$bin" summary --domain "$d" --run "$run_id" --timeout 200 >"$out/summary$r.txt" &
    reader=$!
    background+=("$reader")
    rm -rf "$out/run$r"
    status=0
    timeout 180 "$pma" run "$scenario" "${run_args[@]}" --no-monitor --domain "$d" --out "$out/run$r" \
      >"$out/run$r.txt" 2>"$out/run$r.err" || status=$?
    for _ in $(seq 100); do kill -0 "$reader" 2>/dev/null || break; sleep 0.1; done  # bounded: 10 s
    stop_pid "$reader"
    cat "$out/run$r.txt" "$out/summary$r.txt"
    [[ $status == 0 ]] && break
    echo "lockstep repetition $r, attempt $attempt failed (exit $status): $(grep -h '^message' "$out/run$r.txt")" | \
      tee -a "$out/failures.txt" >&2
    if [[ $attempt == 2 ]]; then exit 1; fi
  done
done

# One row per repetition, then the medians; the ratios are of the medians.
{
  printf '%-6s %10s %8s %8s | %10s %8s %8s %8s | %9s %9s | %7s %7s\n' rep "pp_rt/s" pp_p50 pp_p99 \
    "ls_step/s" ls_p50 ls_p99 ls_mean "p50 ratio" "rate rat" "plant" "ctrl"
  for r in $(seq "$reps"); do
    row=$(awk -v id="$run_id" '$1 == id { print $7, $8, $9 }' "$out/run$r.txt")
    read -r table_rate table_p99 status <<<"$row"
    [[ $status == ok ]] || echo "warning: repetition $r: lockstep status $status" >&2
    logs=$(find "$out/run$r" -type d -name logs | head -n 1)
    echo "$r $(field rate "$out/ping$r.txt") $(field p50_us "$out/ping$r.txt") $(field p99_us "$out/ping$r.txt")" \
      "$table_rate $(field p50_us "$out/summary$r.txt") $table_p99 $(field mean_us "$out/summary$r.txt")" \
      "$(rss "$logs/plant.log") $(rss "$logs/controller.log")"
  done
} >"$out/rows.txt"
awk '
  NR == 1 { header = $0; next }
  { n++; for (i = 2; i <= 10; i++) v[i, n] = $i; rows[n] = $0 }
  function median(i,   a, k, j, t) {
    for (k = 1; k <= n; k++) a[k] = v[i, k] + 0
    for (k = 1; k <= n; k++) for (j = k + 1; j <= n; j++) if (a[j] < a[k]) { t = a[k]; a[k] = a[j]; a[j] = t }
    return n % 2 ? a[(n + 1) / 2] : (a[n / 2] + a[n / 2 + 1]) / 2
  }
  function line(label, pr, p5, p9, lr, l5, l9, lm, rp, rc) {
    printf "%-6s %10.0f %8.1f %8.1f | %10.0f %8.1f %8.1f %8.1f | %9.2f %9.2f | %7.1f %7.1f\n",
      label, pr, p5, p9, lr, l5, l9, lm, l5 / p5, lr / pr, rp, rc
  }
  END {
    print "ping-pong (pp): bare Fast DDS round trip; lockstep (ls): pma run, plant + controller, per step [us]; RSS [MiB]"
    printf "%-6s %10s %8s %8s | %10s %8s %8s %8s | %9s %9s | %7s %7s\n", "rep", "pp_rt/s", "pp_p50", "pp_p99",
      "ls_step/s", "ls_p50", "ls_p99", "ls_mean", "p50 ratio", "rate rat", "plant", "ctrl"
    for (k = 1; k <= n; k++) {
      split(rows[k], f, " ")
      line(f[1], f[2], f[3], f[4], f[5], f[6], f[7], f[8], f[9], f[10])
    }
    line("median", median(2), median(3), median(4), median(5), median(6), median(7), median(8), median(9), median(10))
    p5 = median(3); l5 = median(6); lr = median(5); pl = median(9); ct = median(10)
    printf "targets: p50 ratio %.2f <= 1.2 %s; lockstep %.0f steps/s >= 5000 %s; RSS plant %.1f / controller %.1f MiB <= 40 MB %s\n",
      l5 / p5, (l5 / p5 <= 1.2 ? "PASS" : "FAIL"), lr, (lr >= 5000 ? "PASS" : "FAIL"), pl, ct,
      (pl * 1.048576 <= 40 && ct * 1.048576 <= 40 ? "PASS" : "FAIL")
  }' "$out/rows.txt"
echo "scenario: $scenario ${sets[*]}; ping-pong: $samples round trips after $warmup warm-up; outputs in $out"
if [[ -s $out/failures.txt ]]; then echo "lockstep runs that failed and were retried: $(wc -l <"$out/failures.txt")"; fi
