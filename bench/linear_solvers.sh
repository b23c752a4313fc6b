#!/usr/bin/env bash
# The quasi-static integrator's linear algebra (session 12): one scene run with the quasi-static
# integrator for each LU of its Newton matrix -- KLU ordered by COLAMD (SUNDIALS' default, the
# setting before session 12), KLU ordered by AMD (the default now), UMFPACK -- its CPU seconds
# (user + system, /usr/bin/time) and how far its final porosity is from the first one's.
#   usage: bench/linear_solvers.sh [OUT] [SCENE] [SETTINGS...]
#          OUT default out/bench/linear_solvers; SCENE default models/isotropic_loading.ini;
#          SETTINGS: more --set arguments for every run
# Writes OUT/linear_solvers.csv (one row per setting).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/bench/linear_solvers}
scene=${2:-models/isotropic_loading.ini}
shift $(($# > 2 ? 2 : $#))
mkdir -p "$out"
csv=$out/linear_solvers.csv
tmp=$csv.tmp
echo "setting,cpu_seconds,final_porosity,porosity_difference" >"$tmp"
first=
for setting in colamd amd umfpack; do
  case $setting in
    colamd) args=(--set quasistatic.linear_solver=klu --set quasistatic.ordering=colamd) ;;
    amd) args=(--set quasistatic.linear_solver=klu --set quasistatic.ordering=amd) ;;
    umfpack) args=(--set quasistatic.linear_solver=umfpack) ;;
  esac
  dir=$out/$setting
  /usr/bin/time -o "$out/time_$setting.txt" -f "%U %S" build/wetgrain run "$scene" --quiet --set integrator=quasistatic \
    "${args[@]}" "$@" --out "$dir" >"$out/log_$setting.txt" 2>&1
  read -r user sys <"$out/time_$setting.txt"
  n=$(grep -v '^#' "$dir/timeseries.csv" | awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) if ($i == "porosity") c = i } NR > 1 { v = $c } END { print v }')
  [ -z "$first" ] && first=$n
  echo "$setting,$(awk -v a="$user" -v b="$sys" 'BEGIN { print a + b }'),$n,$(awk -v a="$n" -v b="$first" 'BEGIN { d = a - b; print (d < 0 ? -d : d) }')" | tee -a "$tmp"
done
mv "$tmp" "$csv"
echo "linear_solvers.sh: -> $csv"
