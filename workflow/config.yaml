# The studies of wetgrain's workflow (workflow/Snakefile): the paper's tests and the benchmark
# studies of docs/benchmarks.md. Override on the command line, e.g.
#   snakemake --cores 2 --config out=out/wf
#   snakemake --cores 2 --configfile workflow/tests/small.yaml      (the small study of the Slurm test)

out: out                   # logs and run times (logs/paper/<scene>.time.tsv) under OUT/logs
# paper_out: OUT/paper       the paper's runs, one directory per scene, and figures/ (--config paper_out=DIR)
# bench_out: OUT/bench       the benchmark studies, one directory per study (--config bench_out=DIR)
wetgrain: build/wetgrain   # the program (built by the rule `build` when it is this default)

# The paper's tests (sections 6.1-6.6): one `wetgrain run` each. `scene` defaults to
# models/<name>.ini; `set` adds --set overrides; `runtime` (minutes) is the cluster's wall-time
# request, about three times the run time on the project's 2-core VM (each scene's "Run time").
paper:
  isotropic_loading: {runtime: 15}
  collapse: {runtime: 20}
  collapse_control:
    scene: models/collapse.ini
    set: ["path.segment=ramp 100us p=10kPa", "path.segment=hold 300us min=5us",
          "path.segment=hold 2.04ms min=2.04ms", "output.snapshot_interval=0"]
    runtime: 25
  wetting_drying_ACDG: {runtime: 10}
  loading_wetting_AEF: {runtime: 10}
  loading_wetting_AEF_liquid: {runtime: 10}
  friction_loss: {runtime: 10}
  wetting_AC_liquid: {runtime: 10}
  wetting_drying_ACHI: {runtime: 10}
  suction_cycles: {runtime: 10}
  deviatoric_wetting_10: {runtime: 10}
  deviatoric_wetting_20: {runtime: 10}
  deviatoric_wetting_30: {runtime: 10}

# Every shipped paper scene (those without `scene:` above) again with these integrators, each run
# stopped at its wall-time limit in seconds (scripts/other-integrators.sh; docs/validation.md,
# "Both integrators"): the table OUT/integrators/<integrator>.txt.
other_integrators:
  quasistatic: 400
  cvode: 420

# The paper's figures (scripts/paper-figures.sh) and the numbers docs/validation.md quotes
# (scripts/validation-numbers.sh), from the runs above.
paper_figures: true
# The numbers of the run docs/validation.md quotes: a run of the paper's tests is checked against
# them (rule validation_check, OUT/paper/validation-check.txt); empty for no check.
validation_reference: docs/figures/validation-numbers.txt

# The benchmark studies of docs/benchmarks.md (what scripts/bench-all.sh ran one after another):
# `wetgrain bench KIND --out OUT/bench/<name> ARGS`, each point its own job.
bench:
  wp_impact:
    kind: work-precision
    args: [--scene, bench/scenes/two_grain_impact.ini, --reference, analytic,
           --steps, "1e-8,7.07e-9,5e-9,3.54e-9,2.5e-9,1.77e-9,1.25e-9,8.84e-10,6.25e-10,4.42e-10,3.125e-10"]
  wp_impact_elastic:
    kind: work-precision
    args: [--scene, bench/scenes/two_grain_impact.ini, --reference, analytic, --set, contact.normal_damping=0,
           --steps, "1e-8,7.07e-9,5e-9,3.54e-9,2.5e-9,1.77e-9,1.25e-9,8.84e-10,6.25e-10,4.42e-10,3.125e-10"]
  wp_cluster:
    kind: work-precision
    args: [--scene, bench/scenes/cluster_30.ini]
  wp_cluster_explicit_ref:
    kind: work-precision
    args: [--scene, bench/scenes/cluster_30.ini, --reference, explicit, --density-scaling, "4", --local-damping, "0.1"]
  wp_cluster_10kPa:
    kind: work-precision
    args: [--scene, bench/scenes/cluster_30.ini, --set, "path.segment=ramp 20us p=10kPa", --set, "path.segment=ramp 20us p=2kPa",
           --set, "path.segment=hold 10us min=10us", --density-scaling, "4", --local-damping, "0.1"]
  wp_isotropic_loading:
    kind: work-precision
    args: [--scene, models/isotropic_loading.ini, --set, "path.segment=ramp 10us p=2.8kPa", --set, "path.segment=hold 5us min=5us",
           --density-scaling, "4,16,100", --local-damping, "0.1,0.7"]
  wp_collapse:
    kind: work-precision
    args: [--scene, models/collapse.ini, --set, "path.segment=ramp 20us s=10kPa", --set, "path.segment=hold 20us min=20us",
           --set, output.interval=1us, --set, output.snapshot_interval=0, --reference, explicit,
           --steps, "1e-8,5e-9,2.5e-9,1.25e-9,6.25e-10", --rtols, "1e-4,1e-6,1e-8", --density-scaling, "4,16", --local-damping, "0.1"]
  stability_cluster:
    kind: stability
    args: [--scene, bench/scenes/cluster_30.ini, --max-steps, "0,1e-6s,1e-7s,1e-8s", --atols, "1e-12m,1e-10m,1e-9m,1e-8m"]
  stability_isotropic_loading:
    kind: stability
    args: [--scene, models/isotropic_loading.ini, --set, "path.segment=ramp 10us p=2.8kPa", --set, "path.segment=hold 5us min=5us",
           --factors, "1,2,4,8,16", --rtols, "1e-1,1e-2,1e-3", --max-steps, "0,1e-7s", --atols, "1e-12m,1e-9m"]
  wp_cluster_quasistatic:
    kind: work-precision
    args: [--scene, bench/scenes/cluster_30.ini, --integrators, "explicit,cvode,quasistatic"]
  # Every integrator from 100 to 10 000 grains as shipped (docs/benchmarks.md, "Session 15"); IDA
  # to 3 000 grains: with a restart at every branch switch it takes hours at 10 000 (scaling_carry
  # has it there).
  scaling:
    kind: scaling
    args: [--grains, "100,300,1000,3000,10000", --ida-grains, "100,300,1000,3000"]
    runtime: 120
  scaling_events:   # CVODE with every branch switch an event (the default below 1 000 grains)
    kind: scaling
    args: [--grains, "100,300,1000,3000", --integrators, cvode, --set, cvode.normal_branch=events]
    runtime: 60
  scaling_carry:
    kind: scaling
    args: [--grains, "100,300,1000,3000,10000", --integrators, "cvode,ida", --set, cvode.restart_after_switches=false,
           --set, cvode.normal_branch=events]
    runtime: 60
  scaling_qs_umfpack:   # the quasi-static integrator with UMFPACK (benchmarks.md, "Session 12")
    kind: scaling
    args: [--grains, "100,300,1000,3000,10000", --integrators, quasistatic, --set, quasistatic.linear_solver=umfpack]
    runtime: 10
  scaling_branch:
    kind: scaling
    args: [--grains, "100,300,1000,3000,10000", --integrators, cvode, --set, cvode.normal_branch=error_control]
    runtime: 60

# Benchmark scripts run whole, one job each (their tables: docs/benchmarks.md and
# docs/develop/decisions.md): `bash SCRIPT ARGS`, {dir} standing for OUT/bench/<name>; `runtime`
# (minutes) is the cluster's wall-time request; {bench} stands for OUT/bench, a directory several
# jobs share; `needs` lists the script jobs that must finish first.
scripts:
  generator_scaling:   # point A against N (benchmarks.md, "Session 11")
    script: bench/generator_scaling.sh
    args: ["{dir}", "300 1000 3000", "quasistatic_d1 explicit", "1800"]
    runtime: 120
  generator_large:     # the large-sample recipe to 10 000 grains (benchmarks.md, "Session 12", "Session 13")
    script: bench/generator_scaling.sh
    args: ["{dir}", "1000 3000 10000", "large_umfpack large_skin", "5400"]
    runtime: 400
  cvode_lu:            # CVODE's Newton-matrix LU, KLU against UMFPACK, 1 000 to 10 000 grains (benchmarks.md, "Session 16")
    script: bench/cvode_lu.sh
    args: ["{dir}", "1000,1500,2000,3000,10000", cvode]
    runtime: 30
  linear_solvers:      # the quasi-static Newton matrix's LU (benchmarks.md, "Session 12")
    script: bench/linear_solvers.sh
    args: ["{dir}"]
    runtime: 15
  collapse_equilibrium:  # 6.2 to full equilibrium (benchmarks.md, "6.2 to full equilibrium")
    script: bench/quasistatic/collapse_equilibrium.sh
    args: [build/wetgrain, "{dir}"]
    runtime: 30
  dae_vs_staggered:    # the water DAE against the staggered form (benchmarks.md, "Session 9")
    script: bench/quasistatic/dae_vs_staggered.sh
    args: [build/wetgrain, "{dir}"]
    runtime: 60
  # The measurements of decisions.md, "Session 4: the wetting collapse", and validation.md's
  # checks on other seeds: scripts/wetting-checks.sh, one job per check, all in one shared
  # directory ({bench}/wetting_checks; the results are each job's log). acceptance,
  # liquid-long and cycles read the samples of seeds 1 and 3 that `seeds` makes.
  wetting_checks_dt:   {script: scripts/wetting-checks.sh, args: [dt, "{bench}/wetting_checks"], runtime: 30}
  wetting_checks_rolling: {script: scripts/wetting-checks.sh, args: [rolling, "{bench}/wetting_checks"], runtime: 30}
  wetting_checks_seeds: {script: scripts/wetting-checks.sh, args: [seeds, "{bench}/wetting_checks"], runtime: 30}
  wetting_checks_acceptance:
    script: scripts/wetting-checks.sh
    args: [acceptance, "{bench}/wetting_checks"]
    needs: [wetting_checks_seeds]
    runtime: 60
  wetting_checks_stiff_loose: {script: scripts/wetting-checks.sh, args: [stiff-loose, "{bench}/wetting_checks"], runtime: 60}
  wetting_checks_liquid_long:
    script: scripts/wetting-checks.sh
    args: [liquid-long, "{bench}/wetting_checks"]
    needs: [wetting_checks_seeds]
    runtime: 120
  wetting_checks_cycles:
    script: scripts/wetting-checks.sh
    args: [cycles, "{bench}/wetting_checks"]
    needs: [wetting_checks_seeds]
    runtime: 30
  wetting_checks_consolidation: {script: scripts/wetting-checks.sh, args: [consolidation, "{bench}/wetting_checks"], runtime: 30}
  # Needs Debian's lammps (apt-get install lammps), which the build never does: uncomment to run.
  # lammps:
  #   script: bench/lammps/compare.sh
  #   args: ["{dir}"]
  #   runtime: 30
