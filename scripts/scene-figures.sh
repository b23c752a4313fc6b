#!/usr/bin/env bash
# Draws a scene's charts from its output directory (gnuplot), and PNG copies of its force pictures
# where rsvg-convert is installed. usage: scripts/scene-figures.sh OUT_DIR [PLOT]
# PLOT names a script in scripts/plots/ (default: isotropic_loading).
set -euo pipefail
cd "$(dirname "$0")/.."
dir=${1:?usage: scene-figures.sh OUT_DIR [PLOT]}
plot=${2:-isotropic_loading}
[ -f "$dir/timeseries.csv" ] || { echo "scene-figures.sh: $dir/timeseries.csv not found (run the scene first)" >&2; exit 2; }
gnuplot -e "dir='$dir'" "scripts/plots/$plot.gp"
echo "scene-figures.sh: charts written to $dir"
