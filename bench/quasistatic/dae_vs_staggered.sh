#!/usr/bin/env bash
# Water as state with the mechanics in equilibrium, two ways (issue 14, deliverable 2): the
# monolithic inertia-free DAE by IDA (`integrator = ida`: force balance algebraic, water
# differential, every switch an event) against the staggered quasi-static integrator
# (`integrator = quasistatic`: the water by CVODE with the grains held, then equilibrium by KINSOL,
# the contact history committed by return mapping), with CVODE's whole system and the explicit
# scheme beside them, on the wetting of test 6.2's 592 stiff grains. First the loading of
# models/collapse.ini (2 -> 10 kPa in 100 us, held 300 us) by the quasi-static integrator; then,
# from that loaded sample, the boundary suction 90 -> 10 kPa in 20 us held WINDOW (default 100 us),
# each integrator once, one after the other, in one invocation of compare.sh. Usage:
#   bench/quasistatic/dae_vs_staggered.sh [BIN] [OUT] [WINDOW]
# RUN_TIMEOUT (seconds, default 900) stops a run that is too slow and reports its rate.
set -euo pipefail
bin=${1:-build/wetgrain}
out=${2:-out/dae_vs_staggered}
window=${3:-100us}
mkdir -p "$out"
"$bin" run models/collapse.ini --set integrator=quasistatic --set "path.segment=ramp 100us p=10kPa" \
  --set "path.segment=hold 300us min=5us" --out "$out/loaded" --overwrite --quiet
RUN_TIMEOUT=${RUN_TIMEOUT:-900} bash bench/quasistatic/compare.sh "$bin" models/collapse.ini "$out/wetting" \
  "quasistatic ida cvode explicit" -- --set sample="$PWD/$out/loaded/final.sample" --set path.initial_p=10kPa \
  --set "path.segment=ramp 20us s=10kPa" --set "path.segment=hold $window min=$window"
