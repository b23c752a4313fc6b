#!/usr/bin/env bash
# The workflow through a real Slurm, against the same workflow run locally (issue 16).
#   usage: scripts/slurm-test.sh [WORK]        (default WORK: a new directory under /tmp, removed if
#          the test passes unless KEEP is set; a WORK given is kept)
# Needs root (the daemons run as root here), Debian's snakemake, slurm-wlm and munge
# (scripts/install-deps.sh --workflow), and a built build/wetgrain. It
#   1. starts munged (unless one is running), then slurmctld and slurmd with a minimal one-node
#      configuration written into WORK/slurm (its own ports, state and logs);
#   2. runs the small study of workflow/tests/small.yaml twice: locally (snakemake --cores 2) into
#      WORK/local, and through Slurm (snakemake --profile workflow/profiles/slurm: every job an
#      sbatch job) into WORK/slurm-out;
#   3. checks that Slurm ran the jobs (sacct is not configured: the controller's log must show
#      every job submitted and complete) and that both trees hold the same results
#      (scripts/compare-outputs.py);
#   4. stops the daemons it started, whatever happened (also on Ctrl-C).
# Exit 0 when all holds. About a minute on the project's 2-core VM.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$PWD
own_work=$([ -z "${1:-}" ] && echo yes || echo no)  # a directory of our own is removed on success
work=${1:-$(mktemp -d /tmp/wetgrain-slurm-test.XXXXXX)}
mkdir -p "$work"
work=$(cd "$work" && pwd)
say() { echo "slurm-test: $*"; }
fail() { echo "slurm-test: FAILED: $*" >&2; exit 1; }

[ "$(id -u)" -eq 0 ] || fail "needs root: it starts munged, slurmctld and slurmd"
for tool in snakemake slurmctld slurmd sbatch sinfo munged; do
  command -v "$tool" >/dev/null || fail "$tool not found; run: bash scripts/install-deps.sh --workflow"
done
[ -x build/wetgrain ] || fail "build/wetgrain not built; run: cmake -S . -B build -DCMAKE_BUILD_TYPE=Release && cmake --build build -j2"

started=()
stop_daemons() {
  local pid
  for pid in "${started[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${started[@]}"; do
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
}
trap stop_daemons EXIT
trap 'exit 130' INT TERM

# --- munge: the one of this machine if it runs, else ours (its key is made by the package) ---
if ! munge -n </dev/null >/dev/null 2>&1; then
  [ -s /etc/munge/munge.key ] || { mungekey --create --keyfile=/etc/munge/munge.key && chown munge:munge /etc/munge/munge.key; }
  mkdir -p /run/munge /var/log/munge /var/lib/munge
  chown munge:munge /run/munge /var/log/munge /var/lib/munge
  runuser -u munge -- /usr/sbin/munged --foreground >"$work/munged.log" 2>&1 &
  started+=($!)
  for _ in $(seq 50); do munge -n </dev/null >/dev/null 2>&1 && break; sleep 0.1; done
  munge -n </dev/null >/dev/null 2>&1 || fail "munged did not start ($work/munged.log)"
  say "munged started (pid ${started[-1]})"
fi

# --- Slurm: one node, this machine; ports of its own so that another Slurm is not disturbed ---
conf=$work/slurm
mkdir -p "$conf/state" "$conf/spool"
host=$(hostname -s)
cpus=$(nproc)
mem_mb=$(awk '/MemTotal/ { printf "%d", $2 / 1024 * 0.8 }' /proc/meminfo)
cat >"$conf/slurm.conf" <<EOF
# Written by scripts/slurm-test.sh: a one-node cluster on this machine for the workflow's test.
ClusterName=wetgrain-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=16817
SlurmdPort=16818
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
StateSaveLocation=$conf/state
SlurmdSpoolDir=$conf/spool
SlurmctldPidFile=$conf/slurmctld.pid
SlurmdPidFile=$conf/slurmd.pid
SlurmctldLogFile=$conf/slurmctld.log
SlurmdLogFile=$conf/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SchedulerType=sched/builtin
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
ReturnToService=2
SlurmdTimeout=60
InactiveLimit=0
KillWait=5
MinJobAge=3600
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem_mb State=UNKNOWN
PartitionName=wetgrain Nodes=$host Default=YES MaxTime=INFINITE State=UP
EOF
export SLURM_CONF=$conf/slurm.conf
slurmctld -D -i -f "$SLURM_CONF" >"$conf/slurmctld.out" 2>&1 &
started+=($!)
slurmd -D -f "$SLURM_CONF" >"$conf/slurmd.out" 2>&1 &
started+=($!)
say "slurmctld and slurmd started (config $SLURM_CONF)"
for _ in $(seq 120); do
  state=$(sinfo -h -N -o %t 2>/dev/null | head -1 || true)
  [ "$state" = idle ] && break
  sleep 0.5
done
[ "$state" = idle ] || { tail -5 "$conf/slurmctld.log" "$conf/slurmd.log" >&2 || true; fail "the node is not idle (state '$state'); logs in $conf"; }
say "node $host idle: $cpus CPUs, $mem_mb MB"

# --- the same small study, locally and through Slurm ---
export USER=${USER:-$(id -un)}  # Snakemake's Slurm executor reads it
export CI=true  # Snakemake's executors then poll every second rather than every ten
# --nolock: the outputs are this test's own, so a workflow running in the checkout is not disturbed.
smk=(snakemake -s workflow/Snakefile --configfile workflow/tests/small.yaml --nolock)
t0=$(date +%s)
"${smk[@]}" --cores 2 --config out="$work/local" >"$work/local.log" 2>&1 || fail "the local run failed ($work/local.log)"
t1=$(date +%s)
"${smk[@]}" --profile workflow/profiles/slurm --config out="$work/slurm-out" >"$work/slurm.log" 2>&1 ||
  { tail -20 "$work/slurm.log" >&2; fail "the Slurm run failed ($work/slurm.log)"; }
t2=$(date +%s)
say "local run $((t1 - t0)) s, Slurm run $((t2 - t1)) s"

# Every job of the Slurm run went through sbatch and finished in Slurm.
submitted=$(grep -c "has been submitted with SLURM jobid" "$work/slurm.log" || true)
done_jobs=$(grep -c "_job_complete: JobId=[0-9]* done" "$conf/slurmctld.log" || true)
jobs=$(grep -c "^Finished job" "$work/slurm.log" || true)
say "Slurm run: $submitted jobs submitted, $done_jobs completed in slurmctld's log, $jobs jobs finished in Snakemake's"
[ "$submitted" -gt 0 ] || fail "no job was submitted to Slurm ($work/slurm.log)"
[ "$done_jobs" -ge "$submitted" ] || fail "slurmctld completed $done_jobs of $submitted jobs ($conf/slurmctld.log)"

python3 scripts/compare-outputs.py "$work/local" "$work/slurm-out" || fail "the Slurm run's results differ from the local run's"
if [ "$own_work" = yes ] && [ -z "${KEEP:-}" ]; then
  stop_daemons  # before their directory goes
  rm -rf "$work"
  say "passed (its directory removed; KEEP=1 keeps it)"
else
  say "passed ($work)"
fi
