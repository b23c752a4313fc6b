#!/usr/bin/env bash
# Test 6.2 (models/collapse.ini: 592 stiff grains, water as state) carried to full physical
# equilibrium with the quasi-static integrator. The hold at s = 10 kPa ends only when the grains
# are at rest and every unsubmerged meniscus's suction is within 1 % of the boundary's
# (equilibrium.suction_spread = 0.01), within 100 ms. The flooded stage (s = 0) is held 20 ms: its
# state is stationary 5.4 ms after the step (measured with a 100 ms hold: nothing changes after
# t = 17.7 ms), while a few menisci keep their suction for good (no film path to the boundary), so
# the spread criterion cannot end it. The control loads the same way and then holds s = 90 kPa for
# as long. The explicit scheme runs the first 0.64 ms of the same path (loading, and 200 us of the
# 10 kPa hold): its cost per simulated millisecond, extrapolated to the quasi-static run's
# equilibria (an extrapolation: the explicit step is fixed, so its cost is linear in path time).
#
#   bash bench/quasistatic/collapse_equilibrium.sh [build/wetgrain] [out/collapse_equilibrium]
#
# Writes OUT/wetting and OUT/control (run directories) and prints the table of docs/benchmarks.md,
# "6.2 to full equilibrium".
set -euo pipefail
bin=${1:-build/wetgrain}
out=${2:-out/collapse_equilibrium}
here=$(cd "$(dirname "$0")/../.." && pwd)
mkdir -p "$out"
common=(--set integrator=quasistatic --set equilibrium.suction_spread=0.01 --set output.interval=20us
        --set output.snapshot_interval=0 --overwrite --quiet)
path=(--set "path.segment=ramp 100us p=10kPa" --set "path.segment=hold 300us min=5us")
"$bin" run "$here/models/collapse.ini" "${common[@]}" "${path[@]}" \
  --set "path.segment=ramp 20us s=10kPa" --set "path.segment=hold 100ms min=1ms" \
  --set "path.segment=ramp 20us s=0kPa" --set "path.segment=hold 20ms min=20ms" --out "$out/wetting"
# The control: as long as the wetting took after the loading, at s = 90 kPa.
t_end=$(python3 -c "import json; print(json.load(open('$out/wetting/stats.json'))['simulated_time'])")
hold=$(python3 -c "print('%.6gs' % ($t_end - 400e-6))")
"$bin" run "$here/models/collapse.ini" "${common[@]}" "${path[@]}" \
  --set "path.segment=hold $hold min=$hold" --out "$out/control"
# The explicit scheme on a window of the same path.
"$bin" run "$here/models/collapse.ini" --set integrator=explicit --set output.interval=20us --set output.snapshot_interval=0 \
  --overwrite --quiet "${path[@]}" --set "path.segment=ramp 20us s=10kPa" --set "path.segment=hold 200us min=200us" \
  --out "$out/explicit_window"
python3 - "$out" <<'PY'
import csv, json, sys
out = sys.argv[1]
def rows(run):
    lines = [l for l in open(f"{out}/{run}/timeseries.csv") if not l.startswith('#')]
    return list(csv.DictReader(lines))
def at(rs, t):
    return min(rs, key=lambda r: abs(float(r['t']) - t))
w, c = rows('wetting'), rows('control')
ws = json.load(open(f"{out}/wetting/stats.json")); cs = json.load(open(f"{out}/control/stats.json"))
ends = [0.0]
for k in range(1, len(w)):
    if w[k]['segment'] != w[k - 1]['segment']:
        ends.append(float(w[k - 1]['t']))
ends.append(float(w[-1]['t']))
print("| state | t [ms] | porosity (wetting) | porosity (control) | core (wetting) | core (control) | solid contacts (w / c) | menisci | suction spread | mean suction [kPa] |")
print("|---|---|---|---|---|---|---|---|---|---|")
names = ["A", "loaded (10 kPa)", "held", "s = 10 kPa", "equilibrium at 10 kPa", "s = 0", "equilibrium at s = 0"]
for name, t in zip(names, ends):
    a, b = at(w, t), at(c, t)
    print(f"| {name} | {t*1e3:.3f} | {float(a['porosity']):.5f} | {float(b['porosity']):.5f} | "
          f"{float(a['core_porosity']):.5f} | {float(b['core_porosity']):.5f} | {a['solid_contacts']} / {b['solid_contacts']} | "
          f"{a['menisci']} | {float(a['suction_spread']):.3g} | {float(a['mean_suction'])/1e3:.3g} |")
es = json.load(open(f"{out}/explicit_window/stats.json"))
rate = es['wall_seconds'] / (es['simulated_time'] * 1e3)
print(f"explicit window: {es['simulated_time']*1e3:.3f} ms in {es['wall_seconds']:.1f} s wall ({es['steps']} steps): "
      f"{rate:.1f} s per simulated ms")
for name, t in (("equilibrium at 10 kPa", ends[4]), ("the end (flooded, stationary)", ends[6])):
    print(f"explicit scheme extrapolated to {name} (t = {t*1e3:.2f} ms): {rate * t * 1e3:.0f} s "
          f"({rate * t * 1e3 / 60:.0f} min); quasi-static to the end: {ws['wall_seconds']:.0f} s")
for name, s in (("wetting", ws), ("control", cs)):
    q = s.get('quasistatic', {}); wat = s.get('quasistatic_water', {})
    print(f"{name}: {s['wall_seconds']:.1f} s wall, simulated {s['simulated_time']*1e3:.3f} ms, "
          f"{q.get('increments')} increments, {q.get('episodes')} dynamic episodes, water advances {wat.get('advances')} "
          f"({wat.get('wall_seconds', 0):.1f} s), water balance error {s.get('water', {}).get('balance_error')}")
PY
