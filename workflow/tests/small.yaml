# The small study of scripts/slurm-test.sh: one scene run, one benchmark study of a few points and
# one benchmark script (bench/linear_solvers.sh on a 10 us hold of the 30-grain cluster),
# each a few seconds, so that the same workflow runs locally and through Slurm in about a minute.
# Used as: snakemake --configfile workflow/tests/small.yaml --config out=DIR ...
paper:
  cluster_hold:
    scene: bench/scenes/cluster_30.ini
    set: ["path.segment=hold 10us min=10us"]
    runtime: 5
paper_figures: false
bench:
  wp_impact:
    kind: work-precision
    args: [--scene, bench/scenes/two_grain_impact.ini, --reference, analytic, --steps, "1e-8,5e-9",
           --density-scaling, "4", --local-damping, "0.1", --rtols, "1e-6,1e-8"]
    runtime: 5
scripts:
  linear_solvers:
    script: bench/linear_solvers.sh
    args: ["{dir}", bench/scenes/cluster_30.ini, --set, "path.segment=hold 10us min=10us"]
    runtime: 5
