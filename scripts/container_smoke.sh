#!/usr/bin/env bash
# The container smoke test: builds the images of docker/Dockerfile with podman, brings the stack of
# docker/docker-compose.yml up with docker-compose (against a `podman system service` of its own), and checks that
# a run through the plant, controller and monitor containers gives the ISE of `pma simulate` bit for bit, that a
# disturbance injected into a live run reaches it, that the optimizer's campaign over two scaled workers finishes
# with its two backends equal, and that every service stops on SIGTERM before its grace period; then the same run
# and campaign with docker/docker-compose.hosts.yml (host networking, the "hosts" being this machine's loopback).
# Prints a PASS/FAIL summary with timings; exit 0 on PASS, 1 on FAIL, 2 when the set-up fails.
#
#   bash scripts/container_smoke.sh            # as root (podman rootful); the first image build takes minutes
#
# Too slow for CI (the image build); README.md "Deploy across machines" quotes its last run. Everything it makes
# is named pmasmoke (the compose projects pmasmoke and pmasmokeh: containers, networks, volumes) or
# localhost/pma-smoke (the image, labelled org.pma.smoke=1). On every exit it removes the containers, networks and
# volumes, its podman service and its temporary folder; it keeps the image and the base image for the next run
# (`podman image rm localhost/pma-smoke` removes it). DDS traffic stays on the stack's own network and on
# 127.0.0.1 (domain 85, discovery server port 11885); only the package installs and the image build reach the
# Debian mirror.
# Settings: PMA_SMOKE_CCACHE (a ccache folder for the build stage; default $CCACHE_DIR or ~/.ccache),
# PMA_SMOKE_SUBNET (the stack's /24, default 172.30.85), PMA_SMOKE_MIRROR (debootstrap's mirror),
# PMA_SMOKE_WORKERS (default 2), PMA_SMOKE_TIMEOUT (seconds for the campaign, default 900), PMA_SMOKE_SKIP_BUILD=1
# (use the image of an earlier run as it is).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
repo=$(pwd)

project=pmasmoke
image=localhost/pma-smoke:latest
label=org.pma.smoke=1
base=docker.io/library/debian:bookworm
subnet=${PMA_SMOKE_SUBNET:-172.30.85}
workers=${PMA_SMOKE_WORKERS:-2}
campaign_timeout=${PMA_SMOKE_TIMEOUT:-900}
mirror=${PMA_SMOKE_MIRROR:-http://deb.debian.org/debian}
ccache_dir=${PMA_SMOKE_CCACHE:-${CCACHE_DIR:-$HOME/.ccache}}

t0=$(date +%s)
declare -a summary=()
failures=0
service_pid=""
work=""

log() { printf '[smoke %4ds] %s\n' "$(($(date +%s) - t0))" "$*"; }
pass() { summary+=("PASS  $*"); log "PASS: $*"; }
fail() { summary+=("FAIL  $*"); log "FAIL: $*"; failures=$((failures + 1)); }
die() { log "error: $*"; exit 2; }

[ "$(id -u)" -eq 0 ] || die "run as root: the stack uses rootful podman"

# Only the project's own resources: compose removes the containers, the network and the volumes of project
# pmasmoke; the image is removed by name; the service is stopped by its PID.
cleanup() {
  local rc=$?
  trap - EXIT INT TERM
  if [ -n "$service_pid" ] && kill -0 "$service_pid" 2>/dev/null; then
    log "tearing down (containers, network, volumes of project $project)"
    compose --profile tools down --volumes --remove-orphans --timeout 5 >"$work/down.log" 2>&1 ||
      log "docker-compose down failed: $(tail -3 "$work/down.log")"
    compose_hosts --profile tools down --volumes --remove-orphans --timeout 5 >"$work/down-hosts.log" 2>&1 ||
      log "docker-compose down (hosts) failed: $(tail -3 "$work/down-hosts.log")"
    kill -TERM "$service_pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$service_pid" 2>/dev/null || break; sleep 0.1; done
    kill -KILL "$service_pid" 2>/dev/null || true
    wait "$service_pid" 2>/dev/null || true
  fi
  # What compose could not remove (the service died first): by project label, then the image by name.
  if [ -n "$work" ] && command -v podman >/dev/null; then
    for p in "$project" "${project}h"; do
      podman ps -aq --filter "label=com.docker.compose.project=$p" | xargs -r podman rm -f >/dev/null 2>&1 || true
      podman volume ls -q --filter "label=com.docker.compose.project=$p" | xargs -r podman volume rm -f \
        >/dev/null 2>&1 || true
      podman network ls -q --filter "label=com.docker.compose.project=$p" | xargs -r podman network rm -f \
        >/dev/null 2>&1 || true
    done
    # The image stays (with the engine's layer cache it makes the next run's build cheap); only the untagged images
    # of earlier smoke builds go.
    podman image prune -f --filter "label=$label" >/dev/null 2>&1 || true
  fi
  [ -n "$work" ] && rm -rf "$work"
  exit "$rc"
}
trap cleanup EXIT
trap 'exit 130' INT
trap 'exit 143' TERM

work=$(mktemp -d /tmp/pma-smoke.XXXXXX)
sock="$work/podman.sock"
# podman as root needs runc and raised ulimits on this kind of host; a containers.conf of its own keeps the
# host's untouched (docker/README.md).
cat >"$work/containers.conf" <<'EOF'
[containers]
default_ulimits = ["nofile=20000:20000", "nproc=1024:1024"]
[engine]
runtime = "runc"
EOF
export CONTAINERS_CONF="$work/containers.conf"
export DOCKER_HOST="unix://$sock"
export PMA_IMAGE=$image PMA_DOMAIN=85 PMA_SUBNET=$subnet PMA_DISCOVERY=$subnet.2:11811
compose() { docker-compose -p "$project" -f "$repo/docker/docker-compose.yml" "$@"; }
# The several-hosts file, its "hosts" being this machine's loopback (profile pma_udp_loopback, a server port of its
# own): project pmasmokeh.
compose_hosts() {
  PMA_DISCOVERY=127.0.0.1:11885 PMA_DISCOVERY_LISTEN=127.0.0.1 PMA_DISCOVERY_PORT=11885 \
    PMA_DDS_PROFILE_NAME=pma_udp_loopback docker-compose -p "${project}h" -f "$repo/docker/docker-compose.hosts.yml" "$@"
}

log "1/9 packages (scripts/install-deps.sh --containers)"
bash scripts/install-deps.sh --containers >"$work/deps.log" 2>&1 || die "install-deps failed: $(tail -5 "$work/deps.log")"
tail -1 "$work/deps.log"

log "2/9 base image $base"
if podman image exists "$base"; then
  log "present"
else
  log "making it with debootstrap from $mirror (about a minute)"
  debootstrap --variant=minbase bookworm "$work/rootfs" "$mirror" >"$work/debootstrap.log" 2>&1 ||
    die "debootstrap failed: $(tail -5 "$work/debootstrap.log")"
  tar -C "$work/rootfs" -c . | podman import --change 'CMD ["/bin/bash"]' - "$base" >/dev/null
  rm -rf "$work/rootfs"
fi

log "3/9 image $image (podman build, ccache $ccache_dir)"
t_build=$(date +%s)
if [ "${PMA_SMOKE_SKIP_BUILD:-0}" = 1 ] && podman image exists "$image"; then
  log "PMA_SMOKE_SKIP_BUILD=1: the image as it is"
else
  mkdir -p "$ccache_dir"
  log "building (log: $work/build.log; with a warm ccache a few minutes, else about 15)"
  podman build --pull=never --network=host -v "$ccache_dir:/ccache" --label "$label" -f docker/Dockerfile \
    -t "$image" . >"$work/build.log" 2>&1 || die "the image build failed: $(tail -20 "$work/build.log")"
fi
build_s=$(($(date +%s) - t_build))
log "built in ${build_s} s ($(podman image inspect -f '{{.Size}}' "$image" | awk '{printf "%.0f MB", $1 / 1e6}'))"
if podman run --rm --entrypoint sh "$image" -c 'command -v g++ || command -v cc || ls /usr/include/fastrtps' \
  >/dev/null 2>&1; then
  fail "the runtime image holds a compiler or -dev headers"
else
  pass "runtime image without compiler and -dev headers ($(podman image inspect -f '{{.Size}}' "$image" |
    awk '{printf "%.0f MB", $1 / 1e6}'))"
fi

log "4/9 podman system service on $sock"
podman system service --time=0 "unix://$sock" >"$work/service.log" 2>&1 &
service_pid=$!
for _ in $(seq 100); do [ -S "$sock" ] && docker-compose version >/dev/null 2>&1 && break; sleep 0.2; done
[ -S "$sock" ] || die "podman system service did not open $sock within 20 s: $(tail -3 "$work/service.log")"
compose --profile tools config -q || die "docker/docker-compose.yml does not validate"
compose_hosts --profile tools config -q || die "docker/docker-compose.hosts.yml does not validate"

log "5/9 docker-compose up -d --scale worker=$workers"
t_up=$(date +%s)
compose up -d --scale "worker=$workers" >"$work/up.log" 2>&1 || die "docker-compose up failed: $(tail -10 "$work/up.log")"
compose ps

# A service's volume, read on the host (rootful podman: a plain folder).
volume_dir() { podman volume inspect -f '{{.Mountpoint}}' "${project}_$1"; }
json_ise() { python3 -c 'import json,sys; print(repr(json.load(open(sys.argv[1]))["metrics"]["ise"]))' "$1"; }

log "6/9 a run on the services: docker-compose run --rm start --run-id smoke-ref"
# The services may still be joining: `pma start` refuses (exit 2) until it hears a plant and a controller.
start_rc=1
for attempt in 1 2 3 4 5 6; do
  set +e
  compose run --rm -T start /usr/share/pma/scenarios/03_pma_reference_1.yaml --run-id smoke-ref --discovery 3 >"$work/start.log" 2>&1
  start_rc=$?
  set -e
  [ "$start_rc" -eq 2 ] || break
  log "attempt $attempt: not every service is on the domain yet ($(grep -m1 error: "$work/start.log" || true))"
  sleep 3
done
sed 's/^/    /' "$work/start.log" | tail -8
out_dir=$(volume_dir monitor-out)
expected=$(podman run --rm --entrypoint sh "$image" -c \
  'pma simulate /usr/share/pma/scenarios/03_pma_reference_1.yaml --out /tmp/s --no-plots -q >/dev/null &&
   cat /tmp/s/03_pma_reference_1/summary.json' | python3 -c 'import json,sys; print(repr(json.load(sys.stdin)["metrics"]["ise"]))')
for _ in $(seq 100); do [ -f "$out_dir/smoke-ref/summary.json" ] && break; sleep 0.2; done
if [ "$start_rc" -ne 0 ]; then
  fail "pma start exited $start_rc"
elif [ ! -f "$out_dir/smoke-ref/summary.json" ]; then
  fail "no smoke-ref/summary.json in the monitor's volume"
else
  got=$(json_ise "$out_dir/smoke-ref/summary.json")
  if [ "$got" = "$expected" ]; then
    pass "run smoke-ref: the monitor's ISE $got = pma simulate's, bit for bit ($(wc -l <"$out_dir/smoke-ref/trajectory.csv") CSV lines)"
  else
    fail "run smoke-ref: the monitor's ISE $got, pma simulate's $expected"
  fi
fi

log "7/9 a disturbance into a live run (paced 50 steps/s): docker-compose run --rm disturb --run smoke-dist ..."
compose run --rm -T start /usr/share/pma/scenarios/03_pma_reference_1.yaml --run-id smoke-dist --pace 50 --discovery 3 \
  >"$work/start-dist.log" 2>&1 &
dist_start_pid=$!
set +e
compose run --rm -T disturb --run smoke-dist --profile step --amplitude 0.5 --window 2.5:2.8 --timeout-ms 20000 \
  >"$work/disturb.log" 2>&1
disturb_rc=$?
wait "$dist_start_pid"
dist_rc=$?
set -e
sed 's/^/    /' "$work/disturb.log" | tail -3
for _ in $(seq 100); do [ -f "$out_dir/smoke-dist/summary.json" ] && break; sleep 0.2; done
if [ "$disturb_rc" -ne 0 ] || [ "$dist_rc" -ne 0 ]; then
  fail "disturbed run: pma disturb exited $disturb_rc, pma start $dist_rc ($(tail -1 "$work/start-dist.log"))"
elif [ ! -f "$out_dir/smoke-dist/summary.json" ]; then
  fail "no smoke-dist/summary.json in the monitor's volume"
else
  got=$(json_ise "$out_dir/smoke-dist/summary.json")
  applied=$(python3 -c 'import csv,sys
rows = list(csv.DictReader(open(sys.argv[1])))
print(sum(1 for r in rows if float(r["d_0"]) == 0.5 and float(r["d_1"]) == 0.5))' "$out_dir/smoke-dist/trajectory.csv")
  # strict window 2.5 < t_k < 2.8 with h = 0.01: steps 251..279, 29 steps.
  if [ "$applied" = 29 ] && [ "$got" != "$expected" ]; then
    pass "run smoke-dist: the step applied at exactly 29 steps (251..279), ISE $got (undisturbed $expected)"
  else
    fail "run smoke-dist: the step applied at $applied steps (expected 29), ISE $got"
  fi
fi

# The campaign of a stack's optimizer: waits (bounded, with progress) until the container exits, then checks its
# report. $1: the compose function, $2: its project.
check_campaign() {
  local fn=$1 proj=$2 camp_dir optimizer deadline next state db n opt_rc studies verdict
  camp_dir=$(podman volume inspect -f '{{.Mountpoint}}' "${proj}_campaign")
  optimizer=$($fn ps -q optimizer)
  deadline=$(($(date +%s) + campaign_timeout))
  next=0
  while :; do
    state=$(podman inspect -f '{{.State.Status}}' "$optimizer")
    [ "$state" = exited ] && break
    [ "$(date +%s)" -lt "$deadline" ] || break
    if [ "$(date +%s)" -ge "$next" ]; then
      db=$(ls "$camp_dir"/*_campaign/campaign.sqlite 2>/dev/null | head -1 || true)
      n=0
      [ -n "$db" ] && n=$(python3 -c 'import sqlite3,sys
c = sqlite3.connect("file:" + sys.argv[1] + "?mode=ro", uri=True, timeout=2)
print(c.execute("select count(*) from evaluations").fetchone()[0])' "$db" 2>/dev/null || echo "?")
      log "campaign running: $n evaluations stored"
      next=$(($(date +%s) + 15))
    fi
    sleep 2
  done
  opt_rc=$(podman inspect -f '{{.State.ExitCode}}' "$optimizer")
  $fn logs --no-color optimizer 2>/dev/null | tail -6 | sed 's/^/    /'
  studies=$(ls "$camp_dir"/*_campaign/studies.csv 2>/dev/null | head -1 || true)
  if [ "$state" != exited ]; then
    fail "$proj: the campaign did not finish within $campaign_timeout s"
  elif [ "$opt_rc" != 0 ] || [ -z "$studies" ] || [ ! -f "$(dirname "$studies")/report.txt" ]; then
    fail "$proj: the optimizer exited $opt_rc (report: ${studies:-none})"
  else
    # dds_check runs one study on each backend: the in-process and the DDS episodes give the same best, bit for bit.
    verdict=$(python3 -c 'import csv,sys
rows = list(csv.DictReader(open(sys.argv[1])))
best = {r["study"]: r["best_ise"] for r in rows}
same = len(set(best.values())) == 1 and len(best) == 2
print(("same" if same else "differ") + " " + " ".join(k + "=" + v for k, v in sorted(best.items())))' "$studies")
    if [ "${verdict%% *}" = same ]; then
      pass "$proj: campaign $(basename "$(dirname "$studies")") finished, best ISE ${verdict#* } (backends equal)"
    else
      fail "$proj: campaign best ISE ${verdict#* } (the backends should be equal)"
    fi
  fi
}

# Stops a stack one container at a time (SIGTERM, SIGKILL after 5 s: podman stop -t 5) and checks that none needed
# the SIGKILL (exit 137); reports the longest time from SIGTERM to a container's end. Then the stack's own stop.
check_stop() {
  local fn=$1 proj=$2 c t ms slowest=0 slow_name="" killed=()
  log "stopping every service of $proj, one at a time (SIGTERM; SIGKILL only after 5 s)"
  for c in $($fn ps -q); do
    [ "$(podman inspect -f '{{.State.Status}}' "$c")" = running ] || continue
    t=$(date +%s%N)
    podman stop -t 5 "$c" >/dev/null 2>&1 || true
    ms=$((($(date +%s%N) - t) / 1000000))
    [ "$(podman inspect -f '{{.State.ExitCode}}' "$c")" = 137 ] && killed+=("$(podman inspect -f '{{.Name}}' "$c")")
    if [ "$ms" -gt "$slowest" ]; then
      slowest=$ms
      slow_name=$(podman inspect -f '{{.Name}}' "$c")
    fi
  done
  $fn stop >"$work/stop-$proj.log" 2>&1 || fail "$proj: docker-compose stop failed: $(tail -3 "$work/stop-$proj.log")"
  if [ ${#killed[@]} -eq 0 ]; then
    pass "$proj: every service stopped on SIGTERM, none killed (the slowest, $slow_name, in $slowest ms)"
  else
    fail "$proj: killed after the grace period: ${killed[*]}"
  fi
}

log "8/9 the campaign (optimizer over $workers workers), at most $campaign_timeout s"
check_campaign compose "$project"
check_stop compose "$project"
compose down --volumes >/dev/null 2>&1 || true
t_one=$(($(date +%s) - t_up))

log "9/9 several hosts (docker-compose.hosts.yml), the hosts being this machine's loopback"
t_hosts=$(date +%s)
compose_hosts up -d discovery plant controller monitor >"$work/up-hosts.log" 2>&1 ||
  die "docker-compose up (hosts) failed: $(tail -10 "$work/up-hosts.log")"
compose_hosts up -d --scale "worker=$workers" worker >>"$work/up-hosts.log" 2>&1 ||
  die "docker-compose up worker (hosts) failed: $(tail -10 "$work/up-hosts.log")"
compose_hosts up -d optimizer >>"$work/up-hosts.log" 2>&1 ||
  die "docker-compose up optimizer (hosts) failed: $(tail -10 "$work/up-hosts.log")"
start_rc=1
for attempt in 1 2 3 4 5 6; do
  set +e
  compose_hosts run --rm -T start --run-id smoke-hosts --discovery 3 >"$work/start-hosts.log" 2>&1
  start_rc=$?
  set -e
  [ "$start_rc" -eq 2 ] || break
  log "attempt $attempt: not every service is on the domain yet"
  sleep 3
done
sed 's/^/    /' "$work/start-hosts.log" | tail -4
hosts_out=$(podman volume inspect -f '{{.Mountpoint}}' "${project}h_monitor-out")
for _ in $(seq 100); do [ -f "$hosts_out/smoke-hosts/summary.json" ] && break; sleep 0.2; done
if [ "$start_rc" -ne 0 ] || [ ! -f "$hosts_out/smoke-hosts/summary.json" ]; then
  fail "${project}h: pma start exited $start_rc, summary.json: $(ls "$hosts_out/smoke-hosts" 2>&1 | tr '\n' ' ')"
else
  got=$(json_ise "$hosts_out/smoke-hosts/summary.json")
  if [ "$got" = "$expected" ]; then
    pass "${project}h: run smoke-hosts over host networking: the monitor's ISE $got = pma simulate's, bit for bit"
  else
    fail "${project}h: run smoke-hosts: the monitor's ISE $got, pma simulate's $expected"
  fi
fi
check_campaign compose_hosts "${project}h"
check_stop compose_hosts "${project}h"
t_several=$(($(date +%s) - t_hosts))

echo
echo "=== container smoke $(date -u '+%Y-%m-%d %H:%M UTC'): image build ${build_s} s, one host ${t_one} s," \
  "several hosts ${t_several} s, total $(($(date +%s) - t0)) s"
printf '%s\n' "${summary[@]}"
if [ "$failures" -eq 0 ]; then
  echo "PASS (${#summary[@]} checks)"
  exit 0
fi
echo "FAIL ($failures of ${#summary[@]} checks failed)"
exit 1
