#!/usr/bin/env bash
# Regenerates every table and chart of docs/benchmarks.md's studies (speed against accuracy): a thin
# wrapper of the studies' workflow (workflow/Snakefile; the studies are workflow/config.yaml's
# `bench`), each point of each study its own job, WETGRAIN_JOBS at a time (default 1). Outputs:
# out/bench/<study>/ (CSV, charts, every point's own directory with its command.txt), then the CSVs
# and charts copied to docs/figures/bench/. A point whose record is newer than its arguments and the
# program is kept.
# Expected wall time on the project's 2-core VM: about 25 minutes for the studies other than
# `scaling`, whose CVODE and IDA runs at 10 000 grains take about an hour each (docs/benchmarks.md).
# Usage: scripts/bench-all.sh [BUILD_DIR]       (default build; a Release build of wetgrain)
#        BENCH_OUT=/tmp/b BENCH_FIG=/tmp/b/fig scripts/bench-all.sh   (elsewhere, docs untouched)
#        WETGRAIN_STUDIES="wp_cluster scaling" scripts/bench-all.sh    (only those studies)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${BENCH_OUT:-out/bench}
fig=${BENCH_FIG:-docs/figures/bench}
command -v snakemake >/dev/null || { echo "bench-all.sh: snakemake not found; run: bash scripts/install-deps.sh --workflow" >&2; exit 2; }
studies=${WETGRAIN_STUDIES:-$(python3 -c 'import yaml; print(" ".join(yaml.safe_load(open("workflow/config.yaml"))["bench"]))')}
targets=()
for s in $studies; do targets+=("$out/$s/collected.txt"); done
mkdir -p "$out" "$fig"
nice snakemake -s workflow/Snakefile --cores "${WETGRAIN_JOBS:-1}" --rerun-incomplete \
  --config out="$(dirname "$out")" bench_out="$out" wetgrain="$build/wetgrain" "${targets[@]}"
for d in $studies; do
  for f in "$out/$d"/*.csv "$out/$d"/*.png; do
    [ -e "$f" ] && cp "$f" "$fig/${d}_$(basename "$f")"
  done
done
echo "bench-all.sh: studies in $out/<study>/, charts and CSVs copied to $fig"
