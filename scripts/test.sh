#!/usr/bin/env bash
# One command on a fresh Debian 12: install what is missing, build, run ctest.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
ctest --test-dir build -j 2 --output-on-failure --timeout 300
