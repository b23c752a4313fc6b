#!/usr/bin/env bash
# The explicit step's cost, one build against another, measured alternately in one session (the
# machines are noisy: only ratios taken side by side mean anything).
#
#   scripts/bench-explicit-ab.sh BEFORE_BENCH AFTER_BENCH [rounds] [steps]
#
# BEFORE_BENCH and AFTER_BENCH are two bench_explicit binaries (build/bench/bench_explicit of two
# checkouts). Each round runs both on models/samples/point_a_stiff.sample (592 grains, point A,
# dry and with menisci at s = 90 kPa) and prints the after/before ratio of the time per step;
# the last line gives the median ratio of each mode.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
before=$1; after=$2; rounds=${3:-5}; steps=${4:-4000}
sample=$here/models/samples/point_a_stiff.sample
per_step() {  # binary mode -> us/step
  "$1" "$sample" "$steps" | awk -v m="$2" '$1 == m ":" || ($1 == "uniform" && m == "uniform") {
      for (i = 1; i <= NF; ++i) if ($i ~ /^\(/) { gsub(/[(]/, "", $i); print $i } }'
}
dry=(); wet=()
for ((r = 1; r <= rounds; ++r)); do
  bd=$(per_step "$before" dry); bw=$(per_step "$before" uniform)
  ad=$(per_step "$after" dry); aw=$(per_step "$after" uniform)
  rd=$(awk -v a="$ad" -v b="$bd" 'BEGIN { printf "%.3f", a / b }')
  rw=$(awk -v a="$aw" -v b="$bw" 'BEGIN { printf "%.3f", a / b }')
  echo "round $r: dry $bd -> $ad us/step (ratio $rd); uniform $bw -> $aw us/step (ratio $rw)"
  dry+=("$rd"); wet+=("$rw")
done
median() { printf '%s\n' "$@" | sort -g | awk '{ a[NR] = $1 } END { print (NR % 2) ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2 }'; }
echo "median after/before: dry $(median "${dry[@]}"), uniform $(median "${wet[@]}") (over $rounds rounds of $steps steps)"
