#!/usr/bin/env bash
# Figure 14 of Gili & Alonso (2002): how the local suction of each meniscus changes after a
# sudden load when the menisci hold their own water (water.mode = liquid or full). Joins every
# snapshot's menisci_NNN.csv of the loading stage (before the boundary suction first changes, i.e.
# segment < 2 in timeseries.csv) with the start's, meniscus by meniscus (pair i,j), and charts the
# relative change (s - s_0)/s_0 against time and against the distance from the centre.
# usage: scripts/plots/suction_change.sh OUT_DIR   (writes OUT_DIR/suction_change*.csv and
#        OUT_DIR/figure14_suction_change.png; prints the largest change)
set -euo pipefail
cd "$(dirname "$0")/../.."
dir=${1:?usage: suction_change.sh OUT_DIR}
[ -f "$dir/menisci_000.csv" ] || { echo "suction_change.sh: $dir/menisci_000.csv not found" >&2; exit 2; }
# The loading stage ends where the boundary suction starts to change (the first row of segment 2).
t_end=$(awk -F, '/^#/ {next} !h {for (k = 1; k <= NF; ++k) c[$k] = k; h = 1; next}
                 $c["segment"] >= 2 {print $c["t"]; exit}' "$dir/timeseries.csv")
[ -n "$t_end" ] || t_end=1e300
detail="$dir/suction_change.csv"; summary="$dir/suction_change_summary.csv"
tmp_detail="$detail.tmp-$$"; tmp_summary="$summary.tmp-$$"
awk -F, -v t_end="$t_end" -v detail="$tmp_detail" -v summary="$tmp_summary" '
  FNR == 1 { file = FILENAME; t = ""; header = 0; skip = 0 }
  /^# t = .*SI units/ {  # two snapshots at one time (a segment end on the interval): the first
    t = $0; sub(/^# t = /, "", t); sub(/ s;.*/, "", t); if (t in times) skip = 1; next }
  /^#/ { next }
  !header { header = 1; next }
  {
    key = $1 "," $2
    if (file ~ /menisci_000\.csv$/) { s0[key] = $4; next }
    if (skip || t + 0 > t_end + 0 || !(key in s0) || s0[key] + 0 <= 0) next
    change = ($4 - s0[key]) / s0[key]
    printf "%s,%s,%s,%s,%s,%.9g\n", t, key, $3, s0[key], $4, change > detail
    n[t]++; sum[t] += change; a = change < 0 ? -change : change
    if (a > largest[t]) largest[t] = a
    if (change > up[t]) up[t] = change
    if (change < down[t]) down[t] = change
    times[t] = 1
  }
  END {
    print "t,menisci,mean_change,largest_abs_change,largest_increase,largest_decrease" > summary
    close(summary)
    for (x in times) printf "%s,%d,%.9g,%.9g,%.9g,%.9g\n", x, n[x], sum[x] / n[x], largest[x], up[x], down[x] | "sort -g >> " summary
  }' "$dir/menisci_000.csv" $(ls "$dir"/menisci_[0-9][0-9][0-9].csv | grep -v menisci_000.csv)
{ echo "t,i,j,radius,suction_0,suction,relative_change"; sort -g "$tmp_detail"; } > "$detail.tmp2-$$"
rm -f "$tmp_detail"; mv "$detail.tmp2-$$" "$detail"; mv "$tmp_summary" "$summary"
gnuplot -e "dir='$dir'" scripts/plots/suction_change.gp
awk -F, 'NR > 1 && $4 > m {m = $4; t = $1} END {printf "suction_change.sh: largest |s - s0|/s0 = %.1f %% at t = %s s (loading stage, to t = %s s)\n", 100 * m, t, "'"$t_end"'"}' "$summary"
