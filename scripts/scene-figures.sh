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
# Pore-size distributions at the ends of the segments (Figures 12, 21): snapshot 1 is point A
# after the first hold; for test 6.1, 3 is the end of the hold at the peak load and 5 the end.
pores=""; titles=""
for k in 001 003 005; do
  if [ -f "$dir/pores_$k.csv" ]; then pores="$pores $dir/pores_$k.csv"; titles="$titles snapshot_$k"; fi
done
if [ -n "$pores" ]; then
  gnuplot -e "files='${pores# }'; titles='${titles# }'; out='$dir/figure12_pore_sizes.png'; area='polygon'" scripts/plots/pore_sizes.gp
fi
echo "scene-figures.sh: charts written to $dir"
