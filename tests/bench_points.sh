#!/usr/bin/env bash
# A study's points run apart, as the workflow runs them (issue 16): `wetgrain bench STUDY --points
# plan`, `wetgrain bench point DIR` for each planned point, then `--points collect`, must give the
# tables of the same study run in one piece (--points run), column for column except the
# machine's measures (CPU, wall, memory: scripts/compare-outputs.py). Then the refusals: collect
# before the points ran, a point of another plan, a bad --points, a `bench point` of a directory
# that holds no plan; and a plan made again leaves the files of unchanged points untouched.
#   tests/bench_points.sh BUILD/wetgrain SOURCE_DIR
set -uo pipefail
bin=$1
src=$2
work=$(mktemp -d /tmp/wetgrain-points-XXXXXX)
trap '[[ -n "${KEEP:-}" ]] || rm -rf "$work"' EXIT
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }
cd "$src" || exit 2
study=(work-precision --scene bench/scenes/two_grain_impact.ini --reference analytic --steps 1e-8,5e-9
       --density-scaling 4 --local-damping 0.1 --rtols 1e-6,1e-8 --plots "$src/scripts/plots")

"$bin" bench "${study[@]}" --out "$work/whole" >"$work/whole.log" 2>&1 || fail "the study in one piece failed"
"$bin" bench "${study[@]}" --out "$work/apart" --points plan >"$work/plan.log" 2>&1 || fail "plan failed"
n=$(wc -l <"$work/apart/plan.txt")
[ "$n" -eq 6 ] || fail "plan.txt lists $n points; expected 6 (2 steps, 1 density scaling, 1 local damping, 2 rtols)"
[ ! -e "$work/apart/work_precision.csv" ] || fail "a plan wrote the study's table"
# Collect before the points ran: refused, naming the missing record, and no table written.
if "$bin" bench "${study[@]}" --out "$work/apart" --points collect >"$work/early.log" 2>&1; then
  fail "collect before the points ran succeeded"
fi
grep -q "no record: the point was not run" "$work/early.log" || fail "collect before the points: no clear message ($(tail -1 "$work/early.log"))"
[ ! -e "$work/apart/work_precision.csv" ] || fail "a refused collect wrote the table"
while read -r dir; do
  "$bin" bench point "$dir" >>"$work/points.log" 2>&1 || fail "bench point $dir failed"
done <"$work/apart/plan.txt"
"$bin" bench "${study[@]}" --out "$work/apart" --points collect >"$work/collect.log" 2>&1 || fail "collect failed: $(tail -1 "$work/collect.log")"
for f in work_precision.csv convergence.csv; do
  [ -s "$work/apart/$f" ] || fail "collect wrote no $f"
done
# The same results: compare the two trees with each study's own path replaced.
mkdir -p "$work/cmp/a" "$work/cmp/b"
for side in whole apart; do
  d=$work/cmp/$([ $side = whole ] && echo a || echo b)
  for f in work_precision.csv convergence.csv; do
    sed "s|$work/$side|<OUT>|g" "$work/$side/$f" >"$d/$f"
  done
done
python3 "$src/scripts/compare-outputs.py" "$work/cmp/a" "$work/cmp/b" >"$work/cmp.log" 2>&1 || fail "points run apart differ from the study in one piece: $(cat "$work/cmp.log")"
# A plan made again leaves unchanged points alone; a changed sweep rewrites only its new point.
first=$(head -1 "$work/apart/plan.txt")
before=$(stat -c %Y.%N "$first/point.args")
sleep 1
"$bin" bench "${study[@]/1e-8,5e-9/1e-8,5e-9,2.5e-9}" --out "$work/apart" --points plan >"$work/plan2.log" 2>&1 || fail "second plan failed"
[ "$(stat -c %Y.%N "$first/point.args")" = "$before" ] || fail "a plan made again rewrote an unchanged point ($first)"
[ "$(wc -l <"$work/apart/plan.txt")" -eq 7 ] || fail "the wider sweep's plan does not list 7 points"
# Collect with a point whose arguments differ from the plan's: refused.
echo "--set" >>"$first/point.args"
if "$bin" bench "${study[@]}" --out "$work/apart" --points collect >"$work/stale.log" 2>&1; then
  fail "collect with a changed point.args succeeded"
fi
grep -q "does not hold this study's point" "$work/stale.log" || fail "stale point: no clear message ($(tail -1 "$work/stale.log"))"
# Bad input.
if "$bin" bench "${study[@]}" --out "$work/bad" --points later >"$work/bad.log" 2>&1; then fail "--points later accepted"; fi
grep -q "expected run, plan or collect" "$work/bad.log" || fail "--points later: no clear message"
mkdir -p "$work/empty"
if "$bin" bench point "$work/empty" >"$work/empty.log" 2>&1; then fail "bench point of an empty directory succeeded"; fi
grep -q "point.args: missing or not a planned point" "$work/empty.log" || fail "bench point of an empty directory: no clear message"
[ ! -e "$work/empty/point.txt" ] || fail "bench point of an empty directory wrote a record"
if [ "$failures" -ne 0 ]; then
  echo "bench_points.sh: $failures failures (outputs in $work; KEEP=1 keeps them)"
  exit 1
fi
echo "bench_points.sh: passed"
