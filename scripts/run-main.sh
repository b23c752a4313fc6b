#!/usr/bin/env bash
# The README's main command: installs what is missing, builds Release, and runs the main job.
# For now the main job draws the paper's Figure 4 (capillary force against filling angle, toroidal
# and exact Young-Laplace) and the toroidal model's error chart into out/figure4/.
# The paper scenes (isotropic loading, collapse, ...) join here as they land.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"${WETGRAIN_JOBS:-2}" --target wetgrain
bash scripts/figure4.sh build out/figure4
