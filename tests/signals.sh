#!/usr/bin/env bash
# Signals, checked from outside the process: starts `wetgrain run` on a long hold, sends it a
# signal, and checks the exit code, the one line on stderr, run.json and that no result is left.
#   tests/signals.sh BUILD/wetgrain SOURCE_DIR
set -uo pipefail
bin=$1
scene=$2/tests/data/small_loading.ini
work=$(mktemp -d /tmp/wetgrain-signals-XXXXXX)
trap 'rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

# start NAME ARGS...: a run of 100 ms of hold (minutes of work) in the background; waits until it
# has written run.json and its first rows.
start() {
  local name=$1
  shift
  "$bin" run "${scene_file:-$scene}" --quiet --out "$work/$name" --set "path.segment=${segment:-hold 100ms min=100ms}" "$@" \
    >"$work/$name.out" 2>"$work/$name.err" &
  pid=$!
  for _ in $(seq 100); do
    [[ -f "$work/$name/run.json" ]] && ls "$work/$name"/timeseries.csv.tmp-* >/dev/null 2>&1 && break
    sleep 0.05
  done
  sleep 0.3
}

# check_stopped NAME SIGNAL CODE [MS]: sends SIGNAL, then checks what the run left and that it
# stopped within MS milliseconds (default 2000).
check_stopped() {
  local name=$1 signal=$2 code=$3 limit=${4:-2000}
  local before=$(date +%s%N)
  kill -"$signal" "$pid"
  wait "$pid"
  local got=$?
  local ms=$(( ($(date +%s%N) - before) / 1000000 ))
  [[ $got == "$code" ]] || fail "$name: exit $got after SIG$signal, expected $code"
  (( ms < limit )) || fail "$name: took $ms ms to stop"
  local last
  last=$(tail -n 1 "$work/$name.err")
  [[ "$last" == "wetgrain run: interrupted by SIG$signal at t = "*" s (step "*", segment 1 of 1); no result yet, checkpoint $work/$name/checkpoint.wgc: wetgrain run --resume $work/$name" ]] ||
    fail "$name: last stderr line is '$last'"
  grep -q '"checkpoint": "checkpoint.wgc"' "$work/$name/run.json" || fail "$name: run.json names no checkpoint"
  head -c 22 "$work/$name/checkpoint.wgc" | grep -q '^wetgrain-checkpoint 2' || fail "$name: no checkpoint written"
  grep -q '"status": "interrupted"' "$work/$name/run.json" || fail "$name: run.json does not say interrupted"
  grep -q "\"reason\": \"SIG$signal at t = " "$work/$name/run.json" || fail "$name: run.json gives no reason"
  grep -q "\"exit_code\": $code" "$work/$name/run.json" || fail "$name: run.json lacks exit_code $code"
  [[ -e "$work/$name/timeseries.csv" || -e "$work/$name/stats.json" || -e "$work/$name/final.sample" ]] &&
    fail "$name: an interrupted run left a result"
  echo "$name: SIG$signal -> exit $got in $ms ms; $last"
}

start term_explicit
check_stopped term_explicit TERM 143
start int_explicit
check_stopped int_explicit INT 130
start term_cvode --set integrator=cvode
check_stopped term_cvode TERM 143
start int_cvode --set integrator=cvode --set water.mode=liquid
check_stopped int_cvode INT 130
# The quasi-static integrator stops at output rows; an interval that has run for more than 5 s
# without reaching its row stops between its water advances (here: the soft sample wetted from
# its boundary, water as state, one row at the end of 10 ms: minutes of work).
scene_file=$2/models/wetting_AC_liquid.ini segment="ramp 10ms s=0" start term_quasistatic --set integrator=quasistatic \
  --set output.interval=10ms --set output.snapshot_interval=0
sleep 5
check_stopped term_quasistatic TERM 143 8000

# CVODE and IDA stop at an output row, or inside it once it has taken more than 5 s (one row of
# 1 ms here is minutes of work on the shipped stiff sample). The time they stop at is a step's, not
# a row's or a segment's end (those print with few digits: 2e-05). The CVODE run is then resumed
# from that checkpoint, inside its row, and stopped again further on.
mid_row=(--set output.interval=1ms --set output.snapshot_interval=0)
stopped_time() { sed -n 's/.*interrupted by SIG[A-Z]* at t = \([0-9.e+-]*\) s.*/\1/p' "$work/$1.err" | tail -n 1; }
inside_row() {  # inside_row NAME: stopped at a step inside the first row
  local t
  t=$(stopped_time "$1")
  # How far a run has come when the signal arrives depends on the machine's load (under the
  # sanitizers beside other jobs IDA had reached 8.5e-14 s): any step time in (0, 1 ms) will do.
  [[ $t =~ ^[0-9]\.[0-9]{4,}e-[0-9]+$ ]] && awk -v t="$t" 'BEGIN { exit !(t > 0 && t < 1e-3) }' ||
    fail "$1: stopped at t = '$t', not at a step inside the 1 ms row"
}
# first_row NAME: waits (up to 60 s: the sanitizer builds load the sample slowly) for the row at t = 0.
first_row() {
  for _ in $(seq 600); do
    (( $(cat "$work/$1"/timeseries.csv.tmp-* 2>/dev/null | grep -v '^#' | wc -l) >= 2 )) && return
    sleep 0.1
  done
}
for integrator in cvode ida; do
  scene_file=$2/models/isotropic_loading.ini segment="ramp 1ms p=10kPa" start "mid_row_$integrator" \
    --set integrator=$integrator "${mid_row[@]}"
  first_row "mid_row_$integrator"
  sleep 2
  check_stopped "mid_row_$integrator" TERM 143 8000
  inside_row "mid_row_$integrator"
done
first=$(stopped_time mid_row_cvode)
"$bin" run --resume "$work/mid_row_cvode" --quiet >"$work/mid_row_cvode.out" 2>"$work/mid_row_cvode.err" &
pid=$!
for _ in $(seq 600); do  # the handlers are installed once run.json says running again
  grep -q '"status": "running"' "$work/mid_row_cvode/run.json" 2>/dev/null && break
  sleep 0.1
done
sleep 2
check_stopped mid_row_cvode TERM 143 8000
inside_row mid_row_cvode
second=$(stopped_time mid_row_cvode)
awk -v a="$first" -v b="$second" 'BEGIN { exit !(b > a) }' || fail "resumed mid-row run: stopped at $second, not after $first"
echo "mid_row_cvode resumed from t = $first s, stopped again at t = $second s"

# SIGKILL cannot be caught: run.json stays "running" (the mark of an incomplete run), no result.
start kill_explicit
kill -KILL "$pid"
wait "$pid"
[[ $? == 137 ]] || fail "kill: exit code"
grep -q '"status": "running"' "$work/kill_explicit/run.json" || fail "kill: run.json should still say running"
[[ -e "$work/kill_explicit/timeseries.csv" ]] && fail "kill: left a timeseries.csv"

# A rerun into a stopped run's directory is refused, and --overwrite leaves none of its files.
"$bin" run "$scene" --quiet --out "$work/kill_explicit" --set 'path.segment=hold 1us' >/dev/null 2>"$work/rerun.err"
[[ $? == 2 ]] && grep -q 'holds an earlier run' "$work/rerun.err" || fail "rerun into a killed run was not refused"
"$bin" run "$scene" --quiet --out "$work/term_explicit" --set 'path.segment=hold 1us' --overwrite >/dev/null 2>&1 ||
  fail "--overwrite rerun failed"
grep -q '"status": "complete"' "$work/term_explicit/run.json" || fail "--overwrite rerun is not complete"
ls "$work/term_explicit" | grep -q 'tmp-' && fail "--overwrite left the stopped run's temporary files"

echo "signals: $failures failures"
[[ $failures == 0 ]]
