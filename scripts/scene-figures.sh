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
# Test 6.2: Figure 14 (the local suction change after the sudden load, from the menisci tables of
# the loading stage) and Figure 15 (meniscus suction against radius at several times).
if [ "$plot" = collapse ] && [ -f "$dir/menisci_000.csv" ]; then
  bash scripts/plots/suction_change.sh "$dir"
  files=""; titles=""
  for f in "$dir"/menisci_[0-9][0-9][0-9].csv; do files="$files $f"; done
  # At most six tables, evenly spaced, for a legible Figure 15.
  set -- $files; n=$#; step=$(( (n + 5) / 6 )); k=0; files=""
  for f in "$@"; do
    if [ $((k % step)) -eq 0 ] || [ $k -eq $((n - 1)) ]; then
      files="$files $f"; titles="$titles t=$(awk '/^# t = .*SI units/ {printf "%.3g", $4 * 1e3; exit}' "$f")ms"
    fi
    k=$((k + 1))
  done
  gnuplot -e "files='${files# }'; titles='${titles# }'; out='$dir/figure15_menisci_suction.png'" scripts/plots/menisci_suction.gp
fi
echo "scene-figures.sh: charts written to $dir"
