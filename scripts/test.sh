#!/usr/bin/env bash
# The README's test command: installs what is missing, builds Release (CMake's -O3, -Wall -Wextra, warnings
# are errors) and an ASan+UBSan configuration, and runs the whole suite in both; then the studies'
# workflow through a one-node Slurm against the same workflow run locally (scripts/slurm-test.sh,
# about a minute; WETGRAIN_SKIP_WORKFLOW=1 leaves it out).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
jobs=${WETGRAIN_JOBS:-2}

cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DWETGRAIN_WERROR=ON >/dev/null
cmake --build build -j"$jobs"
(cd build && ctest --output-on-failure -j"$jobs")

if [ "${WETGRAIN_SKIP_WORKFLOW:-0}" != 1 ]; then
  bash scripts/install-deps.sh --workflow
  if [ "$(id -u)" -eq 0 ]; then bash scripts/slurm-test.sh; else sudo -E bash scripts/slurm-test.sh; fi
fi

if [ "${WETGRAIN_SKIP_SANITIZERS:-0}" != 1 ]; then
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DWETGRAIN_SANITIZE=ON -DWETGRAIN_WERROR=ON >/dev/null
  cmake --build build-asan -j"$jobs"
  (cd build-asan && ASAN_OPTIONS=detect_leaks=1 UBSAN_OPTIONS=print_stacktrace=1 \
     ctest --output-on-failure -j"$jobs")
fi
