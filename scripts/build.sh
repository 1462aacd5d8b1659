#!/usr/bin/env bash
# Installs what is missing, then configures and builds the project into build/ (Release, warnings as errors).
# Extra arguments go to the CMake configure step.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
bash scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DPMA_WERROR=ON "$@"
cmake --build build -j2
