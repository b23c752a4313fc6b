#!/usr/bin/env bash
# Every paper scene with another integrator, beside the explicit scheme's run of run-paper.sh:
# docs/validation.md, "Both integrators".
#   usage: scripts/other-integrators.sh INTEGRATOR [LIMIT_S] [OUT] [PAPER_OUT]
#          INTEGRATOR cvode | quasistatic | ida; LIMIT_S the wall-time limit per scene (default 150);
#          OUT default out/<integrator>; PAPER_OUT the explicit runs (default out/paper)
# Prints one row per scene: finished or stopped at the limit (SIGTERM: the run stops at its next
# output row; the simulated time reached is its time series' last row), the wall seconds, its final porosity and the explicit scheme's.
# WETGRAIN_SCENES="a b" runs only those scenes; WETGRAIN_NO_BUILD=1 uses build/wetgrain as it is
# (the workflow's rule `other_integrator` runs one scene per job this way); WETGRAIN_NO_HEADER=1
# leaves out the header line.
set -euo pipefail
cd "$(dirname "$0")/.."
integrator=${1:?usage: other-integrators.sh cvode|quasistatic|ida [LIMIT_S] [OUT] [PAPER_OUT]}
limit=${2:-150}
out=${3:-out/$integrator}
paper=${4:-out/paper}
scenes=${WETGRAIN_SCENES:-"wetting_drying_ACDG loading_wetting_AEF loading_wetting_AEF_liquid friction_loss
  wetting_AC_liquid wetting_drying_ACHI suction_cycles deviatoric_wetting_10 deviatoric_wetting_20 deviatoric_wetting_30
  isotropic_loading collapse"}
[ "${WETGRAIN_NO_BUILD:-0}" = 1 ] || cmake --build build -j"${WETGRAIN_JOBS:-1}" --target wetgrain >/dev/null
mkdir -p "$out"
final() {  # the porosity and the time of a run's last row (a stopped run: of its temporary time series)
  local f
  f=$(ls -t "$1"/timeseries.csv "$1"/timeseries.csv.tmp-* 2>/dev/null | head -1 || true)
  [ -n "$f" ] || { printf -- "- -"; return; }
  awk -F, '/^#/ { next } !h { for (k = 1; k <= NF; ++k) c[$k] = k; h = 1; next } { n = $c["porosity"]; t = $c["t"] }
           END { if (n != "") printf "%.8f %.6g", n, t; else printf "- -" }' "$f"
}
[ "${WETGRAIN_NO_HEADER:-0}" = 1 ] ||
  printf '%-28s %-9s %8s %12s %12s %12s %s\n' scene status wall_s t_reached_s porosity explicit sim_time_s
for name in $scenes; do
  start=$(date +%s.%N)
  status=finished
  timeout -s TERM -k 60 "$limit" nice build/wetgrain run "models/$name.ini" --set integrator="$integrator" \
    --set output.snapshot_interval=0 --out "$out/$name" --quiet --overwrite >"$out/$name.log" 2>&1 || status=stopped
  wall=$(awk -v a="$start" -v b="$(date +%s.%N)" 'BEGIN { print b - a }')
  read -r n t <<<"$(final "$out/$name")"
  read -r ne te <<<"$(final "$paper/$name")"
  printf '%-28s %-9s %8.1f %12s %12s %12s %s\n' "$name" "$status" "$wall" "$t" "$n" "$ne" "$te"
done
