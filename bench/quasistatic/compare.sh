#!/usr/bin/env bash
# The quasi-static integrator against the dynamic ones on one scene, in one run (issue 14's
# benchmarks): wall seconds, steps or increments, final porosity, and the ratio to the first
# integrator named (its wall seconds over each one's; "-" when it failed). A run that fails is a row. Usage:
#   bench/quasistatic/compare.sh [BIN] [SCENE] [OUT] [INTEGRATORS] [-- --set key=value ...]
# Defaults: build/wetgrain, models/isotropic_loading.ini (test 6.1), out/bench-quasistatic,
# "explicit quasistatic". Each integrator runs once, one after the other, on the same machine.
# An entry of INTEGRATORS may carry its own settings after '@', comma-separated:
# "quasistatic@quasistatic.water=flow_step" is a row of its own. RUN_TIMEOUT=SECONDS (environment)
# stops a run after that many wall seconds (SIGTERM: it checkpoints and stops); its row then says
# how far it got, so that an integrator too slow to finish still gets a rate.
set -euo pipefail
bin=${1:-build/wetgrain}
scene=${2:-models/isotropic_loading.ini}
out=${3:-out/bench-quasistatic}
integrators=${4:-explicit quasistatic}
shift $(( $# < 4 ? $# : 4 )) || true
[ "${1:-}" = "--" ] && shift
extra=("$@")
[ -x "$bin" ] || { echo "compare.sh: $bin is not an executable (build first: cmake --build build -j2)" >&2; exit 2; }
[ -f "$scene" ] || { echo "compare.sh: no scene $scene" >&2; exit 2; }
mkdir -p "$out"
echo "# $scene on $(uname -n), $(nproc) cores, $(date -u +%Y-%m-%dT%H:%MZ); binary $bin ${extra[*]:-}"
printf '%-40s %10s %10s %14s %12s %10s\n' integrator wall_s steps final_porosity sim_time ratio
base=""
for entry in $integrators; do
  integrator=${entry%%@*}
  own=()
  if [ "$entry" != "$integrator" ]; then
    IFS=',' read -r -a settings <<< "${entry#*@}"
    for kv in "${settings[@]}"; do own+=(--set "$kv"); done
  fi
  dir="$out/${entry//[@=,]/_}"
  limit=()
  # SIGTERM first (a run stops at its next output row and checkpoints); killed a minute later if
  # no row came (CVODE inside a storm of events).
  [ -n "${RUN_TIMEOUT:-}" ] && limit=(timeout --kill-after=60 --signal=TERM "$RUN_TIMEOUT")
  started=$(date +%s.%N)
  status=0
  "${limit[@]}" "$bin" run "$scene" --set integrator="$integrator" "${own[@]}" "${extra[@]}" --out "$dir" --overwrite \
    --quiet > "$dir.log" 2>&1 || status=$?
  if [ "$status" -ne 0 ]; then
    if [ -n "${RUN_TIMEOUT:-}" ] && { grep -q "interrupted by" "$dir.log" || [ "$status" -eq 137 ]; }; then
      python3 - "$dir.log" "$entry" "$started" "$dir" <<'PY'
import csv, glob, re, sys, time
log, entry, started, d = open(sys.argv[1]).read(), sys.argv[2], float(sys.argv[3]), sys.argv[4]
m = re.search(r"interrupted by \S+ at t = ([0-9.eE+-]+) s", log)
how = "stopped"
if m:
    t = float(m.group(1))
else:  # killed: the last row written (the time series is still a temporary file)
    how = "killed (no output row for a minute after SIGTERM)"
    files = glob.glob(d + "/timeseries.csv*")
    lines = [l for l in open(files[0]) if not l.startswith('#')] if files else []
    rows = list(csv.DictReader(lines))
    t = float(rows[-1]['t']) if rows else 0.0
wall = time.time() - started
print("%-40s %10s   %s after %.0f s wall at t = %.4g s (%.3g ms of path per wall minute)" % (
      entry, "timeout", how, wall, t, 6e4 * t / wall if wall > 0 else 0))
PY
      continue
    fi
    # A run that fails (a divergence, say) is a row of the table too; the others still run.
    printf '%-40s %10s   %s\n' "$entry" failed "$(grep 'wetgrain run: ' "$dir.log" | tail -n 1 | cut -c1-160)"
    continue
  fi
  python3 - "$dir/stats.json" "$entry" "${base:-}" "$([ "$entry" = "${integrators%% *}" ] && echo first || echo later)" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
first = sys.argv[4] == "first"
ratio = "%.2f" % (float(sys.argv[3]) / d["wall_seconds"]) if sys.argv[3] else ("1.00" if first else "-")
print("%-40s %10.2f %10d %14.8f %12.6g %10s" % (sys.argv[2], d["wall_seconds"], d["steps"], d["final_porosity"],
      d["simulated_time"], ratio))
q = d.get("quasistatic")
if q:
    print("  quasistatic: %d increments (%d rejected), %d Newton iterations (%d failed solves), %d linear setups, "
          "%d residual evaluations, %d dynamic episodes (%d steps, %.3g s simulated, %.3g s wall)" % (
          q["increments"], q["rejected"], q["newton_iterations"], q["newton_failures"], q["linear_setups"],
          q["residual_evaluations"], q["episodes"], q["dynamic_steps"], q["dynamic_simulated_time"], q["dynamic_wall_seconds"]))
w = d.get("quasistatic_water")
if w:
    print("  water by CVODE: %d advances, %d steps, %d linear setups, %.3g s wall" % (
          w["advances"], w["steps"], w["linear_setups"], w["wall_seconds"]))
b = d.get("water")
if b:
    print("  water: final %.10g m3, balance error %.2g" % (b["final"], b["balance_error"]))
PY
  # The first integrator named is the ratios' base (if it finished).
  if [ -z "$base" ] && [ "$entry" = "${integrators%% *}" ]; then
    base=$(python3 -c "import json;print(json.load(open('$dir/stats.json'))['wall_seconds'])")
  fi
done
