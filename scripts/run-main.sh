#!/usr/bin/env bash
# One command on a fresh Debian 12: install what is missing, build, and run
# the main job (the default path-planning simulation, uvs plan) into ./runs/plan.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
./build/apps/uvs plan --out runs/plan "$@"
