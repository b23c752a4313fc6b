#!/usr/bin/env bash
# One line per pore-size table (pores_NNN.csv of `wetgrain run`): the number of closed pores, the
# mean and largest polygon-equivalent diameter sqrt(4 A_polygon / pi), the number of pores bounded
# by six or more grains, and the polygon area they cover; the numbers behind the comparisons of
# Figures 12 and 21 in docs/validation.md.
#   usage: scripts/pore-stats.sh LABEL=pores_001.csv [LABEL=pores_004.csv ...]
set -euo pipefail
[ $# -ge 1 ] || { echo "usage: pore-stats.sh LABEL=pores_NNN.csv ..." >&2; exit 2; }
echo "state,closed_pores,mean_diameter_mm,largest_diameter_mm,pores_6plus_grains,area_6plus_mm2,total_polygon_area_mm2"
for item in "$@"; do
  label=${item%%=*}; file=${item#*=}
  [ -f "$file" ] || { echo "pore-stats.sh: $file not found" >&2; exit 2; }
  awk -F, -v label="$label" '
    /^#/ { next }
    !header { for (k = 1; k <= NF; ++k) col[$k] = k; header = 1; next }
    { a = $col["polygon_area"]; d = sqrt(4 * a / 3.141592653589793) * 1e3
      n += 1; sum += d; if (d > big) big = d; total += a
      if ($col["bounding_grains"] >= 6) { many += 1; many_area += a } }
    END { printf "%s,%d,%.4f,%.4f,%d,%.5f,%.5f\n", label, n, sum / n, big, many, many_area * 1e6, total * 1e6 }' "$file"
done
