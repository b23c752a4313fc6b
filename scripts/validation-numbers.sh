#!/usr/bin/env bash
# Prints every number docs/validation.md quotes, from the outputs of scripts/run-paper.sh:
# the named states of each run (porosity, l11, l22), the changes between them, the pore
# statistics of Figures 12 and 21, the negative-force shares and contact counts of 6.1-6.2, the
# capillary-force fabric of Figure 32, and each run's wall time and CVODE counts.
#   usage: scripts/validation-numbers.sh [OUT]      (default out/paper; run paper-figures.sh first)
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/paper}
section() { printf '\n== %s\n' "$1"; }
states() {  # run: label porosity l11 l22, and the change of each from the previous state
  [ -f "$out/$1/states.csv" ] || { echo "($1: no states.csv; scripts/paper-figures.sh writes one for a run with named states)"; return; }
  awk -F, 'NR == 1 { print "label,t_ms,p_kPa,s_kPa,phi_deg,porosity,l11_mm,l22_mm,d_porosity,e11,e22"; next }
    { dn = (NR > 2) ? sprintf("%+.5f", $6 - n) : ""; e1 = (NR > 2) ? sprintf("%+.5f", ($7 - a) / a) : ""
      e2 = (NR > 2) ? sprintf("%+.5f", ($8 - b) / b) : ""
      printf "%s,%.4f,%g,%g,%.3g,%.5f,%.5f,%.5f,%s,%s,%s\n", $1, $2 * 1e3, $3 / 1e3, $4 / 1e3, $5 * 180 / 3.141592653589793, $6, $7 * 1e3, $8 * 1e3, dn, e1, e2
      n = $6; a = $7; b = $8 }' "$out/$1/states.csv"
}
column_at() {  # run column t: the value of a timeseries column in the last row with time <= t
  awk -F, -v name="$2" -v t="$3" '/^#/ { next } !h { for (k = 1; k <= NF; ++k) c[$k] = k; h = 1; next }
    $c["t"] <= t + 1e-12 { v = $c[name] } END { print v }' "$out/$1/timeseries.csv"
}
for run in isotropic_loading collapse collapse_control wetting_drying_ACDG loading_wetting_AEF loading_wetting_AEF_liquid \
           wetting_AC_liquid friction_loss wetting_drying_ACHI suction_cycles deviatoric_wetting_10 deviatoric_wetting_20 deviatoric_wetting_30; do
  [ -f "$out/$run/timeseries.csv" ] || continue
  section "$run: states"
  states "$run"
  if [ -f "$out/$run/stats.json" ]; then
    for key in wall_seconds steps simulated_time klu_factorisations reinitialisations final_porosity; do
      { grep -o "\"$key\": [0-9.e+-]*" "$out/$run/stats.json" || true; } | head -1 | tr '\n' ' '
    done
    echo
  fi
done

if [ -f "$out/isotropic_loading/states.csv" ]; then
  section "6.1: negative total normal forces, contacts, largest force (A, at 10 kPa, A')"
  for lt in "A 1" "B 3" "A' 5"; do
    set -- $lt
    t=$(awk -F, -v l="$1" '$1 == l { print $2 }' "$out/isotropic_loading/states.csv")
    echo "$1: negative share $(column_at isotropic_loading negative_normal_fraction "$t"), drawn negative share $(column_at isotropic_loading negative_drawn_fraction "$t"), solid contacts $(column_at isotropic_loading solid_contacts "$t"), coordination $(column_at isotropic_loading coordination "$t"), $(grep -o 'Maximum force: [0-9.e+-]* N' "$out/isotropic_loading/forces_00$2.svg")"
  done
  section "6.1: pores (Figure 12)"
  scripts/pore-stats.sh A="$out/isotropic_loading/pores_001.csv" 10kPa="$out/isotropic_loading/pores_003.csv" A_unloaded="$out/isotropic_loading/pores_005.csv"
fi
if [ -f "$out/collapse/states.csv" ]; then
  section "6.2: contacts and forces before and after wetting (Figure 16), kinetic energy (Figure 17)"
  for lt in "A 0" "B 2" "end 4"; do
    set -- $lt
    t=$(awk -F, -v l="$1" '$1 == l { print $2 }' "$out/collapse/states.csv")
    echo "$1 (t = $t s): solid contacts $(column_at collapse solid_contacts "$t"), coordination $(column_at collapse coordination "$t"), mean suction $(column_at collapse mean_suction "$t") Pa, negative share $(column_at collapse negative_normal_fraction "$t")"
  done
  # The contacts Figure 16 draws (above 15 % of the largest force): loaded, the end of the 10 kPa
  # stage and the end; the control at its end.
  tb=$(awk -F, '$1 == "B" { print $2 }' "$out/collapse/states.csv")
  t10=$(awk -F, '$1 == "end" { print $2 }' "$out/collapse/states.csv")
  tend=$(column_at collapse t 1e99)  # the last row's time
  echo "force network (scripts/force-network.py: t, solid contacts, largest force, contacts drawn above 15 % of it):"
  scripts/force-network.py "$out/collapse" "$tb" "$t10" "$tend" | tail -n +2 | sed 's/^/  wetted  /'
  [ -f "$out/collapse_control/snapshot.pvd" ] &&
    scripts/force-network.py "$out/collapse_control" "$tb" "$tend" | tail -n +2 | sed 's/^/  control /'
  last=$(ls "$out"/collapse/forces_[0-9][0-9][0-9].svg | tail -1)
  echo "largest force after wetting ($(basename "$last")): $(grep -o 'Maximum force: [0-9.e+-]* N' "$last")"
  awk -F, '/^#/ { next } !h { for (k = 1; k <= NF; ++k) c[$k] = k; h = 1; next }
    $c["segment"] >= 2 && $c["kinetic_energy"] > ke { ke = $c["kinetic_energy"]; tk = $c["t"] }
    END { printf "largest kinetic energy while wetting: %g J at t = %g s\n", ke, tk }' "$out/collapse/timeseries.csv"
fi
if [ -f "$out/wetting_drying_ACDG/states.csv" ] && [ -f "$out/loading_wetting_AEF/states.csv" ]; then
  section "6.3: pores (Figure 21)"
  a=$out/wetting_drying_ACDG; e=$out/loading_wetting_AEF
  scripts/pore-stats.sh A="$a/pores_001.csv" C="$a/pores_004.csv" D="$a/pores_006.csv" E="$e/pores_003.csv" F="$e/pores_006.csv"
  section "6.3: the largest porosity on AC (the expansion's peak) and when"
  awk -F, '/^#/ { next } !h { for (k = 1; k <= NF; ++k) c[$k] = k; h = 1; next }
    $c["segment"] <= 3 && $c["porosity"] > n { n = $c["porosity"]; tn = $c["t"] } END { printf "peak porosity %.5f at t = %.4f ms\n", n, tn * 1e3 }' "$a/timeseries.csv"
fi
for phi in 30 20 10; do
  f=$out/deviatoric_wetting_$phi/menisci_003.csv
  [ -f "$f" ] || continue
  section "6.6: capillary-force fabric at L (phi_mob = $phi deg) and at A (Figure 32)"
  scripts/orientation-rose.sh "$f" "/tmp/validation_$$_L"; cat "/tmp/validation_$$_L_fabric.csv"
  scripts/orientation-rose.sh "$out/deviatoric_wetting_$phi/menisci_001.csv" "/tmp/validation_$$_A"; sed 1d "/tmp/validation_$$_A_fabric.csv" | sed 's/^/at A: /'
  rm -f /tmp/validation_$$_*
done
if [ -f "$out/deviatoric_wetting_30/timeseries.csv" ]; then
  section "6.6: rate of l22 over the last 0.5 ms of each flooded hold (still failing?)"
  for phi in 10 20 30; do
    ts=$out/deviatoric_wetting_$phi/timeseries.csv
    [ -f "$ts" ] || continue
    awk -F, -v phi=$phi '/^#/ { next } !h { for (k = 1; k <= NF; ++k) c[$k] = k; h = 1; next }
      { t[NR] = $c["t"]; l[NR] = $c["l22"]; n = NR }
      END { for (k = n; k > 1 && t[k] > t[n] - 5e-4; --k); printf "phi %s: dl22/l22 per ms over the last 0.5 ms: %+.5f\n", phi, (l[n] - l[k]) / l[k] / ((t[n] - t[k]) * 1e3) }' "$ts"
  done
fi

# The wetting paths: porosity and core porosity at each named state, the solid contacts and
# menisci there, and for water as state the mean meniscus suction, the flooded pores and the
# largest water-balance error over the run.
at_states() {  # run: each state's porosity, core porosity, solid contacts, menisci (and liquid-mode columns)
  [ -f "$out/$1/states.csv" ] || return 0
  section "$1: porosity and core porosity at its states"
  for lt in $(awk -F, 'NR > 1 { print $1 "@" $2 }' "$out/$1/states.csv"); do
    l=${lt%@*}; t=${lt#*@}
    echo "$l: porosity $(column_at "$1" porosity "$t"), core $(column_at "$1" core_porosity "$t"), solid contacts $(column_at "$1" solid_contacts "$t"), menisci $(column_at "$1" menisci "$t"), mean suction $(column_at "$1" mean_suction "$t") Pa, flooded pores $(column_at "$1" flooded_pores "$t")"
  done
  awk -F, '/^#/ { next } !h { for (k = 1; k <= NF; ++k) c[$k] = k; h = 1; next }
    { e = $c["water_balance_error"]; e = e < 0 ? -e : e; if (e > m) m = e; q = $c["core_porosity"]; if (q > qm) qm = q; n = $c["porosity"]; if (n > nm) { nm = n; tn = $c["t"] } }
    END { printf "largest |water_balance_error| %g; peak porosity %.5f at t = %.4g ms; peak core porosity %.5f\n", m, nm, tn * 1e3, qm }' "$out/$1/timeseries.csv"
}
for run in wetting_drying_ACDG loading_wetting_AEF loading_wetting_AEF_liquid wetting_AC_liquid friction_loss collapse collapse_control; do
  at_states "$run"
done
