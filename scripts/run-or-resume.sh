#!/usr/bin/env bash
# One run of the workflow (workflow/Snakefile, rule scene), resumed where an earlier attempt was
# stopped: a Slurm time limit sends SIGTERM, the run writes its checkpoint and exits 143, and the
# job submitted again continues from that checkpoint instead of starting over.
#   scripts/run-or-resume.sh WETGRAIN DIR SCENE [RUN-ARGS...]
# DIR holds an interrupted run (run.json "interrupted", checkpoint.wgc) started by this script with
# the same SCENE and RUN-ARGS (recorded in DIR.args, beside DIR): `wetgrain run --resume DIR`.
# If the program refuses it (exit 2: the checkpoint was written for another scene file or
# version), or the arguments changed (a resumed run would keep the checkpoint's), or DIR holds no
# interrupted run, the run starts afresh: `wetgrain run SCENE RUN-ARGS --out DIR --overwrite`.
# Any other exit of the resumed run (0, 143 when stopped again) is this script's.
set -uo pipefail
if (( $# < 3 )); then
  echo "usage: scripts/run-or-resume.sh WETGRAIN DIR SCENE [RUN-ARGS...]" >&2
  exit 2
fi
wg=$1 dir=${2%/} scene=$3
shift 3
marker=$dir.args
wanted=$(printf '%q ' "$scene" "$@")
if [[ -f $dir/checkpoint.wgc && -f $dir/run.json ]] && grep -q '"status": "interrupted"' "$dir/run.json"; then
  if [[ -f $marker && "$(cat "$marker")" == "$wanted" ]]; then
    echo "run-or-resume: $dir holds an interrupted run: resuming it"
    "$wg" run --resume "$dir" --quiet
    code=$?
    [[ $code == 2 ]] || exit $code
    echo "run-or-resume: the checkpoint in $dir was refused (exit 2): starting afresh"
  else
    echo "run-or-resume: $dir holds an interrupted run of other arguments: starting afresh"
  fi
fi
printf '%s' "$wanted" >"$marker.tmp" && mv "$marker.tmp" "$marker"
exec "$wg" run "$scene" "$@" --out "$dir" --quiet --overwrite
