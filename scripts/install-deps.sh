#!/usr/bin/env bash
# Installs exactly the Debian 12 packages this project needs; idempotent (a second run installs nothing).
# Used by the README's two commands, by .ci/run and by the container images.
#   (no option)    everything: build, tests, benchmarks, fuzzing, the web view's browser tests
#   --image-build  only what building the program and its .deb needs (the build stage of docker/Dockerfile)
#   --containers   the default set plus the container tools of scripts/container_smoke.sh (podman, runc,
#                  debootstrap, docker-compose); opt-in, so the default install does not grow
set -euo pipefail

build_packages=(
  build-essential cmake ninja-build pkg-config git
  libfastrtps-dev libfastcdr-dev libtinyxml2-dev fastddsgen fastdds-tools
  libeigen3-dev libspdlog-dev libfmt-dev libnlopt-cxx-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libsqlite3-dev libmatio-dev zlib1g-dev
  libcpp-httplib-dev gnuplot-nox
)
other_packages=(
  libgtest-dev libgmock-dev libbenchmark-dev
  iproute2 procps clang-format rt-tests
  libjs-chart.js chromium chromium-driver python3-selenium
  clang libclang-rt-14-dev  # the fuzz build (scripts/fuzz.sh): clang 14 and its libFuzzer and sanitizer runtimes
)
# `file`: CPack's dpkg-shlibdeps step needs it, and a minbase image lacks it; ccache: the image build reuses a
# mounted cache.
image_build_packages=(file ccache)
# runc explicitly: with --no-install-recommends podman brings only crun, and the smoke script's containers.conf
# selects runc (docker/README.md); catatonit: `init: true` of the discovery service (fastdds has no SIGTERM handler).
container_packages=(podman runc catatonit debootstrap docker-compose ca-certificates)

case "${1:-}" in
  "") packages=("${build_packages[@]}" "${other_packages[@]}") ;;
  --image-build) packages=("${build_packages[@]}" "${image_build_packages[@]}") ;;
  --containers) packages=("${build_packages[@]}" "${other_packages[@]}" "${container_packages[@]}") ;;
  *)
    echo "install-deps: unknown option '$1'; expected none, --image-build or --containers" >&2
    exit 2
    ;;
esac

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q 'install ok installed' || missing+=("$p")
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#packages[@]} packages present"
  exit 0
fi

echo "install-deps: installing ${missing[*]}"
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
export DEBIAN_FRONTEND=noninteractive
$sudo apt-get update -qq
$sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
