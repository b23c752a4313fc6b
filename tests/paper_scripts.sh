#!/usr/bin/env bash
# The scripts that turn paper runs into docs/validation.md's numbers:
#  - scripts/force-network.py counts, from a run's contact snapshots, the solid contacts the model's
#    own measure counts in the time series (solid_contacts) at the same times, and at most that
#    many drawn ones (Figure 16's contacts above 15 % of the largest force);
#  - scripts/check-validation-numbers.py (the workflow's rule validation_check) passes the
#    documented numbers against themselves and with other wall times, fails naming the line when
#    one number differs, and checks a run of fewer scenes on the sections it has.
#   tests/paper_scripts.sh BUILD/wetgrain SOURCE_DIR
set -euo pipefail
bin=$(readlink -f "$1")
src=$(readlink -f "$2")
work=$(mktemp -d "${TMPDIR:-/tmp}/wetgrain-paper-scripts-XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "paper_scripts: $*" >&2; exit 1; }

# A 40-grain loading with a contact snapshot every 10 us.
"$bin" run "$src/tests/data/small_loading.ini" --set integrator=explicit --set output.snapshot_interval=10us \
  --set "path.segment=ramp 10us p=6kPa" --set "path.segment=hold 20us min=20us" --out "$work/run" --quiet \
  >"$work/run.log" 2>&1 || fail "the run failed: $(cat "$work/run.log")"
python3 "$src/scripts/force-network.py" "$work/run" >"$work/network.csv"
rows=$(tail -n +2 "$work/network.csv" | wc -l)
[ "$rows" -ge 3 ] || fail "force-network.py printed $rows snapshots, expected at least 3"
while IFS=, read -r t solid largest drawn; do
  expected=$(awk -F, -v t="$t" '/^#/ { next } !h { for (k = 1; k <= NF; ++k) c[$k] = k; h = 1; next }
    { d = $c["t"] - t; if (d < 0) d = -d; if (d <= 1e-9 * (t > 0 ? t : 1) + 1e-15) v = $c["solid_contacts"] } END { print v }' \
    "$work/run/timeseries.csv")
  [ -n "$expected" ] || fail "no time-series row at the snapshot time t = $t s"
  [ "$solid" = "$expected" ] || fail "t = $t s: force-network.py counts $solid solid contacts, the time series $expected"
  [ "$drawn" -ge 1 ] && [ "$drawn" -le "$solid" ] || fail "t = $t s: $drawn drawn contacts of $solid"
done < <(tail -n +2 "$work/network.csv")
if python3 "$src/scripts/force-network.py" "$work/none" >/dev/null 2>"$work/err"; then fail "a missing run was accepted"; fi
grep -q "snapshot.pvd" "$work/err" || fail "a missing run's error does not name the file: $(cat "$work/err")"

check=(python3 "$src/scripts/check-validation-numbers.py")
ref="$src/docs/figures/validation-numbers.txt"
"${check[@]}" "$ref" "$ref" >"$work/same.log" || fail "the reference does not pass against itself: $(cat "$work/same.log")"
sed 's/"wall_seconds": [0-9.]*/"wall_seconds": 1.5/' "$ref" >"$work/wall.txt"
"${check[@]}" "$ref" "$work/wall.txt" >"$work/wall.log" || fail "other wall times fail the check: $(cat "$work/wall.log")"
# One number of one state changed in its last digit: the check fails and names the line.
line=$(grep -n '^C,' "$ref" | head -1 | cut -d: -f1)
[ -n "$line" ] || fail "the reference has no state C"
sed "${line}s/0\.1/0.2/" "$ref" >"$work/changed.txt"
if "${check[@]}" "$ref" "$work/changed.txt" >"$work/changed.log"; then fail "a changed number passed the check"; fi
grep -q "this run:  $(sed -n "${line}p" "$work/changed.txt" | cut -c1-12)" "$work/changed.log" ||
  fail "the failed check does not show the line: $(cat "$work/changed.log")"
# A run of one scene: checked on its sections, the others listed as not in this run.
awk '/^== / { keep = ($0 ~ /^== suction_cycles: states/) } keep' "$ref" >"$work/one.txt"
"${check[@]}" "$ref" "$work/one.txt" >"$work/one.log" || fail "a one-scene run failed the check: $(cat "$work/one.log")"
grep -q "1 of 1 sections" "$work/one.log" && grep -q "not in this run" "$work/one.log" ||
  fail "a one-scene run's check says: $(cat "$work/one.log")"
echo "paper_scripts: force-network.py agrees with the time series on $rows snapshots; check-validation-numbers.py passes, fails and names as it should"
