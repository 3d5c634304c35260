#!/usr/bin/env bash
# Builds the test suite with AddressSanitizer and UndefinedBehaviorSanitizer in ./build-sanitize (no
# benchmarks) and runs it. Any sanitizer report fails the test that triggered it.
set -euo pipefail
cd "$(dirname "$0")/.."
werror=OFF
if [ "${CI:-}" = "true" ]; then werror=ON; fi
cmake -S . -B build-sanitize -G Ninja -DCMAKE_BUILD_TYPE=Sanitize -DCMAKE_CXX_FLAGS_SANITIZE="-O1 -g1" -DUVS_SANITIZE=ON \
  -DUVS_BUILD_BENCHMARKS=OFF \
  -DUVS_WARNINGS_AS_ERRORS=$werror >/dev/null
cmake --build build-sanitize -j "${UVS_JOBS:-2}"
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1:strict_string_checks=1"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
# The longest end-to-end runs (five each over 50 s under the sanitizers, 540 of the 1410 test-seconds measured
# on 1fd11b9, and the every-corner real fisheye pairs) run in the release
# stage only: what they exercise under the sanitizers is the library code the unit tests reach.
slow='AKilledShardRunAgainResumes|RealPhotos.EveryPairOfTheLeftViews|RealFisheyeBoard.TheBoardModelResolves'
slow+='|PlanOnRenderedTagsReachesTheGoal|ShippedExampleScenariosRun|RealFisheyeBoard.EveryCornerIsUsed'
ctest --test-dir build-sanitize -j 2 --output-on-failure --timeout 900 -E "$slow"
