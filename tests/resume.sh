#!/usr/bin/env bash
# Checkpoint and resume, checked from outside the process, in every water mode with both
# integrators: a run is stopped by SIGTERM (or SIGKILL after a periodic checkpoint), resumed with
# `wetgrain run --resume DIR`, and every output file compared byte for byte (stats.json without its
# wall times, run.json not at all) with a reference run:
#   explicit: the same run uninterrupted, without checkpoints (so writing them changes nothing);
#   CVODE:    the same run uninterrupted with a checkpoint, so a re-initialisation, at every row
#             (a CVODE stop by signal is taken at an output row).
# Then the workflow's run-or-resume (scripts/run-or-resume.sh) and the refusals: a checkpoint of a
# changed scene, of another version, a complete run.
#   quasistatic: the same run uninterrupted with a checkpoint at every row (a new solver, or in a
#             dynamic episode its integrator's checkpoint).
#   tests/resume.sh BUILD/wetgrain SOURCE_DIR [explicit|cvode|quasistatic|other]   (default: all; CTest runs them apart)
set -uo pipefail
bin=$1
src=$2
part=${3:-all}
want() { [[ $part == all || $part == "$1" ]]; }
work=$(mktemp -d /tmp/wetgrain-resume-XXXXXX)
trap '[[ -n "${KEEP:-}" ]] || rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
small=$src/tests/data/small_loading.ini
wet=$src/bench/wetting_40.ini
short_wet=(--set 'path.segment=ramp 20us s=10kPa' --set 'path.segment=hold 60us min=60us')
# small_loading's path shortened (a ramp, a hold that may end early at equilibrium, a ramp back):
# 8 000 explicit steps, so that the test stays fast under the sanitizers too.
short_small=(--set 'path.segment=ramp 10us p=6kPa' --set 'path.segment=hold 20us min=5us' --set 'path.segment=ramp 10us p=2kPa')

same_outputs() {  # same_outputs A B NAME
  local f bad=0
  [[ "$(ls "$1")" == "$(ls "$2")" ]] || { fail "$3: different files: $(diff <(ls "$1") <(ls "$2") | tr '\n' ' ')"; return; }
  for f in $(ls "$1"); do
    [[ $f == run.json ]] && continue
    if [[ $f == stats.json ]]; then
      cmp -s <(sed 's/wall_seconds": [0-9.e+-]*//g' "$1/$f") <(sed 's/wall_seconds": [0-9.e+-]*//g' "$2/$f") || { fail "$3: $f differs"; bad=1; }
    else
      cmp -s "$1/$f" "$2/$f" || { fail "$3: $f differs"; bad=1; }
    fi
  done
  [[ $bad == 0 ]] && echo "$3: resumed run byte-identical to the reference ($(ls "$1" | wc -l) files)"
}

# signal_when PID DIR SIGNAL ROWS: sends SIGNAL to PID once the time series being written in DIR
# has more than ROWS rows (and, for KILL, once DIR has a checkpoint) or once PID has ended; waits
# for it and sets code to its exit status.
signal_when() {
  local pid=$1 dir=$2 signal=$3 rows=$4 n=0
  for _ in $(seq 400); do
    n=$(cat "$dir"/timeseries.csv.tmp-* 2>/dev/null | grep -vc '^#')
    if (( n > rows )) && { [[ $signal != KILL ]] || [[ -f "$dir/checkpoint.wgc" ]]; }; then break; fi
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.02
  done
  kill -"$signal" "$pid" 2>/dev/null
  wait "$pid"
  code=$?
}

# stop NAME SIGNAL ROWS ARGS...: starts a run and stops it by SIGNAL (signal_when).
stop() {
  local name=$1 signal=$2 rows=$3
  shift 3
  "$bin" run "$@" --quiet --out "$work/$name" >/dev/null 2>"$work/$name.err" &
  signal_when $! "$work/$name" "$signal" "$rows"
}

# case NAME REFERENCE-EXTRA-SETS -- RUN-ARGS...
check() {
  local name=$1 reference_sets=$2 signal=$3 rows=$4
  shift 4
  "$bin" run "$@" $reference_sets --quiet --out "$work/$name.ref" >/dev/null 2>&1 || fail "$name: reference run failed"
  stop "$name" "$signal" "$rows" "$@" $reference_sets
  local want=143
  [[ $signal == KILL ]] && want=137
  [[ $code == "$want" ]] || { fail "$name: exit $code after SIG$signal (expected $want; did it finish first?)"; return; }
  if [[ $signal == TERM ]]; then
    grep -q '"status": "interrupted"' "$work/$name/run.json" || fail "$name: run.json not interrupted"
  fi
  [[ -f "$work/$name/checkpoint.wgc" ]] || { fail "$name: no checkpoint"; return; }
  "$bin" run --resume "$work/$name" --quiet >/dev/null 2>"$work/$name.resume.err" || { fail "$name: resume failed: $(cat "$work/$name.resume.err")"; return; }
  grep -q '"status": "complete"' "$work/$name/run.json" || fail "$name: resumed run.json not complete"
  same_outputs "$work/$name.ref" "$work/$name" "$name"
}

ckpt_row='--set output.checkpoint_interval=1us'
if want explicit; then
check explicit_uniform "" TERM 15 "$small" "${short_small[@]}" --set output.checkpoint_interval=7us
# (Dry steps are the cheapest: a longer final hold keeps the run going past the poll that signals it.)
check explicit_dry "" TERM 15 "$small" "${short_small[@]}" --set 'path.segment=hold 100us min=100us' --set water.mode=dry
check explicit_liquid "" TERM 8 "$wet" --set integrator=explicit "${short_wet[@]}"
check explicit_full "" TERM 8 "$wet" --set integrator=explicit --set water.mode=full "${short_wet[@]}" --set output.checkpoint_interval=25us
check explicit_uniform_killed "" KILL 15 "$small" "${short_small[@]}" --set output.checkpoint_interval=5us
fi
if want cvode; then
check cvode_uniform "$ckpt_row" TERM 15 "$small" "${short_small[@]}" --set integrator=cvode
check cvode_dry "$ckpt_row" TERM 15 "$small" "${short_small[@]}" --set integrator=cvode --set water.mode=dry
check cvode_liquid "--set output.checkpoint_interval=5us" TERM 8 "$wet" "${short_wet[@]}"
check cvode_full "--set output.checkpoint_interval=5us" TERM 8 "$wet" --set water.mode=full "${short_wet[@]}"

fi
if want quasistatic; then
# A checkpoint makes a new quasi-static solver (as CVODE re-initialises): the reference takes one
# at every row. The episode case loses equilibrium near 9.6 degrees and hands over to CVODE (a
# checkpoint inside the episode is CVODE's), then returns (tests/unit/test_run_quasistatic.cpp).
long_qs=(--set integrator=quasistatic --set 'path.segment=ramp 300us p=6kPa' --set 'path.segment=hold 20us min=5us')
check quasistatic_uniform "$ckpt_row" TERM 15 "$small" "${long_qs[@]}"
check quasistatic_dry "$ckpt_row" TERM 15 "$small" "${long_qs[@]}" --set water.mode=dry
check quasistatic_liquid "--set output.checkpoint_interval=5us" TERM 8 "$wet" --set integrator=quasistatic "${short_wet[@]}"
check quasistatic_liquid_flow_step "--set output.checkpoint_interval=5us" TERM 8 "$wet" --set integrator=quasistatic \
  --set quasistatic.water=flow_step "${short_wet[@]}"
check quasistatic_full "--set output.checkpoint_interval=5us" TERM 8 "$wet" --set integrator=quasistatic \
  --set water.mode=full "${short_wet[@]}"
check quasistatic_episode "$ckpt_row" TERM 30 "$small" --set water.mode=dry --set integrator=quasistatic \
  --set quasistatic.drag=false --set quasistatic.dynamics=cvode --set 'path.segment=ramp 100us phi=12deg' \
  --set 'path.segment=hold 3ms min=10us' --set 'path.segment=ramp 50us phi=0deg' --set equilibrium.kinetic_energy=1e-18 \
  --set equilibrium.unbalanced_force=1e-2 --set quasistatic.return_check_interval=10us --set output.interval=5us
fi
if want other; then
# Interrupted twice: the resumed run is stopped again (once it has written more rows) and resumed again.
long=("$small" --set 'path.segment=ramp 10us p=6kPa' --set 'path.segment=hold 60us min=60us')
"$bin" run "${long[@]}" --quiet --out "$work/twice.ref" >/dev/null 2>&1
stop twice TERM 20 "${long[@]}"
first=$(cat "$work/twice"/timeseries.csv.tmp-* | grep -vc '^#')
"$bin" run --resume "$work/twice" --quiet >/dev/null 2>/dev/null &
signal_when $! "$work/twice" TERM $((first + 20))
[[ $code == 143 ]] || fail "twice: the resumed run was not stopped (exit $code)"
"$bin" run --resume "$work/twice" --quiet >/dev/null 2>&1 || fail "twice: second resume failed"
same_outputs "$work/twice.ref" "$work/twice" twice

# The workflow's runs (scripts/run-or-resume.sh): an interrupted run in the directory is resumed
# (its outputs those of the run never stopped); a checkpoint the program refuses (the scene changed
# since) gives a fresh run; a finished run is run again afresh.
ror=$src/scripts/run-or-resume.sh
# stop_ror NAME ROWS SCENE ARGS...: started by the script, as the workflow does (it records its
# arguments beside the run), and stopped by SIGTERM once the run has ROWS rows.
stop_ror() {
  local name=$1 rows=$2
  shift 2
  bash "$ror" "$bin" "$work/$name" "$@" >/dev/null 2>&1 &
  signal_when $! "$work/$name" TERM "$rows"
}
stop_ror ror 20 "${long[@]}"
[[ $code == 143 ]] || fail "run-or-resume: the run was not stopped (exit $code)"
# The same run asked for with other arguments is not resumed (it would keep the checkpoint's).
cp -r "$work/ror" "$work/ror_other"
cp "$work/ror.args" "$work/ror_other.args"
bash "$ror" "$bin" "$work/ror_other" "${long[@]}" --set output.interval=2us >"$work/ror_other.log" 2>&1 ||
  fail "run-or-resume: the run of other arguments failed: $(cat "$work/ror_other.log")"
grep -q 'of other arguments: starting afresh' "$work/ror_other.log" || fail "run-or-resume: other arguments: $(cat "$work/ror_other.log")"
grep -q '"output.interval=2us"' "$work/ror_other/run.json" || fail "run-or-resume: the fresh run is not of the new arguments"
bash "$ror" "$bin" "$work/ror" "${long[@]}" >"$work/ror.log" 2>&1 || fail "run-or-resume: resume failed: $(cat "$work/ror.log")"
grep -q 'resuming it' "$work/ror.log" || fail "run-or-resume: did not resume: $(cat "$work/ror.log")"
same_outputs "$work/twice.ref" "$work/ror" run_or_resume
cp "$small" "$work/ror_scene.ini"
cp "$src/tests/data/small_40.sample" "$work/small_40.sample"
stop_ror ror_changed 10 "$work/ror_scene.ini" --set 'path.segment=ramp 10us p=6kPa' --set 'path.segment=hold 60us min=60us'
sed -i 's/^title = .*/title = changed after the checkpoint/' "$work/ror_scene.ini"
bash "$ror" "$bin" "$work/ror_changed" "$work/ror_scene.ini" --set 'path.segment=ramp 10us p=6kPa' \
  --set 'path.segment=hold 60us min=60us' >"$work/ror_changed.log" 2>&1 || fail "run-or-resume: fresh run failed: $(cat "$work/ror_changed.log")"
grep -q 'refused (exit 2): starting afresh' "$work/ror_changed.log" || fail "run-or-resume: changed scene: $(cat "$work/ror_changed.log")"
grep -q '"status": "complete"' "$work/ror_changed/run.json" || fail "run-or-resume: the fresh run is not complete"
grep -q 'changed after the checkpoint' "$work/ror_changed/timeseries.csv" "$work/ror_changed/scene.ini" 2>/dev/null ||
  fail "run-or-resume: the fresh run is not of the changed scene"
bash "$ror" "$bin" "$work/ror" "${long[@]}" >"$work/ror_again.log" 2>&1 || fail "run-or-resume: rerun of a finished run failed"
grep -q 'resuming' "$work/ror_again.log" && fail "run-or-resume: resumed a finished run"
same_outputs "$work/twice.ref" "$work/ror" run_or_resume_again

# Refusals, each by name with exit 2.
cp "$small" "$work/scene.ini"
cp "$src/tests/data/small_40.sample" "$work/small_40.sample"
stop changed TERM 10 "$work/scene.ini"
sed -i 's/^title = .*/title = changed after the checkpoint/' "$work/scene.ini"
"$bin" run --resume "$work/changed" --quiet >/dev/null 2>"$work/changed.err"
[[ $? == 2 ]] && grep -q 'written for another scene' "$work/changed.err" || fail "changed scene: $(cat "$work/changed.err")"
cp "$small" "$work/scene.ini"
other=$(printf 'wetgrain 0.0.0-other' | od -An -tx1 | tr -d ' \n')  # the text record's hex (coreutils only)
sed -i "s/^run.program t .*/run.program t $other/" "$work/changed/checkpoint.wgc"
"$bin" run --resume "$work/changed" --quiet >/dev/null 2>"$work/version.err"
[[ $? == 2 ]] && grep -q "run.program = 'wetgrain 0.0.0-other': written by another version" "$work/version.err" || fail "version: $(cat "$work/version.err")"
"$bin" run --resume "$work/twice" --quiet >/dev/null 2>"$work/complete.err"
[[ $? == 2 ]] && grep -q 'the run is complete' "$work/complete.err" || fail "complete: $(cat "$work/complete.err")"
"$bin" run --resume "$work/twice" "$small" --quiet >/dev/null 2>"$work/extra.err"
[[ $? == 2 ]] && grep -q 'expected --resume DIR alone' "$work/extra.err" || fail "extra: $(cat "$work/extra.err")"

fi

echo "resume: $failures failures"
[[ $failures == 0 ]]
