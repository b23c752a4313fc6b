#!/usr/bin/env bash
# Runs the malformed-input corpus (manifest.tsv, written by generate.py) against a wetgrain binary:
#   tests/data/bad/run_corpus.sh BUILD/wetgrain [SHARD NSHARDS]
# (CTest runs it as NSHARDS tests, case k in shard k mod NSHARDS, so that ctest -j spreads it.)
# Each case must exit with its code and print the fragment on stderr. A refused input (exit 2)
# must also print exactly one line and leave no output directory behind; a numerical failure
# (exit 1) must leave no timeseries.csv or stats.json posing as a result. Every case has 20 s.
set -uo pipefail
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
shard=${2:-0}
shards=${3:-1}
index=-1
here=$(cd "$(dirname "$0")" && pwd)
data=$(cd "$here/.." && pwd)
scratch=$(mktemp -d /tmp/wetgrain-corpus-XXXXXX)
trap 'rm -rf "$scratch"' EXIT
mkfifo "$scratch/fifo"
truncate -s 2M "$scratch/big"
truncate -s 300M "$scratch/huge"
failures=0
count=0
while IFS=$'\t' read -r name code fragment command; do
  [[ -z "$name" || "$name" == \#* ]] && continue
  index=$((index + 1))
  (( index % shards == shard )) || continue
  count=$((count + 1))
  case_dir="$scratch/$name"
  mkdir -p "$case_dir/tmp"
  if [[ "$command" == *"{earlier}"* ]]; then
    mkdir -p "$case_dir/earlier"
    printf '{\n  "status": "complete",\n  "pid": 1\n}\n' > "$case_dir/earlier/run.json"
    echo "t" > "$case_dir/earlier/timeseries.csv"
  fi
  [[ "$fragment" == - ]] && fragment=""
  [[ "$command" == - ]] && command=""
  # {interrupted:NAME}: a directory of an interrupted run holding checkpoints/NAME.wgc (none if NAME is empty)
  if [[ "$command" =~ \{interrupted:([a-z_0-9]*)\} ]]; then
    mkdir -p "$case_dir/interrupted"
    printf '{\n  "status": "interrupted",\n  "pid": 1\n}\n' > "$case_dir/interrupted/run.json"
    [[ -n "${BASH_REMATCH[1]}" ]] && cp "$here/checkpoints/${BASH_REMATCH[1]}.wgc" "$case_dir/interrupted/checkpoint.wgc"
    command=${command//"${BASH_REMATCH[0]}"/$case_dir/interrupted}
  fi
  line=${command//\{bad\}/$here}
  line=${line//\{data\}/$data}
  line=${line//\{out\}/$case_dir/out}
  line=${line//\{tmp\}/$case_dir/tmp}
  line=${line//\{earlier\}/$case_dir/earlier}
  line=${line//\{big\}/$scratch/big}
  line=${line//\{fifo\}/$scratch/fifo}
  line=${line//\{huge\}/$scratch/huge}
  fragment=${fragment//\{bad\}/$here}
  start=$SECONDS
  cd "$case_dir/tmp"
  eval "timeout 20 \"$bin\" $line" >"$case_dir/stdout" 2>"$case_dir/stderr"
  got=$?
  cd "$scratch"
  seconds=$((SECONDS - start))
  err=$(<"$case_dir/stderr")
  problem=""
  if [[ "$got" != "$code" ]]; then
    problem="exit $got, expected $code"
  elif [[ -n "$fragment" && "$err" != *"$fragment"* ]]; then
    problem="message lacks '$fragment'"
  elif [[ "$code" == 2 ]]; then
    [[ -n "$err" && "$err" != *$'\n'* ]] || problem="stderr is not one line"
    [[ -e "$case_dir/out" ]] && problem="refused, but wrote $case_dir/out"
  elif [[ "$code" == 1 ]]; then
    [[ -e "$case_dir/out/timeseries.csv" || -e "$case_dir/out/stats.json" ]] && problem="failed, but left a result"
  fi
  if [[ -n "$problem" ]]; then
    failures=$((failures + 1))
    echo "FAIL $name (${seconds} s): $problem"
    echo "     wetgrain $line"
    sed 's/^/     stderr: /' "$case_dir/stderr" | head -5
  fi
done < "$here/manifest.tsv"
echo "corpus: $count cases, $failures failed"
[[ $count -gt 0 && $failures == 0 ]]
