#!/usr/bin/env bash
# Byte-identity check for refactors that must not change results.
#
#   scripts/same-outputs.sh run BINARY OUT [quick|full]   run the reference cases with BINARY into OUT
#   scripts/same-outputs.sh compare REF NEW              compare two such directories file by file
#
# The cases: tests/data/small_loading.ini and bench/wetting_40.ini (liquid and full water) with the
# explicit, CVODE and quasi-static integrators; the first 1 kPa of test 6.1's loading with the
# quasi-static one (the menisci at a uniform suction); and test 6.1 (models/isotropic_loading.ini)
# with the explicit scheme: `quick` runs it over its first 30 us only (about 20 s), `full` the whole
# scene (about 7 minutes).
# Every output file must be identical except the wall-clock fields: run.json is compared without its
# pid/started/updated/command lines and stats.json with its wall_seconds values blanked.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)

case "${1:-}" in
run)
  bin=$(readlink -f "$2"); out=$3; mode=${4:-quick}
  mkdir -p "$out"
  go() {  # name scene args...
    local name=$1 scene=$2; shift 2
    "$bin" run "$scene" "$@" --out "$out/$name" --overwrite >"$out/$name.log" 2>&1 \
      || { echo "same-outputs: $name failed (see $out/$name.log)" >&2; return 1; }
  }
  cd "$here"
  go small_loading_explicit tests/data/small_loading.ini --set integrator=explicit
  go small_loading_cvode tests/data/small_loading.ini --set integrator=cvode
  go small_loading_quasistatic tests/data/small_loading.ini --set integrator=quasistatic
  for w in liquid full; do
    for i in explicit cvode quasistatic; do
      go "wetting_40_${w}_$i" bench/wetting_40.ini --set water.mode=$w --set integrator=$i
    done
  done
  if [ "$mode" = full ]; then
    go isotropic_loading_explicit models/isotropic_loading.ini --set integrator=explicit
  else
    go isotropic_loading_explicit_30us models/isotropic_loading.ini --set integrator=explicit \
      --set "path.segment=hold 10us min=10us" --set "path.segment=ramp 20us p=4kPa"
  fi
  # The quasi-static integrator with the menisci at a uniform suction (the point-A preparation's
  # water): test 6.1's first 1 kPa of loading.
  go isotropic_loading_quasistatic_1kPa models/isotropic_loading.ini --set integrator=quasistatic \
    --set "path.segment=hold 10us min=10us" --set "path.segment=ramp 50us p=3kPa"
  echo "same-outputs: cases written to $out"
  ;;
compare)
  ref=$2; new=$3; bad=0; n=0
  while IFS= read -r f; do
    rel=${f#"$ref"/}
    case "$rel" in *.log) continue ;; esac
    n=$((n + 1))
    if [ ! -f "$new/$rel" ]; then echo "missing: $rel"; bad=1; continue; fi
    case "$rel" in
      */run.json) filter='s/^ *"(pid|started|updated|command)".*//' ;;
      */stats.json) filter='s/"wall_seconds": [-+0-9.eE]+/"wall_seconds": X/g' ;;
      *) filter='' ;;
    esac
    if [ -n "$filter" ]; then
      if ! cmp -s <(sed -E "$filter" "$f") <(sed -E "$filter" "$new/$rel"); then
        echo "differs: $rel"; bad=1
      fi
    elif ! cmp -s "$f" "$new/$rel"; then
      echo "differs: $rel"; bad=1
    fi
  done < <(find "$ref" -type f | sort)
  extra=$(cd "$new" && find . -type f ! -name '*.log' | sed 's|^\./||' | while read -r r; do
            [ -f "$ref/$r" ] || echo "$r"; done)
  if [ -n "$extra" ]; then echo "new files: $extra"; bad=1; fi
  if [ $bad = 0 ]; then echo "same-outputs: $n files identical"; else echo "same-outputs: DIFFERENT"; exit 1; fi
  ;;
*)
  sed -n 2,11p "$0"; exit 2 ;;
esac
