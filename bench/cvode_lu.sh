#!/usr/bin/env bash
# CVODE's (and IDA's) Newton-matrix LU against the number of grains (session 16): the cost-scaling
# study (`wetgrain bench scaling`: lattice samples, the 2 us ramp p 2 -> 2.2 kPa at s = 90 kPa) run
# once with cvode.linear_solver = klu and once with umfpack, and the two tables joined: the CPU
# seconds of each, their ratio, the steps (the same, if the LU changes nothing but the cost) and
# the final porosities.
#   usage: bench/cvode_lu.sh [OUT] [GRAINS] [INTEGRATORS]
#          OUT default out/bench/cvode_lu; GRAINS default 1000,1500,2000,3000,10000;
#          INTEGRATORS default cvode (cvode,ida for both)
# Writes OUT/cvode_lu.csv (one row per integrator and size); the runs under OUT/klu and OUT/umfpack.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/bench/cvode_lu}
grains=${2:-1000,1500,2000,3000,10000}
integrators=${3:-cvode}
mkdir -p "$out"
for lu in klu umfpack; do
  build/wetgrain bench scaling --grains "$grains" --integrators "$integrators" --set cvode.linear_solver=$lu \
    --out "$out/$lu" >"$out/log_$lu.txt" 2>&1
done
csv=$out/cvode_lu.csv
python3 - "$out/klu/scaling.csv" "$out/umfpack/scaling.csv" "$out" >"$csv.tmp" <<'EOF'
import csv, json, os, sys
def table(path):
    with open(path) as f:
        rows = [r for r in csv.DictReader(l for l in f if not l.startswith("#"))]
    return {(r["integrator"], int(r["grains"])): r for r in rows}
def porosity(row):
    stats = os.path.join(row["run_dir"], "stats.json")
    return json.load(open(stats))["final_porosity"] if os.path.exists(stats) else ""
klu, umfpack = table(sys.argv[1]), table(sys.argv[2])
print("integrator,grains,klu_cpu_seconds,umfpack_cpu_seconds,klu_over_umfpack,klu_steps,umfpack_steps,"
      "klu_porosity,umfpack_porosity,klu_status,umfpack_status")
for key in sorted(klu):
    a, b = klu[key], umfpack.get(key)
    if b is None:
        continue
    ratio = float(a["cpu_seconds"]) / float(b["cpu_seconds"]) if a["status"] == b["status"] == "ok" else ""
    print(",".join(str(v) for v in [key[0], key[1], a["cpu_seconds"], b["cpu_seconds"],
                                     f"{ratio:.3g}" if ratio != "" else "", a["steps"], b["steps"],
                                     porosity(a), porosity(b), a["status"], b["status"]]))
EOF
mv "$csv.tmp" "$csv"
cat "$csv"
echo "cvode_lu.sh: -> $csv"
