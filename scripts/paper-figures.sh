#!/usr/bin/env bash
# Draws every picture of the paper's tests from the outputs of scripts/run-paper.sh.
#   usage: scripts/paper-figures.sh OUT [FIGDIR]      (FIGDIR default OUT/figures)
# Figures of a scene whose output is missing are skipped with a note. Figure numbers are the
# paper's; each goes to FIGDIR/<test>/ (isotropic_loading, collapse, loading_wetting,
# loading_drying, suction_cycles, deviatoric_wetting).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: paper-figures.sh OUT [FIGDIR]}
fig=${2:-$out/figures}
have() { [ -f "$out/$1/timeseries.csv" ] || { echo "paper-figures.sh: $1 not run, its figures skipped"; return 1; }; }
# t of a named state in a run's states.csv
state_t() { awk -F, -v l="$2" '$1 == l { print $2 }' "$out/$1/states.csv"; }
gp() { gnuplot -e "$1" "scripts/plots/$2.gp"; }
svg_png() {  # a PNG copy of an SVG where rsvg-convert is installed
  if command -v rsvg-convert >/dev/null; then rsvg-convert -o "${1%.svg}.png" "$1"; fi
}

# --- 6.1 isotropic loading (Figures 11-13) and 6.2 collapse (Figures 15, 17) ---
if have isotropic_loading; then
  mkdir -p "$fig/isotropic_loading"
  bash scripts/scene-figures.sh "$out/isotropic_loading" isotropic_loading >/dev/null
  cp "$out/isotropic_loading/"{figure11_porosity_vs_p.png,timeline.png,figure12_pore_sizes.png} "$fig/isotropic_loading/"
  scripts/path-states.sh "$out/isotropic_loading" "A:1 B:3 A':5"
  cp "$out/isotropic_loading/states.csv" "$fig/isotropic_loading/states.csv"
fi
if have collapse; then
  mkdir -p "$fig/collapse"
  gp "dir='$out/collapse'" collapse
  cp "$out/collapse/figure17_collapse.png" "$fig/collapse/"
  # Snapshots every 250 us (collapse.ini): 002 is during the hold at 10 kPa, 008 late in the wetting.
  gp "files='$out/collapse/menisci_002.csv $out/collapse/menisci_008.csv'; titles='menisci_002 menisci_008'; out='$fig/collapse/figure15_menisci_suction.png'" menisci_suction
  scripts/path-states.sh "$out/collapse" "A:0 B:2 end:4"
  cp "$out/collapse/states.csv" "$fig/collapse/states.csv"
fi

# --- 6.3 loading-wetting (Figures 19, 21) ---
if have wetting_drying_ACDG && have loading_wetting_AEF; then
  d=$fig/loading_wetting; mkdir -p "$d"
  acdg=$out/wetting_drying_ACDG; aef=$out/loading_wetting_AEF
  scripts/path-states.sh "$acdg" "A:1 C:4 D:6 G:9"
  scripts/path-states.sh "$aef" "A:1 E:3 F:6"
  tC=$(state_t wetting_drying_ACDG C); tD=$(state_t wetting_drying_ACDG D)
  awk -F, 'NR == 1 || $1 != "G"' "$acdg/states.csv" >"$acdg/states_ACD.csv"
  awk -F, 'NR == 1 || $1 == "A" || $1 == "C"' "$acdg/states.csv" >"$acdg/states_AC.csv"
  gp "files='$acdg/timeseries.csv $aef/timeseries.csv'; titles='ACD AEF'; xcol='p'; ycol='s'; tmax='$tD 1'; states='$acdg/states_ACD.csv $aef/states.csv'; out='$d/figure19a_paths.png'; name='Loading-wetting paths in the (p, s) plane (cf. Figure 19a)'" paths
  if have friction_loss; then
    gp "files='$acdg/timeseries.csv $out/friction_loss/timeseries.csv'; titles='AC_(wetting) mu=0_(s=90kPa)'; tmax='$tC 1'; states='$acdg/states_AC.csv'; out='$d/figure19b_porosity_AC.png'; name='Porosity along AC, and with the friction removed at A (cf. Figure 19b)'" paths
  fi
  gp "files='$acdg/timeseries.csv $aef/timeseries.csv'; titles='ACD AEF'; xcol='p'; tmax='$tD 1'; states='$acdg/states_ACD.csv $aef/states.csv'; out='$d/figure19c_porosity_vs_p.png'; name='Porosity along ACD and AEF (cf. Figure 19c)'" paths
  gp "files='$acdg/timeseries.csv $aef/timeseries.csv'; titles='ACD AEF'; tmax='$tD 1'; states='$acdg/states_ACD.csv $aef/states.csv'; out='$d/figure19c_porosity_vs_t.png'; name='Porosity along ACD and AEF against time'" paths
  gp "files='$acdg/pores_001.csv $acdg/pores_004.csv $acdg/pores_006.csv $aef/pores_003.csv $aef/pores_006.csv'; titles='A C D E F'; area='polygon'; out='$d/figure21_pore_sizes.png'" pore_sizes
  cp "$acdg/states.csv" "$d/states_ACDG.csv"; cp "$aef/states.csv" "$d/states_AEF.csv"
  if have friction_loss; then
    scripts/path-states.sh "$out/friction_loss" "A:0 A_mu0:2"; cp "$out/friction_loss/states.csv" "$d/states_mu0.csv"
  fi
fi

# Figure 19c with water as state: AC and AEF wetted from the boundary through the films.
if have wetting_AC_liquid && have loading_wetting_AEF_liquid; then
  d=$fig/loading_wetting; mkdir -p "$d"
  acl=$out/wetting_AC_liquid; aefl=$out/loading_wetting_AEF_liquid
  scripts/path-states.sh "$acl" "A:1 C:3"
  scripts/path-states.sh "$aefl" "A:1 E:3 F:5"
  gp "files='$acl/timeseries.csv $aefl/timeseries.csv'; titles='AC_(water_as_state) AEF_(water_as_state)'; states='$acl/states.csv $aefl/states.csv'; out='$d/figure19c_liquid_porosity_vs_t.png'; name='Porosity along AC and AEF with water as state (cf. Figure 19c)'" paths
  cp "$acl/states.csv" "$d/states_AC_liquid.csv"; cp "$aefl/states.csv" "$d/states_AEF_liquid.csv"
fi

# --- 6.4 loading-drying (Figure 22) ---
if have wetting_drying_ACDG && have wetting_drying_ACHI; then
  d=$fig/loading_drying; mkdir -p "$d"
  acdg=$out/wetting_drying_ACDG; achi=$out/wetting_drying_ACHI
  scripts/path-states.sh "$achi" "A:1 C:4 H:7 I:9"
  [ -f "$acdg/states.csv" ] || scripts/path-states.sh "$acdg" "A:1 C:4 D:6 G:9"
  t1=$(state_t wetting_drying_ACHI C); t2=$(state_t wetting_drying_ACDG C)
  awk -F, 'NR == 1 || $1 != "A"' "$achi/states.csv" >"$achi/states_CHI.csv"
  awk -F, 'NR == 1 || $1 != "A"' "$acdg/states.csv" >"$acdg/states_CDG.csv"
  gp "files='$achi/timeseries.csv $acdg/timeseries.csv'; titles='CHI CDG'; tmin='$t1 $t2'; t0='$t1 $t2'; states='$achi/states_CHI.csv $acdg/states_CDG.csv'; out='$d/figure22_porosity_vs_t.png'; name='Loading-drying from C: porosity along CHI and CDG (cf. Figure 22b)'; xlabel='t after C [ms]'" paths
  gp "files='$achi/timeseries.csv $acdg/timeseries.csv'; titles='CHI CDG'; xcol='s'; tmin='$t1 $t2'; states='$achi/states_CHI.csv $acdg/states_CDG.csv'; out='$d/figure22_porosity_vs_s.png'; name='Loading-drying from C: porosity against suction (cf. Figure 22b)'" paths
  gp "files='$achi/timeseries.csv $acdg/timeseries.csv'; titles='CHI CDG'; xcol='p'; ycol='s'; tmin='$t1 $t2'; states='$achi/states_CHI.csv $acdg/states_CDG.csv'; out='$d/figure22a_paths.png'; name='Loading-drying paths in the (p, s) plane (cf. Figure 22a)'" paths
  cp "$achi/states.csv" "$d/states_ACHI.csv"; cp "$acdg/states.csv" "$d/states_ACDG.csv"
fi

# --- 6.5 suction cycles (Figure 23) ---
if have suction_cycles; then
  d=$fig/suction_cycles; mkdir -p "$d"
  c=$out/suction_cycles
  scripts/path-states.sh "$c" "A:1 C:4 H:7 K:10 L:13 M:16 N:19"
  gp "files='$c/timeseries.csv'; titles='A-C-H-K-L-M-N'; xcol='s'; states='$c/states.csv'; out='$d/figure23_porosity_vs_s.png'; name='Suction cycles at p = 2 kPa: porosity against suction (cf. Figure 23b)'" paths
  gp "files='$c/timeseries.csv'; titles='A-C-H-K-L-M-N'; states='$c/states.csv'; out='$d/figure23_porosity_vs_t.png'; name='Suction cycles at p = 2 kPa: porosity against time'" paths
  cp "$c/states.csv" "$d/states.csv"
fi

# --- 6.6 deviatoric wetting (Figures 28-32) ---
dev=""; devstates=""; devtitles=""
for phi in 10 20 30; do
  if have "deviatoric_wetting_$phi"; then
    case $phi in 10) L=LA ;; 20) L=LB ;; 30) L=LC ;; esac
    scripts/path-states.sh "$out/deviatoric_wetting_$phi" "A:1 $L:3 ${L}C:6"
    dev="$dev $out/deviatoric_wetting_$phi/timeseries.csv"; devstates="$devstates $out/deviatoric_wetting_$phi/states.csv"
    devtitles="$devtitles phi=${phi}deg"
  fi
done
if [ -n "$dev" ]; then
  d=$fig/deviatoric_wetting; mkdir -p "$d"
  gp "files='${dev# }'; titles='${devtitles# }'; states='${devstates# }'; out='$d/figure28_sizes_vs_t.png'" deviatoric
  gp "files='${dev# }'; titles='${devtitles# }'; xcol='s'; ycol='phi_mob'; states='${devstates# }'; out='$d/figure28a_paths.png'; name='Deviatoric paths at p = 2 kPa: phi_mob against suction (cf. Figure 28a)'" paths
  # Figure 29: strains of the wetting stage, from L to the end of the common 3 ms hold after flooding.
  {
    echo "phi_deg,e11,e22,porosity_change,t_L,t_end"
    for phi in 10 20 30; do
      s=$out/deviatoric_wetting_$phi/states.csv
      [ -f "$s" ] || continue
      awk -F, -v phi=$phi 'NR == 2 { next } NR == 3 { l11 = $7; l22 = $8; n = $6; tl = $2 } NR == 4 {
        printf "%s,%.6g,%.6g,%.6g,%s,%s\n", phi, ($7 - l11) / l11, ($8 - l22) / l22, $6 - n, tl, $2 }' "$s"
    done
  } >"$d/figure29.csv"
  gp "table='$d/figure29.csv'; after='3 ms'; out='$d/figure29_strains_vs_phi.png'" figure29
  # Figure 30: porosity against suction, the three deviatoric wettings and the isotropic AC.
  files30=""; titles30=""; tmin30=""; tmax30=""
  for phi in 10 20 30; do
    [ -f "$out/deviatoric_wetting_$phi/states.csv" ] || continue
    case $phi in 10) L=LA ;; 20) L=LB ;; 30) L=LC ;; esac
    files30="$files30 $out/deviatoric_wetting_$phi/timeseries.csv"; titles30="$titles30 phi=${phi}deg"
    tmin30="$tmin30 $(state_t deviatoric_wetting_$phi $L)"; tmax30="$tmax30 1"
  done
  if [ -f "$out/wetting_drying_ACDG/states.csv" ]; then
    files30="$files30 $out/wetting_drying_ACDG/timeseries.csv"; titles30="$titles30 AC_(isotropic)"
    tmin30="$tmin30 0"; tmax30="$tmax30 $(state_t wetting_drying_ACDG C)"
  fi
  gp "files='${files30# }'; titles='${titles30# }'; xcol='s'; tmin='${tmin30# }'; tmax='${tmax30# }'; out='$d/figure30_porosity_vs_s.png'; name='Porosity against suction on wetting (cf. Figure 30)'" paths
  if have deviatoric_wetting_30; then
    lc=$out/deviatoric_wetting_30
    for v in "" _all _negative; do cp "$lc/forces_003$v.svg" "$d/figure31_forces_LC$v.svg"; svg_png "$d/figure31_forces_LC$v.svg"; done
    scripts/orientation-rose.sh "$lc/menisci_003.csv" "$d/figure32_LC"
    scripts/orientation-rose.sh "$lc/menisci_001.csv" "$d/figure32_A"
    gp "rose='$d/figure32_LC_rose.dat'; out='$d/figure32_orientations_LC.png'; name='Capillary-force orientations at LC (phi_mob = 30 deg, s = 90 kPa; cf. Figure 32)'" orientation_rose
    gp "rose='$d/figure32_A_rose.dat'; out='$d/figure32_orientations_A.png'; name='Capillary-force orientations at A (isotropic, s = 90 kPa), for reference'" orientation_rose
  fi
  for phi in 10 20 30; do [ -f "$out/deviatoric_wetting_$phi/states.csv" ] && cp "$out/deviatoric_wetting_$phi/states.csv" "$d/states_$phi.csv"; done
fi
echo "paper-figures.sh: figures in $fig"
