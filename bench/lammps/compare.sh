#!/usr/bin/env bash
# wetgrain against LAMMPS on the same dry isotropic loading of the same grains, in one go
# (bench/lammps/README.md says what is compared and what differs).
#
#   bench/lammps/compare.sh [OUT]
#
# OUT (default: a new /tmp/wetgrain-lammps.XXXXXX) receives every run's directory, runs.tsv,
# table.md and table.json. Environment:
#   WETGRAIN=path   the wetgrain binary (default: build/wetgrain of this checkout)
#   LMP=name        the LAMMPS binary (default: lmp, Debian's lammps package)
#   ROUNDS=N        rounds of the whole-path runs, in alternating order (default 2); the table
#                   gives each run's fastest round and the spread (the machine is shared)
#   CVODE=0         skip the window rows (default 1): wetgrain CVODE is far too slow for the whole
#                   path (README.md), so it runs the first 20 us (the hold at 2 kPa) beside wetgrain
#                   explicit and LAMMPS on the same window
#   REFRESH=N       steps between boundary walks in LAMMPS (default 50, wetgrain's)
#   QUASISTATIC=0   skip wetgrain's quasi-static integrator on the whole path (default 1: once)
#   NICE=N          niceness of every run (default 10; the same for both codes)
# Needs LAMMPS with its GRANULAR and PYTHON packages and the LAMMPS Python module
# (apt-get install -y lammps python3-lammps). Nothing in wetgrain's build or tests uses LAMMPS.
set -euo pipefail
export PYTHONDONTWRITEBYTECODE=1  # no __pycache__ in the source tree (LAMMPS imports wgsample.py)

here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
root=$(cd "$here/../.." && pwd)
wetgrain=${WETGRAIN:-$root/build/wetgrain}
lmp=${LMP:-lmp}
rounds=${ROUNDS:-2}
cvode=${CVODE:-1}
refresh=${REFRESH:-50}
niceness=${NICE:-10}

if ! command -v "$lmp" > /dev/null 2>&1; then
  echo "compare.sh: LAMMPS is not installed ('$lmp' not found): apt-get install -y lammps python3-lammps" >&2
  echo "compare.sh: (only this benchmark needs it; wetgrain's build and tests do not)" >&2
  exit 3
fi
lmp_help=$("$lmp" -h 2>/dev/null || true)
if ! grep -q "GRANULAR" <<< "$lmp_help" || ! grep -q "PYTHON" <<< "$lmp_help"; then
  echo "compare.sh: '$lmp' lacks the GRANULAR or PYTHON package (Debian's lammps has both)" >&2
  exit 3
fi
if ! printf 'python wg_check here """\nimport lammps\ndef wg_check():\n  pass\n"""\n' |
    "$lmp" -screen none -log none > /dev/null 2>&1; then
  echo "compare.sh: LAMMPS's Python cannot import the lammps module: apt-get install -y python3-lammps" >&2
  exit 3
fi
if [ ! -x "$wetgrain" ]; then
  echo "compare.sh: no wetgrain binary at $wetgrain (build it, or set WETGRAIN=path)" >&2
  exit 3
fi

out=${1:-$(mktemp -d /tmp/wetgrain-lammps.XXXXXX)}
mkdir -p "$out"
out=$(cd "$out" && pwd)
: > "$out/runs.tsv"
machine="$(nproc) cores ($(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2 | sed 's/^ //')), LAMMPS $(sed -n 's/^Large-scale[^-]*- //p' <<< "$lmp_help")"
echo "compare.sh: results in $out"
echo "compare.sh: $machine; load average $(cut -d' ' -f1-3 /proc/loadavg) at the start"
echo "$machine" > "$out/machine.txt"
echo "load average at the start: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/machine.txt"

# The same grains for both: the sample without its contact history (LAMMPS cannot read it).
python3 "$here/wgsample.py" to-lammps "$root/models/samples/point_a_stiff.sample" \
  --data "$out/grains.data" --plain "$out/start.sample" --params "$out/params.json"
skin=$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1]))["skin"])' "$out/params.json")

measure() {  # wetgrain's measures of a sample file, into DIR/measure
  "$wetgrain" run "$here/measure.ini" --set "sample=$1" --out "$2/measure" --quiet --overwrite > /dev/null 2>&1
}
mkdir -p "$out/start"
measure "$out/start.sample" "$out/start"

# timed LOG COMMAND...: runs COMMAND with its output in LOG; sets rc, wall, cpu (user + sys).
timed() {
  local log=$1
  shift
  local tf
  tf=$(mktemp)
  rc=0
  { TIMEFORMAT='%R %U %S'; time nice -n "$niceness" "$@" > "$log" 2>&1 || rc=$?; } 2> "$tf"
  read -r wall user sys < "$tf"
  rm -f "$tf"
  cpu=$(echo "$user + $sys" | bc -l)
}

record() {  # GROUP ROUND NAME CODE DIR
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$1" "$2" "$3" "$4" "$wall" "$cpu" "$5" >> "$out/runs.tsv"
}

run_wetgrain() {  # GROUP ROUND NAME DIR [--set ...]
  local group=$1 round=$2 name=$3 dir=$4 code=wetgrain
  shift 4
  echo "compare.sh: [$group $round] $name ..."
  timed "$dir.log" "$wetgrain" run "$here/dry_loading.ini" --set "sample=$out/start.sample" "$@" \
    --out "$dir" --quiet --overwrite
  if [ "$rc" = 0 ]; then
    measure "$dir/final.sample" "$dir"
  else
    code=failed  # the table says so, with wetgrain's message (in $dir.log)
    echo "compare.sh: $name failed (exit $rc): $(tail -n 1 "$dir.log" | cut -c1-300)"
  fi
  record "$group" "$round" "$name" "$code" "$dir"
}

run_lammps() {  # GROUP ROUND NAME DIR PAIR [-var NAME VALUE ...]
  local group=$1 round=$2 name=$3 dir=$4 pair=$5
  shift 5
  echo "compare.sh: [$group $round] $name ..."
  mkdir -p "$dir"
  timed "$dir.log" "$lmp" -in "$here/in.dry_loading" -var here "$here" -var data "$out/grains.data" \
    -var params "$out/params.json" -var out "$dir" -var pair "$pair" -var refresh "$refresh" \
    -var skin "$skin" "$@" -log "$dir/log.lammps" -screen none -nocite
  if [ "$rc" != 0 ]; then
    echo "compare.sh: $name failed (exit $rc); see $dir/log.lammps" >&2
    exit 1
  fi
  python3 "$here/wgsample.py" to-sample "$dir/final.dump" --out "$dir/final.sample"
  measure "$dir/final.sample" "$dir"
  record "$group" "$round" "$name" "lammps" "$dir"
}

# The whole path: hold 2 kPa 20 us, ramp to 10 kPa in 100 us, hold 1 ms (448 000 steps of 2.5 ns),
# ROUNDS times, the order reversed every other round.
path_run() {  # ROUND INDEX
  local r=$1
  case $2 in
    1) run_wetgrain path "$r" "wetgrain explicit" "$out/wetgrain_explicit_$r" ;;
    2) run_lammps path "$r" "LAMMPS granular (hooke, damping velocity)" "$out/lammps_granular_$r" granular ;;
    3) run_lammps path "$r" "LAMMPS gran/hooke/history" "$out/lammps_hooke_$r" hooke ;;
    4) run_wetgrain path "$r" "wetgrain explicit, LAMMPS-like law (K_D = K_N, no spin damping)" \
         "$out/wetgrain_lammps_like_$r" \
         --set contact.unloading_stiffness=9800N/m --set contact.global_rotational_damping=0 ;;
  esac
}
for ((r = 1; r <= rounds; ++r)); do
  if ((r % 2)); then order="1 2 3 4"; else order="4 3 2 1"; fi
  for k in $order; do
    path_run "$r" "$k"
    if [ "$r" = 1 ] && [ "$k" = 1 ]; then
      # LAMMPS's boundary walk (wgsample.py) against wetgrain's own, at the start and the end.
      last_snapshot=$(ls "$out/wetgrain_explicit_1"/snapshot_grains_*.vtp | tail -n 1)
      python3 "$here/wgsample.py" check-walk "$out/start.sample" "$out/wetgrain_explicit_1/snapshot_grains_000000.vtp"
      python3 "$here/wgsample.py" check-walk "$out/wetgrain_explicit_1/final.sample" "$last_snapshot"
    fi
  done
done

if [ "${QUASISTATIC:-1}" != 0 ]; then
  # wetgrain's quasi-static integrator (overdamped increments) on the whole path, once: the
  # integrator a user would pick against LAMMPS's damped dynamics for a quasi-static loading.
  run_wetgrain path 1 "wetgrain quasistatic" "$out/wetgrain_quasistatic" --set integrator=quasistatic
fi
if [ "$cvode" != 0 ]; then
  # The window: the first 20 us only (8 000 steps of 2.5 ns), where CVODE can be afforded.
  window=(--set "path.segment=hold 20us min=20us")
  run_wetgrain window 1 "wetgrain explicit" "$out/window_wetgrain_explicit" "${window[@]}"
  run_lammps window 1 "LAMMPS granular (hooke, damping velocity)" "$out/window_lammps_granular" granular \
    -var ramp 0 -var hold1 0
  run_wetgrain window 1 "wetgrain CVODE" "$out/window_wetgrain_cvode" --set integrator=cvode "${window[@]}"
fi
echo "load average at the end: $(cut -d' ' -f1-3 /proc/loadavg)" >> "$out/machine.txt"

echo
python3 "$here/report.py" "$out"
