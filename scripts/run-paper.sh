#!/usr/bin/env bash
# Every numerical test of Gili & Alonso (2002), sections 6.1-6.6, and every picture drawn from them.
#   usage: scripts/run-paper.sh [OUT]          (default OUT = out/paper)
# Builds wetgrain if needed, runs each paper scene of models/ one after another (under nice) into
# OUT/<scene>/, then draws the figures into OUT/figures/ (scripts/paper-figures.sh).
# Expected wall time on the project's 2-core VM (session 10, 2026-12-17, two halves run at a time
# with WETGRAIN_SCENES): about 23 minutes one scene after another -- 6.1 235 s, 6.2 357 s and its
# control 425 s, the soft scenes 14-99 s each, all with the explicit scheme (per scene: the "Run
# time" line of each models/*.ini, and OUT/run-paper.log).
# WETGRAIN_SCENES="a b" runs only those scenes (names of models/*.ini, in that order);
# WETGRAIN_REUSE=1 keeps a scene's finished output (its stats.json newer than its scene file).
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/paper}
scenes=${WETGRAIN_SCENES:-"isotropic_loading collapse collapse_control wetting_drying_ACDG loading_wetting_AEF
  loading_wetting_AEF_liquid friction_loss wetting_AC_liquid wetting_drying_ACHI suction_cycles deviatoric_wetting_10
  deviatoric_wetting_20 deviatoric_wetting_30"}
if [ ! -x build/wetgrain ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
cmake --build build -j"${WETGRAIN_JOBS:-1}" --target wetgrain >/dev/null
mkdir -p "$out"
log="$out/run-paper.log"
echo "# run-paper.sh $(date -u +%FT%TZ) on $(nproc) cores" >>"$log"
for name in $scenes; do
  scene="models/$name.ini"
  sets=()
  if [ "$name" = collapse_control ]; then
    # 6.2's control: the same loading, then s = 90 kPa held as long as the two wetting stages.
    scene=models/collapse.ini
    sets=(--set "path.segment=ramp 100us p=10kPa" --set "path.segment=hold 300us min=5us"
          --set "path.segment=hold 2.04ms min=2.04ms" --set output.snapshot_interval=0)
  fi
  [ -f "$scene" ] || { echo "run-paper.sh: no scene $scene" >&2; exit 2; }
  if [ "${WETGRAIN_REUSE:-0}" = 1 ] && [ "$out/$name/stats.json" -nt "$scene" ]; then
    echo "run-paper.sh: $name: kept (WETGRAIN_REUSE=1)"
    continue
  fi
  echo "run-paper.sh: $name ..."
  start=$(date +%s)
  nice build/wetgrain run "$scene" "${sets[@]}" --out "$out/$name" --quiet --overwrite
  echo "$name $(( $(date +%s) - start )) s" >>"$log"
done
bash scripts/paper-figures.sh "$out"
echo "run-paper.sh: outputs in $out/<scene>/, figures in $out/figures/, wall times in $log"
