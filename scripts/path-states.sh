#!/usr/bin/env bash
# The named states of a run (the paper's points A, C, D, ...): the row of timeseries.csv at the end
# of each path segment named, written as DIR/states.csv (label,t,p,s,phi_mob,porosity,l11,l22).
#   usage: scripts/path-states.sh DIR "A:0 C:2 D:4"
# LABEL:K names the state at the end of segment K (1-based, as in the snapshot labels and the
# snapshot files: forces_00K.svg, pores_00K.csv); K = 0 is the start (t = 0).
set -euo pipefail
dir=${1:?usage: path-states.sh DIR "LABEL:K ..."}
spec=${2:?usage: path-states.sh DIR "LABEL:K ..."}
[ -f "$dir/timeseries.csv" ] || { echo "path-states.sh: $dir/timeseries.csv not found" >&2; exit 2; }
awk -F, -v spec="$spec" -v out="$dir/states.csv.tmp" '
  BEGIN { n = split(spec, items, " ") }
  /^#/ { next }
  !header { for (k = 1; k <= NF; ++k) col[$k] = k; header = 1; next }
  {
    seg = $col["segment"] + 1
    if (!have_first) { first = $0; have_first = 1 }
    last[seg] = $0   # the last row of segment seg (1-based) is its end
  }
  END {
    print "label,t,p,s,phi_mob,porosity,l11,l22" > out
    for (k = 1; k <= n; ++k) {
      split(items[k], lk, ":")
      row = lk[2] == 0 ? first : last[lk[2]]
      if (row == "") { print "path-states.sh: no segment " lk[2] " in the run (state " lk[1] ")" > "/dev/stderr"; exit 2 }
      split(row, f, ",")
      print lk[1] "," f[col["t"]] "," f[col["p"]] "," f[col["s"]] "," f[col["phi_mob"]] "," f[col["porosity"]] "," f[col["l11"]] "," f[col["l22"]] > out
    }
  }' "$dir/timeseries.csv"
mv "$dir/states.csv.tmp" "$dir/states.csv"
