# snakemake --profile workflow/profiles/slurm: every job submitted to Slurm with sbatch (Snakemake's
# own Slurm executor), each asking for its rule's threads, `runtime` (minutes) and `mem_mb`.
# On a real cluster add the partition and account, e.g.
#   default-resources: [runtime=60, mem_mb=4000, slurm_partition=compute, slurm_account=myproject]
slurm: true
jobs: 50
default-resources: [runtime=60, mem_mb=1000]
max-status-checks-per-second: 1  # Snakemake 7 takes any value above 1 as 0.03
latency-wait: 30
rerun-incomplete: true
printshellcmds: true
