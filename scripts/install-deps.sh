#!/usr/bin/env bash
# Installs exactly the Debian 12 packages this project needs; idempotent (a second run installs nothing).
# Used by the README's two commands, by .ci/run and by the container images.
set -euo pipefail

packages=(
  build-essential cmake ninja-build pkg-config git
  libfastrtps-dev libfastcdr-dev libtinyxml2-dev fastddsgen fastdds-tools
  libeigen3-dev libspdlog-dev libfmt-dev libnlopt-cxx-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libsqlite3-dev libmatio-dev zlib1g-dev
  gnuplot-nox iproute2 procps clang-format rt-tests
  libcpp-httplib-dev libjs-chart.js chromium chromium-driver python3-selenium
  clang libclang-rt-14-dev  # the fuzz build (scripts/fuzz.sh): clang 14 and its libFuzzer and sanitizer runtimes
)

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
