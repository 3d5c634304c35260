#!/usr/bin/env bash
# Configure and build uvs (Release, Ninja, 2 jobs) in ./build.
# CI=true turns compiler warnings into errors.
set -euo pipefail
cd "$(dirname "$0")/.."
werror=OFF
if [ "${CI:-}" = "true" ]; then werror=ON; fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release -DUVS_WARNINGS_AS_ERRORS=$werror >/dev/null
cmake --build build -j "${UVS_JOBS:-2}"
