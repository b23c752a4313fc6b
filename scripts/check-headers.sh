#!/usr/bin/env bash
# Checks the figures a scene's header quotes against what the scene does, so that a header cannot
# drift from its scene. A header states a checkable figure on a line of its own:
#
#   # Check: KEY = VALUE +- TOLERANCE
#
# KEY is a number of the run's stats.json (nested objects joined by dots: final_porosity, steps,
# simulated_time, events.slips, pores.floods, water.balance_error, ...); the check passes when
# |stats[KEY] - VALUE| <= TOLERANCE. Run times are not checked (they depend on the machine).
#
#   scripts/check-headers.sh BINARY [SCENE.ini ...]    default: every models/*.ini with a Check line
#
# Each scene runs once, as written (minutes each: CTest runs it under the label `slow`, which the
# default suite leaves out: `ctest -C slow -L slow`). Exit 0 when every check holds, 1 otherwise.
#
# Scenes with Check lines: every models/*.ini (the values their runs gave, with the explicit
# scheme, on 2026-12-17; isotropic_loading.ini's from its full run in scripts/same-outputs.sh full,
# collapse.ini's (~6-8 minutes) and wetting_AC_liquid.ini's from session 5's runs).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
usage="usage: scripts/check-headers.sh BINARY [SCENE.ini ...]"
bin=$(readlink -f "${1:?$usage}")
[ -f "$bin" ] && [ -x "$bin" ] || { echo "check-headers: BINARY '$1' is not an executable file ($usage)" >&2; exit 2; }
shift
for scene in "$@"; do
  [ -f "$scene" ] || { echo "check-headers: SCENE '$scene' is not a file ($usage)" >&2; exit 2; }
done
if [ $# -eq 0 ]; then
  set -- $(grep -l '^# Check: ' "$here"/models/*.ini)
fi
bad=0
for scene in "$@"; do
  checks=$(grep '^# Check: ' "$scene" || true)
  name=$(basename "$scene" .ini)
  if [ -z "$checks" ]; then
    echo "check-headers: $name: no '# Check:' line"
    continue
  fi
  out=$(mktemp -d "${TMPDIR:-/tmp}/wetgrain-check-$name-XXXXXX")
  if ! "$bin" run "$scene" --quiet --out "$out/run" >"$out/log" 2>&1; then
    echo "check-headers: $name: the run failed (see $out/log)"
    bad=1
    continue
  fi
  if ! python3 -c '
import json, re, sys
stats = json.load(open(sys.argv[1]))
name = sys.argv[2]
ok = True
for line in sys.stdin:
    m = re.match(r"# Check: ([A-Za-z0-9_.]+) = ([-+0-9.eE]+) \+- ([0-9.eE+-]+)\s*$", line)
    if not m:
        print("check-headers: %s: cannot read %r; expected # Check: KEY = VALUE +- TOLERANCE" % (name, line.strip()))
        ok = False
        continue
    key, value, tolerance = m.group(1), float(m.group(2)), float(m.group(3))
    node = stats
    for part in key.split("."):
        node = node.get(part) if isinstance(node, dict) else None
    if not isinstance(node, (int, float)):
        print("check-headers: %s: %s is not a number of stats.json" % (name, key))
        ok = False
    elif abs(node - value) > tolerance:
        print("check-headers: %s: %s = %.10g, the header says %s +- %s" % (name, key, node, m.group(2), m.group(3)))
        ok = False
    else:
        print("check-headers: %s: %s = %.10g (header %s +- %s) ok" % (name, key, node, m.group(2), m.group(3)))
sys.exit(0 if ok else 1)
' "$out/run/stats.json" "$name" <<<"$checks"; then bad=1; else rm -rf "$out"; fi
done
exit $bad
