#!/usr/bin/env bash
# The measurements behind docs/develop/decisions.md, "Session 4: the wetting collapse".
#   usage: scripts/wetting-checks.sh [dt|rolling|seeds|acceptance|stiff-loose|liquid-long|cycles|consolidation|all] [OUT]
#            (default: all, out/wetting-checks)
#   dt       the explicit step with rolling free: a 200 us hold of the old soft point A and a 40 us
#            hold of the old stiff one at several steps (final porosity, unbalanced force)
#   rolling  the old soft point A (git history: the session-3 generator) re-equilibrated 5 ms with
#            rolling free, then wetted (AC); and AC on the shipped sample with the printed eta_Gtheta
#   seeds    point A from seeds 1, 2 and 3 and their AC wetting (expansion, then net collapse?)
#   acceptance  issue 12's acceptance checks on soft samples of seeds 1 and 3 (made by `seeds`): AC
#            (expansion, net change), mu -> 0, EF against AC, D against F, the suction cycles'
#            steps, and the deviatoric wettings' strains and volume changes
#   stiff-loose  6.2 (models/collapse.ini) and its control with the quasi-static integrator on a looser
#            stiff point A (--dilation 1.15, seed 1: the shipped stiff A since session 13, made again here)
#   liquid-long  AC and AEF with water as state (wetting_AC_liquid.ini, loading_wetting_AEF_liquid.ini)
#            carried 30 ms past the boundary's flooding by the quasi-static integrator, on the shipped
#            soft sample and those of seeds 1 and 3: does the front reach the core, and is EF's
#            collapse still the smaller? (seed 3's AC crawls: docs/develop/next-steps.md)
#   cycles   6.5's suction cycles carried to five (the scene has three) on the shipped soft sample
#            and those of seeds 1 and 3: the steps of the wet and the dry states
#   consolidation  the share of contacts on the virgin branch (scripts/virgin-share.py): the shipped
#            samples, the session-9 ones (git history), and the shipped stiff A loaded
#            quasi-statically to 2.2, 3, 4 and 10 kPa (decisions.md section 8)
# Prints one line per run; about an hour in all on the 2-core VM. The workflow runs each check as
# its own job (workflow/config.yaml, scripts.wetting_checks_*), side by side in one directory.
set -euo pipefail
cd "$(dirname "$0")/.."
what=${1:-all}
out=${2:-out/wetting-checks}
if [ "${WETGRAIN_NO_BUILD:-0}" != 1 ]; then  # the workflow builds first and sets it
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build build -j"${WETGRAIN_JOBS:-2}" --target wetgrain >/dev/null
fi
mkdir -p "$out"
abs=$(cd "$out" && pwd)
w=build/wetgrain
old=6e53088  # the last commit with the session-3 samples
AC=(--set integrator=explicit --set "path.segment=hold 50us min=20us" --set "path.segment=ramp 500us s=1kPa"
    --set "path.segment=step s=0" --set "path.segment=hold 3ms min=500us")
last() { tail -1 "$1/timeseries.csv" | cut -d, -f6,14 | tr , ' '; }
ac_summary() {  # A, the largest porosity, the final one and the net change; the same of the core porosity
  awk -F, '!/^#/ && !h { for (k = 1; k <= NF; ++k) c[$k] = k; h = 1; next } /^#/ { next }
           { n = $c["porosity"]; q = $c["core_porosity"]; if (a == "") { a = n; qa = q }
             if (n > mx) mx = n; if (q > qmx) qmx = q; f = n; qf = q }
           END { printf "A %.5f  peak %.5f  final %.5f  net %+.5f | core: A %.5f  peak %.5f  final %.5f  net %+.5f\n",
                        a, mx, f, f - a, qa, qmx, qf, qf - qa }' "$1/timeseries.csv"
}
run() { local dir=$1; shift; rm -rf "$dir"; "$w" run "$@" --out "$dir" --quiet >/dev/null 2>&1; }
# Checks may run side by side in one directory (the workflow's jobs): a file two of them write
# appears whole or not at all (the generator writes its samples so itself).
show() { git show "$1" >"$2.tmp.$$" && mv "$2.tmp.$$" "$2"; }
if [ "$what" = dt ] || [ "$what" = all ]; then
  show "$old:models/samples/point_a_soft.sample" "$out/old_soft.sample"
  show "$old:models/samples/point_a_stiff.sample" "$out/old_stiff.sample"
  for dt in 1.25e-7 8e-8 5e-8 2.5e-8; do
    run "$out/dt_soft_$dt" models/wetting_drying_ACDG.ini --set sample="$abs/old_soft.sample" --set integrator=explicit \
      --set explicit.time_step="${dt}s" --set "path.segment=hold 200us min=200us"
    echo "soft dt $dt: porosity, unbalanced $(last "$out/dt_soft_$dt")"
  done
  for dt in 5e-9 3e-9 2e-9 1e-9; do
    run "$out/dt_stiff_$dt" models/isotropic_loading.ini --set sample="$abs/old_stiff.sample" --set integrator=explicit \
      --set explicit.time_step="${dt}s" --set "path.segment=hold 40us min=40us"
    echo "stiff dt $dt: porosity, unbalanced $(last "$out/dt_stiff_$dt")"
  done
fi
if [ "$what" = rolling ] || [ "$what" = all ]; then
  show "$old:models/samples/point_a_soft.sample" "$out/old_soft.sample"
  run "$out/old_A" models/wetting_drying_ACDG.ini --set sample="$abs/old_soft.sample" --set integrator=explicit \
    --set "path.segment=hold 5ms min=200us"
  run "$out/old_AC" models/wetting_drying_ACDG.ini --set sample="$abs/old_A/final.sample" "${AC[@]}"
  echo "old point A, rolling free, AC: $(ac_summary "$out/old_AC")"
  run "$out/printed_AC" models/wetting_drying_ACDG.ini "${AC[@]}" --set contact.rotational_damping=printed
  echo "shipped point A, printed eta_Gtheta, AC: $(ac_summary "$out/printed_AC")"
  run "$out/free_AC" models/wetting_drying_ACDG.ini "${AC[@]}"
  echo "shipped point A, rolling free, AC: $(ac_summary "$out/free_AC")"
fi
if [ "$what" = seeds ] || [ "$what" = all ]; then
  for seed in 1 2 3; do
    "$w" generate-sample --grains 592 --seed "$seed" --material soft --out "$out/soft_seed$seed.sample" 2>/dev/null \
      | sed "s/^/seed $seed: /"
    run "$out/AC_seed$seed" models/wetting_drying_ACDG.ini --set sample="$abs/soft_seed$seed.sample" "${AC[@]}"
    echo "seed $seed AC: $(ac_summary "$out/AC_seed$seed")"
  done
fi
if [ "$what" = acceptance ] || [ "$what" = all ]; then
  for seed in 1 3; do
    smp="$abs/soft_seed$seed.sample"
    [ -f "$smp" ] || "$w" generate-sample --grains 592 --seed "$seed" --material soft --out "$smp" >/dev/null 2>&1
    for sc in wetting_drying_ACDG loading_wetting_AEF friction_loss suction_cycles deviatoric_wetting_10 \
              deviatoric_wetting_20 deviatoric_wetting_30; do
      run "$out/seed${seed}_$sc" "models/$sc.ini" --set sample="$smp" --set output.snapshot_interval=0
    done
    d="$out/seed$seed"
    scripts/path-states.sh "${d}_wetting_drying_ACDG" "A:1 C:4 D:6" >/dev/null
    scripts/path-states.sh "${d}_loading_wetting_AEF" "A:1 E:3 F:6" >/dev/null
    scripts/path-states.sh "${d}_friction_loss" "A:0 A0:2" >/dev/null
    scripts/path-states.sh "${d}_suction_cycles" "A:1 C:4 H:7 K:10 L:13 M:16 N:19" >/dev/null
    n() { awk -F, -v l="$2" '$1 == l { print $6 }' "${d}_$1/states.csv"; }
    tC=$(awk -F, '$1 == "C" { print $2 }' "${d}_wetting_drying_ACDG/states.csv")
    awk -F, -v tc="$tC" '/^#/ { next } !h { for (k = 1; k <= NF; ++k) c[$k] = k; h = 1; next }
      $c["t"] <= tc + 1e-12 { n = $c["porosity"]; if (a == "") a = n; if (n > mx) mx = n }
      END { printf "seed '$seed' AC: A %.5f, peak %.5f (%+.5f)\n", a, mx, mx - a }' "${d}_wetting_drying_ACDG/timeseries.csv"
    awk -v a="$(n wetting_drying_ACDG A)" -v c="$(n wetting_drying_ACDG C)" -v d="$(n wetting_drying_ACDG D)" \
        -v e="$(n loading_wetting_AEF E)" -v f="$(n loading_wetting_AEF F)" -v m="$(n friction_loss A0)" -v m0="$(n friction_loss A)" \
        'BEGIN { printf "seed %s: AC %+.5f, mu -> 0 %+.5f, EF %+.5f, D %.5f, F %.5f\n", "'$seed'", c - a, m - m0, f - e, d, f }'
    awk -F, 'NR > 1 { v[$1] = $6 } END { printf "seed '$seed' cycles: wet C %.5f K %.5f M %.5f (steps %+.5f, %+.5f); dry H %.5f L %.5f N %.5f (steps %+.5f, %+.5f)\n",
      v["C"], v["K"], v["M"], v["K"] - v["C"], v["M"] - v["K"], v["H"], v["L"], v["N"], v["L"] - v["H"], v["N"] - v["L"] }' \
      "${d}_suction_cycles/states.csv"
    for phi in 10 20 30; do
      r="${d}_deviatoric_wetting_$phi"
      scripts/path-states.sh "$r" "A:1 L:3 LC:6" >/dev/null
      awk -F, 'NR > 1 { n[$1] = $6; a[$1] = $7; b[$1] = $8 } END { printf "seed '$seed' phi '$phi': wetting e11 %+.4f, e22 %+.4f, dn %+.5f\n",
        (a["LC"] - a["L"]) / a["L"], (b["LC"] - b["L"]) / b["L"], n["LC"] - n["L"] }' "$r/states.csv"
    done
  done
fi
if [ "$what" = stiff-loose ] || [ "$what" = all ]; then
  "$w" generate-sample --grains 592 --seed 1 --material stiff --dilation 1.15 --out "$out/stiff_dil115.sample" 2>/dev/null \
    | sed 's/^/stiff, dilation 1.15: /'
  Q=(--set integrator=quasistatic --set sample="$abs/stiff_dil115.sample" --set output.snapshot_interval=0)
  run "$out/collapse_dil115" models/collapse.ini "${Q[@]}"
  run "$out/collapse_dil115_control" models/collapse.ini "${Q[@]}" --set "path.segment=ramp 100us p=10kPa" \
    --set "path.segment=hold 300us min=5us" --set "path.segment=hold 2.04ms min=2.04ms"
  for r in collapse_dil115 collapse_dil115_control; do
    awk -F, -v name="$r" '/^#/ { next } !h { for (k = 1; k <= NF; ++k) c[$k] = k; h = 1; next }
      { t = $c["t"]; if (t <= 0.0004 + 1e-12) a = $0; if (t <= 0.00142 + 1e-12) b = $0; e = $0 }
      END { split(a, x, ","); split(b, y, ","); split(e, z, ",")
            printf "%s: porosity loaded %.5f, after 1 ms at 10 kPa %.5f, end %.5f; core %.5f -> %.5f; solid contacts %s -> %s\n",
              name, x[c["porosity"]], y[c["porosity"]], z[c["porosity"]], x[c["core_porosity"]], z[c["core_porosity"]],
              x[c["solid_contacts"]], z[c["solid_contacts"]] }' "$out/$r/timeseries.csv"
  done
fi
if [ "$what" = liquid-long ] || [ "$what" = all ]; then
  # The shipped soft sample, then those of seeds 1 and 3 (made by `seeds`, or here).
  for tag in shipped seed1 seed3; do
    L=(--set integrator=quasistatic --set output.snapshot_interval=0 --set output.interval=50us)
    if [ "$tag" != shipped ]; then
      smp="$abs/soft_$tag.sample"
      [ -f "$smp" ] || "$w" generate-sample --grains 592 --seed "${tag#seed}" --material soft --out "$smp" >/dev/null 2>&1
      L+=(--set sample="$smp")
    fi
    run "$out/AC_liquid_long_$tag" models/wetting_AC_liquid.ini "${L[@]}" --set "path.segment=hold 50us min=20us" \
      --set "path.segment=ramp 20us s=0kPa" --set "path.segment=hold 30ms min=30ms" &
    run "$out/AEF_liquid_long_$tag" models/loading_wetting_AEF_liquid.ini "${L[@]}" --set "path.segment=hold 50us min=20us" \
      --set "path.segment=ramp 500us p=4kPa" --set "path.segment=hold 1ms min=100us" --set "path.segment=ramp 20us s=0kPa" \
      --set "path.segment=hold 30ms min=30ms" &
    wait
    for r in AC_liquid_long_$tag:1 AEF_liquid_long_$tag:3; do
      name=${r%:*}; k=${r#*:}
      awk -F, -v name="$name" -v k="$k" '/^#/ { next } !h { for (j = 1; j <= NF; ++j) c[$j] = j; h = 1; next }
        $c["segment"] < k { n0 = $c["porosity"]; q0 = $c["core_porosity"] }
        { if ($c["t"] - t3 >= 0.003 - 1e-12 && !d3 && t3 != "") { n3 = $c["porosity"]; q3 = $c["core_porosity"]; d3 = 1 }
          if ($c["segment"] > k && t3 == "") t3 = $c["t"]; n = $c["porosity"]; q = $c["core_porosity"]; f = $c["flooded_pores"]; s = $c["mean_suction"] }
        END { printf "%s: before wetting %.5f (core %.5f); 3 ms after %.5f (core %.5f); 30 ms after %.5f (core %.5f); flooded pores %s, mean meniscus suction %.0f Pa\n",
                name, n0, q0, n3, q3, n, q, f, s }' "$out/$name/timeseries.csv"
    done
  done
fi
if [ "$what" = cycles ] || [ "$what" = all ]; then
  # 6.5 carried to five cycles (the scene has three), on the shipped soft sample and on those of
  # seeds 1 and 3 (made as `seeds` makes them): do the steps of the wet and the dry states shrink?
  cyc=(--set "path.segment=hold 50us min=20us")
  labels="A:1"
  for k in 1 2 3 4 5; do
    cyc+=(--set "path.segment=ramp 500us s=1kPa" --set "path.segment=step s=0" --set "path.segment=hold 3ms min=500us"
          --set "path.segment=step s=1kPa" --set "path.segment=ramp 500us s=90kPa" --set "path.segment=hold 1ms min=100us")
    labels="$labels W$k:$((6 * k - 2)) D$k:$((6 * k + 1))"
  done
  for seed in 1 3; do
    smp="$abs/soft_seed$seed.sample"
    [ -f "$smp" ] || "$w" generate-sample --grains 592 --seed "$seed" --material soft --out "$smp" >/dev/null 2>&1
  done
  for smp in models/samples/point_a_soft.sample "$abs/soft_seed1.sample" "$abs/soft_seed3.sample"; do
    name=$(basename "$smp" .sample)
    run "$out/cycles5_$name" models/suction_cycles.ini --set sample="$(cd "$(dirname "$smp")" && pwd)/$(basename "$smp")" \
      --set output.snapshot_interval=0 "${cyc[@]}"
    scripts/path-states.sh "$out/cycles5_$name" "$labels" >/dev/null
    awk -F, -v name="$name" 'NR > 1 { v[$1] = $6 }
      END { w = sprintf("%s five cycles: wet %.5f", name, v["W1"]); d = sprintf("dry %.5f", v["D1"])
            for (k = 2; k <= 5; ++k) { w = w sprintf(" %+.5f", v["W" k] - v["W" (k - 1)]); d = d sprintf(" %+.5f", v["D" k] - v["D" (k - 1)]) }
            printf "%s; %s (the first state, then each step)\n", w, d }' "$out/cycles5_$name/states.csv"
  done
fi
if [ "$what" = consolidation ] || [ "$what" = all ]; then
  python3 scripts/virgin-share.py models/samples/point_a_soft.sample models/samples/point_a_stiff.sample
  for m in soft stiff; do
    show "6cd831b:models/samples/point_a_$m.sample" "$out/session9_$m.sample"
    python3 scripts/virgin-share.py "$out/session9_$m.sample"
  done
  for p in 2.2kPa 3kPa 4kPa 10kPa; do
    run "$out/stiff_to_$p" models/isotropic_loading.ini --set integrator=quasistatic --set output.snapshot_interval=0 \
      --set "path.segment=ramp 100us p=$p"
    echo "stiff A loaded quasi-statically to $p: $(python3 scripts/virgin-share.py "$out/stiff_to_$p/final.sample" | cut -d: -f2-)"
  done
fi
