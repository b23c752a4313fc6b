#!/usr/bin/env bash
# The quasi-static integrator against the dynamic ones on one scene, in one run (issue 14's
# benchmarks): wall seconds, steps or increments, final porosity, and the ratio to the explicit
# scheme. Usage:
#   bench/quasistatic/compare.sh [BIN] [SCENE] [OUT] [INTEGRATORS] [-- --set key=value ...]
# Defaults: build/wetgrain, models/isotropic_loading.ini (test 6.1), out/bench-quasistatic,
# "explicit quasistatic". Each integrator runs once, one after the other, on the same machine.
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
printf '%-12s %10s %10s %14s %12s %10s\n' integrator wall_s steps final_porosity sim_time ratio
base=""
for integrator in $integrators; do
  dir="$out/$integrator"
  "$bin" run "$scene" --set integrator="$integrator" "${extra[@]}" --out "$dir" --overwrite --quiet > "$dir.log" 2>&1 ||
    { echo "compare.sh: $integrator failed (see $dir.log)" >&2; exit 1; }
  python3 - "$dir/stats.json" "$integrator" "${base:-}" <<'PY'
import json, sys
d = json.load(open(sys.argv[1]))
base = float(sys.argv[3]) if sys.argv[3] else d["wall_seconds"]
print("%-12s %10.2f %10d %14.8f %12.6g %10.2f" % (sys.argv[2], d["wall_seconds"], d["steps"], d["final_porosity"],
      d["simulated_time"], base / d["wall_seconds"]))
q = d.get("quasistatic")
if q:
    print("  quasistatic: %d increments (%d rejected), %d Newton iterations (%d failed solves), %d linear setups, "
          "%d residual evaluations, %d dynamic episodes (%d steps, %.3g s simulated, %.3g s wall)" % (
          q["increments"], q["rejected"], q["newton_iterations"], q["newton_failures"], q["linear_setups"],
          q["residual_evaluations"], q["episodes"], q["dynamic_steps"], q["dynamic_simulated_time"], q["dynamic_wall_seconds"]))
PY
  [ -n "$base" ] || base=$(python3 -c "import json;print(json.load(open('$dir/stats.json'))['wall_seconds'])")
done
