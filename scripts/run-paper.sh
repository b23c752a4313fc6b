#!/usr/bin/env bash
# Every numerical test of Gili & Alonso (2002), sections 6.1-6.6, and every picture drawn from them:
# a thin wrapper of the studies' workflow (workflow/Snakefile, docs/develop/workflow.md).
#   usage: scripts/run-paper.sh [OUT]          (default OUT = out/paper)
# Builds wetgrain if needed, runs each paper scene of workflow/config.yaml into OUT/<scene>/ (each
# under nice, WETGRAIN_JOBS at a time, default 1), draws the figures into OUT/figures/
# (scripts/paper-figures.sh) and writes the numbers docs/validation.md quotes into
# OUT/validation-numbers.txt. A scene whose output is newer than its scene file, its sample and the
# program is kept (Snakemake's rule); each run's wall time is in out/logs/paper/<scene>.time.tsv
# (OUT's parent when OUT is not out/paper).
# Expected wall time on the project's 2-core VM (session 10, 2026-12-17, two halves run at a time):
# about 23 minutes one scene after another -- 6.1 235 s, 6.2 357 s and its control 425 s (on the
# denser stiff A of session 10; on session 13's looser one, beside one other job: 383, 651 and 662 s), the soft
# scenes 14-99 s each, all with the explicit scheme (per scene: the "Run time" line of each models/*.ini).
# WETGRAIN_SCENES="a b" runs only those scenes (names in workflow/config.yaml), then draws the figures
# their outputs allow.
set -euo pipefail
cd "$(dirname "$0")/.."
out=${1:-out/paper}
command -v snakemake >/dev/null || { echo "run-paper.sh: snakemake not found; run: bash scripts/install-deps.sh --workflow" >&2; exit 2; }
logs=$(dirname "$out")
args=(-s workflow/Snakefile --cores "${WETGRAIN_JOBS:-1}" --rerun-incomplete --config out="$logs" paper_out="$out")
if [ -n "${WETGRAIN_SCENES:-}" ]; then
  targets=()
  for name in $WETGRAIN_SCENES; do targets+=("$out/$name/stats.json"); done
  # The targets before the options: --config takes every word after it.
  nice snakemake "${targets[@]}" "${args[@]}"
  bash scripts/paper-figures.sh "$out"
else
  nice snakemake "${args[@]}" paper
fi
echo "run-paper.sh: outputs in $out/<scene>/, figures in $out/figures/, wall times in $logs/logs/paper/"
