#!/usr/bin/env bash
# The session-3 tables of docs/benchmarks.md ("Session 3: pore gases in CVODE, and carrying on
# through mode switches"): test 6.1 with both integrators and CVODE's event options, the 40-grain
# 10 ms wetting and the 6.2 loading window in liquid and full water modes. One run at a time;
# each row prints wall seconds (from /usr/bin/time) and the stats.json figures the tables quote.
# Expected wall time on the project's 2-core VM: about 9 minutes.
# Usage: scripts/bench-session3.sh [BUILD_DIR] [OUT_DIR]   (defaults: build, out/session3)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-out/session3}
mkdir -p "$out"

row() {  # row NAME wetgrain-run-arguments...
  local name=$1
  shift
  /usr/bin/time -f "%e" -o "$out/$name.time" "$build/wetgrain" run "$@" --quiet --overwrite --out "$out/$name" > "$out/$name.log" 2>&1
  python3 - "$out/$name" "$(cat "$out/$name.time")" <<'EOF'
import csv, json, sys
d, wall = sys.argv[1], sys.argv[2]
s = json.load(open(d + "/stats.json"))
rows = list(csv.DictReader(l for l in open(d + "/timeseries.csv") if not l.startswith("#")))
c = s.get("cvode", {})
e = s.get("cvode_events", {})
def biggest(key):
    values = [abs(float(r[key])) for r in rows if r.get(key) not in (None, "")]
    return "%.2g" % max(values) if values else "-"
last = rows[-1]
print("%-14s wall %6s s | steps %8d | rhs %8d | re-inits %5s | carried on %4s | factorisations %5s | "
      "refreshes %3s | simulated %.3g s | porosity %.10f | suction %s | air %s | vapour %s | "
      "max water balance %s | max air balance %s" % (
          d.split("/")[-1], wall, s["steps"], s["rhs_evaluations"], c.get("reinitialisations", "-"),
          c.get("switches_without_restart", "-"), c.get("klu_factorisations", "-"),
          e.get("pore_geometry_refreshes", "-"), s["simulated_time"], s["final_porosity"],
          last.get("mean_suction", "-"), last.get("air_mass", "-"), last.get("pore_water", "-"),
          biggest("water_balance_error"), biggest("air_balance_error")))
EOF
}

echo "== test 6.1 (models/isotropic_loading.ini)"
row ex61 models/isotropic_loading.ini --set integrator=explicit
row ex61_half models/isotropic_loading.ini --set integrator=explicit --set explicit.time_step=2.5e-9s
row cv61 models/isotropic_loading.ini --set integrator=cvode
row cv61_ec models/isotropic_loading.ini --set integrator=cvode --set cvode.normal_branch=error_control
row cv61_carry models/isotropic_loading.ini --set integrator=cvode --set cvode.restart_after_switches=false
row cv61_carry_g1 models/isotropic_loading.ini --set integrator=cvode --set cvode.restart_after_switches=false \
  --set cvode.setup_gamma_change=1
row cv61_carry_ec models/isotropic_loading.ini --set integrator=cvode --set cvode.restart_after_switches=false \
  --set cvode.normal_branch=error_control
row cv61_carry_r5 models/isotropic_loading.ini --set integrator=cvode --set cvode.restart_after_switches=false \
  --set cvode.rtol=1e-5
row cv61_carry_r7 models/isotropic_loading.ini --set integrator=cvode --set cvode.restart_after_switches=false \
  --set cvode.rtol=1e-7

echo "== 40-grain wetting held 10 ms (bench/wetting_40.ini)"
hold=(--set "path.segment=ramp 20us s=10kPa" --set "path.segment=hold 10ms min=10ms" --set output.interval=100us)
row wet_full_ex bench/wetting_40.ini "${hold[@]}" --set water.mode=full --set integrator=explicit
row wet_full_cv bench/wetting_40.ini "${hold[@]}" --set water.mode=full
row wet_full_cv_f03 bench/wetting_40.ini "${hold[@]}" --set water.mode=full --set cvode.pore_refresh_water_fraction=0.3
row wet_full_cv_f1 bench/wetting_40.ini "${hold[@]}" --set water.mode=full --set cvode.pore_refresh_water_fraction=1
row wet_liq_ex bench/wetting_40.ini "${hold[@]}" --set water.mode=liquid --set integrator=explicit
row wet_liq_cv bench/wetting_40.ini "${hold[@]}" --set water.mode=liquid

echo "== the 6.2 loading window (bench/collapse_window.ini)"
for mode in liquid full; do
  row win_${mode}_ex bench/collapse_window.ini --set water.mode=$mode --set integrator=explicit
  row win_${mode}_cv bench/collapse_window.ini --set water.mode=$mode
  row win_${mode}_carry bench/collapse_window.ini --set water.mode=$mode --set cvode.restart_after_switches=false
done
