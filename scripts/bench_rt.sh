#!/usr/bin/env bash
# Real-time benchmark at 1 kHz: the machine's own scheduling floor, measured by cyclictest (rt-tests), beside the
# plant's real-time loop (`pma run --mode realtime`, a 1 ms tick, a plant and a controller process, no monitor), in
# one run of this script, under normal scheduling and under SCHED_FIFO (where the system permits it; the run's
# summary says what it got). cyclictest and the loop run one after the other (each would disturb the other), each
# for BENCH_SECONDS at 1 kHz. A table, side by side: cyclictest's wake-up latency p50/p99/max, the loop's tick
# jitter (|tick - its schedule|, the same quantity) p50/p99/max, their p99 ratio, late and missing commands and the
# steps by command policy; and a jitter histogram (gnuplot). Figures: docs/performance.md, "Real time at 1 kHz".
# Targets on an idle machine: 0 missing commands in a 10 s run, loop jitter p99 <= 1.5x cyclictest's p99 under the
# same policy.
#
# The scenario: scenarios/01_open_loop.yaml, t_final = 10 * BENCH_SECONDS (h = 0.01 s, time scale 0.1: a 1 ms
# tick); its law (u = 0) cannot diverge, and with plant.safety.on_command_loss = degrade a run goes on under the
# safe command when the watchdog fires, so every run lasts its 10 000 ticks whatever the commands do (the PMA
# scenario diverges for long runs: scripts/bench_dds.sh).
# DDS: shared memory only, domain ids 110..112. Environment: BENCH_BUILD (build), BENCH_OUT (BUILD/bench-rt-out),
# BENCH_SECONDS (10), BENCH_PRIORITY (80), BENCH_SPIN_US (0: also a SCHED_FIFO loop row with that spin when > 0),
# BENCH_PLANT_CPU and BENCH_CONTROLLER_CPU (unset: not pinned).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."

build=${BENCH_BUILD:-build}
out=${BENCH_OUT:-$build/bench-rt-out}
seconds=${BENCH_SECONDS:-10}
priority=${BENCH_PRIORITY:-80}
spin=${BENCH_SPIN_US:-0}
scenario=scenarios/01_open_loop.yaml
command -v cyclictest >/dev/null || { echo "bench_rt: cyclictest missing (scripts/install-deps.sh installs rt-tests)" >&2; exit 2; }
command -v gnuplot >/dev/null || { echo "bench_rt: gnuplot missing (scripts/install-deps.sh)" >&2; exit 2; }
cmake --build "$build" -j2 --target pma >/dev/null
pma=$build/app/pma
unset FASTRTPS_DEFAULT_PROFILES_FILE
export SKIP_DEFAULT_XML_FILE=1

rm -rf "$out"
mkdir -p "$out"
out=$(cd "$out" && pwd)
loops=$((seconds * 1000))
t_final=$((seconds * 10))

# The wake-up latency of cyclictest's histogram (-h, 1 us bins up to 2000 us): "p50 p99 max", nearest rank; a rank
# among the overflows is given as >2000.
cyclic_stats() {
  awk '
    /^# Max Latencies:/ { max = $4 + 0 }
    /^# Histogram Overflows:/ { over = $4 + 0 }
    /^[0-9]+[ \t]+[0-9]+/ { lat[n] = $1 + 0; cnt[n] = $2 + 0; total += $2; n++ }
    END {
      total += over; split("0.50 0.99", q, " ")
      for (i = 1; i <= 2; i++) {
        rank = int(q[i] * total); if (rank < q[i] * total) rank++
        seen = 0; v = ">2000"
        for (j = 0; j < n; j++) { seen += cnt[j]; if (seen >= rank) { v = lat[j]; break } }
        printf "%s ", v
      }
      printf "%d\n", max
    }' "$1"
}

# The loop's tick jitter (one tick a line): "p50 p99 max", nearest rank, in us.
loop_stats() {
  grep -v '^#' "$1" | awk '{ print $2 }' | sort -g | awk '
    { v[NR] = $1 }
    END {
      r50 = int(0.5 * NR); if (r50 < 0.5 * NR) r50++
      r99 = int(0.99 * NR); if (r99 < 0.99 * NR) r99++
      printf "%.1f %.1f %.1f\n", v[r50], v[r99], v[NR]
    }'
}

field() { sed -n "s/.*[[:space:]]$1 \([0-9.]*\).*/\1/p" "$2" | head -n 1; }  # field NAME FILE: "NAME value"

rows=()
run_loop() {  # run_loop NAME DOMAIN [pma run options]: the loop's row values into loop_NAME.* files
  local name=$1 domain=$2
  shift 2
  "$pma" run "$scenario" --mode realtime --time-scale 0.1 --set "t_final=$t_final" \
    --set plant.safety.on_command_loss=degrade --domain "$domain" --no-monitor \
    --run-id "bench_rt_$name" --out "$out/runs" --jitter-log "$out/loop_$name.txt" "$@" \
    >"$out/run_$name.txt" 2>"$out/run_$name.log" || true
}

cpu_args=()
[ -n "${BENCH_PLANT_CPU:-}" ] && cpu_args+=(--plant-cpu "$BENCH_PLANT_CPU")
[ -n "${BENCH_CONTROLLER_CPU:-}" ] && cpu_args+=(--controller-cpu "$BENCH_CONTROLLER_CPU")

load_before=$(cut -d' ' -f1-3 /proc/loadavg)
echo "bench_rt: cyclictest, normal scheduling (${seconds} s)" >&2
cyclictest -m -i 1000 -l "$loops" -q -h 2000 >"$out/cyclictest_normal.txt"
echo "bench_rt: plant loop at 1 kHz, normal scheduling" >&2
run_loop normal 110 "${cpu_args[@]}"
echo "bench_rt: cyclictest, SCHED_FIFO $priority" >&2
fifo_ok=1
cyclictest -m -i 1000 -l "$loops" -q -h 2000 -p "$priority" >"$out/cyclictest_fifo.txt" 2>"$out/cyclictest_fifo.log" ||
  fifo_ok=0
echo "bench_rt: plant loop at 1 kHz, --rt-priority $priority" >&2
run_loop fifo 111 --rt-priority "$priority" "${cpu_args[@]}"
configs=(normal fifo)
if ((spin > 0)); then
  echo "bench_rt: plant loop at 1 kHz, --rt-priority $priority --spin-us $spin" >&2
  run_loop fifo_spin 112 --rt-priority "$priority" --spin-us "$spin" "${cpu_args[@]}"
  configs+=(fifo_spin)
fi
load_after=$(cut -d' ' -f1-3 /proc/loadavg)

table=$out/bench_rt.txt
{
  echo "1 kHz, ${seconds} s each; load average before ${load_before}, after ${load_after} ($(nproc) CPUs)"
  printf '%-10s | %-27s | %-27s | %7s | %5s %7s | %-21s | %s\n' "" "cyclictest latency [us]" \
    "loop jitter [us]" "p99" "late" "missing" "steps by policy" ""
  printf '%-10s | %8s %8s %8s | %8s %8s %8s | %7s | %5s %7s | %6s %6s %6s | %s\n' "policy" p50 p99 max p50 p99 max \
    "ratio" "" "" "cmd" "held" "safe" "status; plant scheduling"
  for c in "${configs[@]}"; do
    ct=$out/cyclictest_${c%_spin}.txt
    if [ "${c%_spin}" = fifo ] && ((fifo_ok == 0)); then cyc="- - -"; else read -r cyc <<<"$(cyclic_stats "$ct")"; fi
    read -r c50 c99 cmax <<<"$cyc"
    if [ -s "$out/loop_$c.txt" ]; then read -r l50 l99 lmax <<<"$(loop_stats "$out/loop_$c.txt")"; else
      l50=- l99=- lmax=-; fi
    ratio=-
    [[ "$c99" =~ ^[0-9]+$ && "$l99" != - && "$c99" -gt 0 ]] && ratio=$(awk -v a="$l99" -v b="$c99" 'BEGIN { printf "%.2f", a / b }')
    r=$out/run_$c.txt
    late=$(sed -n 's/.*; late \([0-9]*\) missing \([0-9]*\).*/\1/p' "$r")
    missing=$(sed -n 's/.*; late \([0-9]*\) missing \([0-9]*\).*/\2/p' "$r")
    read -r cmd held safe <<<"$(sed -n 's/^steps by policy: \([0-9]*\) commanded, \([0-9]*\) held, \([0-9]*\) safe/\1 \2 \3/p' "$r")"
    status=$(awk '$1 ~ /^bench_rt_/ { print $NF }' "$r")
    sched=$(sed -n 's/^scheduling: plant \(.*\); controller .*/\1/p' "$r")
    printf '%-10s | %8s %8s %8s | %8s %8s %8s | %7s | %5s %7s | %6s %6s %6s | %s; %s\n' "$c" "$c50" "$c99" "$cmax" \
      "$l50" "$l99" "$lmax" "$ratio" "${late:--}" "${missing:--}" "${cmd:--}" "${held:--}" "${safe:--}" \
      "${status:-failed (see run_$c.log)}" "${sched:--}"
  done
} | tee "$table"

# The histogram: 5 us bins, share of the samples (log scale), cyclictest and the loop under each policy.
bin() {  # bin FILE cyclic|loop: "bin_start share" for every bin up to 1000 us, NaN for an empty one (a gap)
  if [ "$2" = cyclic ]; then
    awk '/^[0-9]+[ \t]+[0-9]+/ { print $1, $2 }' "$1"
  else
    grep -v '^#' "$1" | awk '{ print $2, 1 }'
  fi | awk '{ b = int($1 / 5); c[b] += $2; t += $2 }
            END { for (b = 0; b < 200; b++) if (c[b] > 0) printf "%d %.8f\n", 5 * b, c[b] / t; else print 5 * b, "NaN" }'
}
plots=()
for c in "${configs[@]}"; do
  base=${c%_spin}
  if [ "$c" = "$base" ] && { [ "$base" = normal ] || ((fifo_ok == 1)); }; then
    bin "$out/cyclictest_$base.txt" cyclic >"$out/hist_cyclictest_$base.dat"
    plots+=("'$out/hist_cyclictest_$base.dat' using 1:2 with linespoints pt 7 ps 0.4 title 'cyclictest, $base'")
  fi
  if [ -s "$out/loop_$c.txt" ]; then
    bin "$out/loop_$c.txt" loop >"$out/hist_loop_$c.dat"
    plots+=("'$out/hist_loop_$c.dat' using 1:2 with linespoints lw 2 pt 7 ps 0.5 title 'plant loop, ${c//_/ }'")
  fi
done
if ((${#plots[@]} > 0)); then
  joined=$(printf '%s, ' "${plots[@]}")
  gnuplot <<EOF
set terminal pngcairo size 1000,600 noenhanced font 'sans,10'
set output '$out/jitter.png'
set title 'Wake-up latency (cyclictest) and tick jitter (plant loop) at 1 kHz, ${seconds} s each'
set xlabel 'latency / jitter [us] (5 us bins; the table has the maxima beyond 1000 us)'
set ylabel 'share of the ticks'
set logscale y
set xrange [0:1000]
set key top right
set grid
plot ${joined%, }
EOF
  echo "bench_rt: histogram $out/jitter.png" >&2
fi
