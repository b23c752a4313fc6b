#!/usr/bin/env bash
# Regenerates every table and chart of docs/benchmarks.md (speed against accuracy, issue 6):
# the work-precision, convergence, stability and cost-scaling studies of `wetgrain bench`, one
# run at a time under nice. Outputs: out/bench/<study>/ (CSV, charts, every run's own directory
# with its command.txt), then the CSVs and charts copied to docs/figures/bench/.
# Expected wall time on the project's 2-core VM (shared): about 25 minutes (docs/benchmarks.md).
# Usage: scripts/bench-all.sh [BUILD_DIR]       (default build; a Release build of wetgrain)
#        BENCH_OUT=/tmp/b BENCH_FIG=/tmp/b/fig scripts/bench-all.sh   (elsewhere, docs untouched)
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
wg="nice $build/wetgrain"
out=${BENCH_OUT:-out/bench}
fig=${BENCH_FIG:-docs/figures/bench}
mkdir -p "$out" "$fig"
start=$(date +%s)
step() { echo "== $1 ($(( $(date +%s) - start )) s)"; }

# The short path windows of the 592-grain scenes (say so in the doc): 6.1 at the paper's loading
# rate (8 kPa per 100 us) for 10 us and a 5 us hold; 6.2 the wetting ramp 90 -> 10 kPa in 20 us
# from point A and a 20 us hold.
w61=(--set "path.segment=ramp 10us p=2.8kPa" --set "path.segment=hold 5us min=5us")
w62=(--set "path.segment=ramp 20us s=10kPa" --set "path.segment=hold 20us min=20us" --set output.interval=1us --set output.snapshot_interval=0)

step "work-precision: two-grain impact (dashpot), analytic reference"
$wg bench work-precision --scene bench/scenes/two_grain_impact.ini --out $out/wp_impact --reference analytic \
  --steps 1e-8,7.07e-9,5e-9,3.54e-9,2.5e-9,1.77e-9,1.25e-9,8.84e-10,6.25e-10,4.42e-10,3.125e-10
step "work-precision: two-grain impact (no dashpot), analytic reference"
$wg bench work-precision --scene bench/scenes/two_grain_impact.ini --out $out/wp_impact_elastic --reference analytic \
  --set contact.normal_damping=0 --steps 1e-8,7.07e-9,5e-9,3.54e-9,2.5e-9,1.77e-9,1.25e-9,8.84e-10,6.25e-10,4.42e-10,3.125e-10
step "work-precision: 30-grain cluster, reference the tightest CVODE run"
$wg bench work-precision --scene bench/scenes/cluster_30.ini --out $out/wp_cluster
step "work-precision: 30-grain cluster, reference the smallest explicit step"
$wg bench work-precision --scene bench/scenes/cluster_30.ini --out $out/wp_cluster_explicit_ref --reference explicit \
  --density-scaling 4 --local-damping 0.1
step "work-precision: 30-grain cluster loaded to 10 kPa (the near-critical stick-slip)"
$wg bench work-precision --scene bench/scenes/cluster_30.ini --out $out/wp_cluster_10kPa \
  --set "path.segment=ramp 20us p=10kPa" --set "path.segment=ramp 20us p=2kPa" --set "path.segment=hold 10us min=10us" \
  --density-scaling 4 --local-damping 0.1
step "work-precision: test 6.1, 592 grains, short window"
$wg bench work-precision --scene models/isotropic_loading.ini --out $out/wp_isotropic_loading "${w61[@]}" \
  --density-scaling 4,16,100 --local-damping 0.1,0.7
step "work-precision: test 6.2 (liquid water), short window; CVODE rows are 'refused' until it takes liquid water"
$wg bench work-precision --scene models/collapse.ini --out $out/wp_collapse "${w62[@]}" --reference explicit \
  --steps 1e-8,5e-9,2.5e-9,1.25e-9,6.25e-10 --rtols 1e-4,1e-6,1e-8 --density-scaling 4,16 --local-damping 0.1
step "stability: 30-grain cluster"
$wg bench stability --scene bench/scenes/cluster_30.ini --out $out/stability_cluster --max-steps 0,1e-6s,1e-7s,1e-8s \
  --atols 1e-12m,1e-10m,1e-9m,1e-8m
step "stability: test 6.1, short window"
$wg bench stability --scene models/isotropic_loading.ini --out $out/stability_isotropic_loading "${w61[@]}" \
  --factors 1,2,4,8,16 --rtols 1e-1,1e-2,1e-3 --max-steps 0,1e-7s --atols 1e-12m,1e-9m
step "cost scaling: 100 to 10 000 grains"
$wg bench scaling --out $out/scaling
step "work-precision: 30-grain cluster with the quasi-static integrator (issue 14)"
$wg bench work-precision --scene bench/scenes/cluster_30.ini --out $out/wp_cluster_quasistatic --integrators explicit,cvode,quasistatic
step "cost scaling with the quasi-static integrator: 100 to 10 000 grains"
$wg bench scaling --out $out/scaling_quasistatic --grains 100,300,1000,3000,10000 --quasistatic-grains 100,300,1000,3000,10000

step "copying to $fig"
for d in wp_impact wp_impact_elastic wp_cluster wp_cluster_explicit_ref wp_cluster_10kPa wp_isotropic_loading wp_collapse \
         stability_cluster stability_isotropic_loading scaling wp_cluster_quasistatic scaling_quasistatic; do
  for f in "$out/$d"/*.csv "$out/$d"/*.png; do
    [ -e "$f" ] && cp "$f" "$fig/${d}_$(basename "$f")"
  done
done
step "done"
