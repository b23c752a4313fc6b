#!/usr/bin/env bash
# The cost of a point A against the number of grains (issue 16): `wetgrain generate-sample` at
# each size with each preparation, its CPU seconds (user + system, /usr/bin/time) and peak memory,
# and the state it reaches (porosity, coordination, share of solid contacts on the virgin branch,
# from the sample's header).
#   usage: bench/generator_scaling.sh [OUT] [SIZES] [PREPARATIONS] [LIMIT_S]
#          OUT default out/bench/generator_scaling; SIZES default "300 1000 3000 10000";
#          PREPARATIONS default "quasistatic quasistatic_d1 explicit" (quasistatic: the default
#          protocol; quasistatic_d1: the same with --dilation 1, the deposited placement pressed
#          directly (its LU the default's: KLU to 1 000 grains, UMFPACK above); quasistatic_d1_colamd:
#          that with KLU ordered by COLAMD (before session 12); large: quasistatic_d1 with
#          --path-tolerance 0.45 --rest-chunk 1, the recipe for large samples, with KLU;
#          large_umfpack: the same with UMFPACK (the default's choice above 1 000 grains); large_skin:
#          the recipe of session 13, large with --skin 0.1 and the default's LU; explicit: --integrator
#          explicit); LIMIT_S the wall limit of each (default 3600)
# Prints one row per run and writes OUT/generator_scaling.csv; a run stopped at the limit is a row
# with status 'limit' (SIGTERM, then SIGKILL after 30 s). Soft grains, seed 1.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/bench/generator_scaling}
sizes=${2:-"300 1000 3000 10000"}
preps=${3:-"quasistatic quasistatic_d1 explicit"}
limit=${4:-3600}
mkdir -p "$out"
csv=$out/generator_scaling.csv
tmp=$csv.tmp
echo "preparation,grains,status,cpu_seconds,wall_seconds,peak_rss_kb,porosity,coordination,virgin_share_percent,increments,rejected,newton_iterations,lu" >"$tmp"
for n in $sizes; do
  for prep in $preps; do
    case $prep in
      quasistatic) args=() ;;
      quasistatic_d1) args=(--dilation 1) ;;
      quasistatic_d1_colamd) args=(--dilation 1 --linear-solver klu --ordering colamd) ;;
      large) args=(--dilation 1 --path-tolerance 0.45 --rest-chunk 1 --linear-solver klu) ;;
      large_umfpack) args=(--dilation 1 --path-tolerance 0.45 --rest-chunk 1 --linear-solver umfpack) ;;
      large_skin) args=(--dilation 1 --path-tolerance 0.45 --rest-chunk 1 --skin 0.1) ;;
      explicit) args=(--integrator explicit) ;;
      *) echo "generator_scaling.sh: unknown preparation '$prep'; expected quasistatic, quasistatic_d1, quasistatic_d1_colamd, large, large_umfpack, large_skin or explicit" >&2; exit 2 ;;
    esac
    sample=$out/soft_${n}_$prep.sample
    status=ok
    /usr/bin/time -o "$out/time_${n}_$prep.txt" -f "%U %S %e %M" timeout -s TERM -k 30 "$limit" \
      build/wetgrain generate-sample --grains "$n" --material soft --seed 1 "${args[@]}" --out "$sample" \
      >"$out/log_${n}_$prep.txt" 2>&1 || status=limit
    read -r user sys wall rss <"$out/time_${n}_$prep.txt" || true
    cpu=$(awk -v a="${user:-0}" -v b="${sys:-0}" 'BEGIN { print a + b }')
    n_at_a=- z=- v=- inc=- rej=- it=- lu=-
    if [ "$status" = ok ] && [ -f "$sample" ]; then
      line=$(grep -m1 "at A: porosity" "$sample" || true)
      n_at_a=$(sed -n 's/.*at A: porosity \([0-9.]*\).*/\1/p' <<<"$line")
      z=$(sed -n 's/.*coordination \([0-9.]*\).*/\1/p' <<<"$line")
      v=$(sed -n 's/.*its largest: \([0-9.]*\) %.*/\1/p' <<<"$line")
      # The quasi-static preparation's counts (the header's second line; none for the explicit one).
      counts=$(sed -n 's/.*(\([0-9]*\) increments, \([0-9]*\) rejected, \([0-9]*\) Newton iterations, [0-9]* factorisations by \([A-Z]*\)).*/\1 \2 \3 \4/p' "$sample" | head -1)
      [ -z "$counts" ] || read -r inc rej it lu <<<"$counts"
    fi
    echo "$prep,$n,$status,$cpu,${wall:-},${rss:-},$n_at_a,$z,$v,$inc,$rej,$it,$lu" | tee -a "$tmp"
  done
done
mv "$tmp" "$csv"
echo "generator_scaling.sh: -> $csv"
