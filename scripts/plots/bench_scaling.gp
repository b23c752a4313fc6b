# Cost scaling of `wetgrain bench scaling` (docs/benchmarks.md). `dir` holds scaling.csv; writes
# scaling.png: CPU per simulated second, CPU per step and peak memory per grain against grains.
if (!exists("name")) name = dir
set datafile separator ','
set datafile commentschars '#'
set datafile columnheaders
set terminal pngcairo size 1500,480 font 'Sans,11' noenhanced
set grid
set logscale xy
f = dir.'/scaling.csv'
# One integrator's rows (header kept): lines join its points only.
rows(k) = sprintf("< awk -F, '/^integrator,/ || $1 == \"%s\"' '%s'", k, f)
set output dir.'/scaling.png'
set multiplot layout 1,3 title name.': cost against the number of grains (lattice samples, s = 90 kPa)'
set xlabel 'grains'
set key top left
ok(k, c) = strcol("integrator") eq k && strcol("status") eq "ok" ? column(c) : 1/0
set ylabel 'CPU seconds per simulated second'
plot rows("explicit") u (column("grains")):(ok("explicit", "cpu_per_simulated_second")) w lp pt 7 lc 1 t 'explicit', \
     rows("cvode") u (column("grains")):(ok("cvode", "cpu_per_simulated_second")) w lp pt 6 lc 2 t 'CVODE', \
     rows("quasistatic") u (column("grains")):(ok("quasistatic", "cpu_per_simulated_second")) w lp pt 11 lc 7 t 'quasi-static (per increment)', \
     rows("ida") u (column("grains")):(ok("ida", "cpu_per_simulated_second")) w lp pt 5 lc 4 t 'IDA'
set ylabel 'CPU seconds per step'
plot rows("explicit") u (column("grains")):(ok("explicit", "cpu_per_step")) w lp pt 7 lc 1 t 'explicit', \
     rows("cvode") u (column("grains")):(ok("cvode", "cpu_per_step")) w lp pt 6 lc 2 t 'CVODE', \
     rows("quasistatic") u (column("grains")):(ok("quasistatic", "cpu_per_step")) w lp pt 11 lc 7 t 'quasi-static (per increment)', \
     rows("ida") u (column("grains")):(ok("ida", "cpu_per_step")) w lp pt 5 lc 4 t 'IDA'
unset logscale y
set logscale x
set ylabel 'peak RSS per grain [kB]'
plot rows("explicit") u (column("grains")):(ok("explicit", "rss_per_grain_kb")) w lp pt 7 lc 1 t 'explicit', \
     rows("cvode") u (column("grains")):(ok("cvode", "rss_per_grain_kb")) w lp pt 6 lc 2 t 'CVODE', \
     rows("quasistatic") u (column("grains")):(ok("quasistatic", "rss_per_grain_kb")) w lp pt 11 lc 7 t 'quasi-static (per increment)', \
     rows("ida") u (column("grains")):(ok("ida", "rss_per_grain_kb")) w lp pt 5 lc 4 t 'IDA'
unset multiplot
