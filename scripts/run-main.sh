#!/usr/bin/env bash
# The README's main command: installs what is missing, builds Release, and runs the main job:
# the paper's test 6.1 (isotropic loading and unloading at s = 90 kPa, 592 stiff grains) with its
# pictures, into out/isotropic_loading/, and the Figure 4 bridge charts into out/figure4/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build -j"${WETGRAIN_JOBS:-2}" --target wetgrain
bash scripts/figure4.sh build out/figure4
build/wetgrain run models/isotropic_loading.ini --out out/isotropic_loading --overwrite
bash scripts/scene-figures.sh out/isotropic_loading isotropic_loading
echo "run-main.sh: test 6.1 in out/isotropic_loading (figure11_porosity_vs_p.png, timeline.png,"
echo "  forces_*.svg: force chains at the end of every path segment), Figure 4 in out/figure4"
