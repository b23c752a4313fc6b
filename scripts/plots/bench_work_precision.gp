# Work-precision and convergence charts of `wetgrain bench work-precision` (docs/benchmarks.md).
# `dir` holds work_precision.csv and convergence.csv; writes work_precision.png, convergence.png.
# Optional: `name` (a title prefix).
if (!exists("name")) name = dir
set datafile separator ','
set datafile commentschars '#'
set datafile columnheaders
set terminal pngcairo size 1200,640 font 'Sans,11' noenhanced
set grid
set logscale xy
set format x '%.0e'
set format y '%.0e'
f = dir.'/work_precision.csv'
is(k) = strcol("integrator") eq k && strcol("status") eq "ok" && column("error") > 0 ? column("error") : 1/0
own(k) = strcol("integrator") eq k && strcol("status") eq "ok" && column("error_vs_tightest_explicit") > 0 ? column("error_vs_tightest_explicit") : 1/0
set output dir.'/work_precision.png'
set multiplot layout 1,2 title name.': error against cost (each point one run; error 0 = the reference run, not drawn)'
set key below
set ylabel 'error'
set xlabel 'CPU seconds (getrusage of the run)'
plot f u (column("cpu_seconds")):(is("explicit")) w p pt 7 lc 1 t 'explicit (dt sweep)', \
     f u (column("cpu_seconds")):(is("explicit_density_scaled")) w p pt 5 ps 1.3 lc 3 t 'explicit, density-scaled (f sweep)', \
     f u (column("cpu_seconds")):(is("explicit_local_damping")) w p pt 9 ps 1.5 lc 4 t 'explicit, local damping', \
     f u (column("cpu_seconds")):(is("cvode")) w p pt 6 lc 2 t 'CVODE (rtol sweep)', \
     f u (column("cpu_seconds")):(is("quasistatic")) w p pt 11 ps 1.4 lc 7 t 'quasi-static (increment sweep)', \
     f u (column("cpu_seconds")):(own("explicit")) w p pt 1 ps 1.5 lc 1 t 'explicit, against the smallest explicit step'
set xlabel 'right-hand-side evaluations'
plot f u (column("rhs_evaluations")):(is("explicit")) w lp pt 7 lc 1 t 'explicit (dt sweep)', \
     f u (column("rhs_evaluations")):(is("explicit_density_scaled")) w p pt 5 ps 1.3 lc 3 t 'explicit, density-scaled', \
     f u (column("rhs_evaluations")):(is("explicit_local_damping")) w p pt 9 ps 1.5 lc 4 t 'explicit, local damping', \
     f u (column("rhs_evaluations")):(is("cvode")) w lp pt 6 lc 2 t 'CVODE (rtol sweep)', \
     f u (column("rhs_evaluations")):(is("quasistatic")) w lp pt 11 ps 1.4 lc 7 t 'quasi-static (increment sweep)', \
     f u (column("rhs_evaluations")):(own("explicit")) w lp pt 1 ps 1.5 dt 2 lc 1 t 'explicit, against the smallest explicit step'
unset multiplot
c = dir.'/convergence.csv'
ok(k) = strcol("integrator") eq k && column("error") > 0 ? column("error") : 1/0
px(k) = strcol("integrator") eq k ? column("parameter") : 1/0
set output dir.'/convergence.png'
set multiplot layout 1,2 title name.': convergence against the reference'
set key inside top left
set xlabel 'explicit step dt [s]'
set ylabel 'error'
plot c u (px("explicit")):(ok("explicit")) w lp pt 7 lc 1 t 'explicit'
set xlabel 'CVODE rtol'
# has_cvode = 0 (set by wetgrain bench when no CVODE run finished, e.g. test 6.2 for now): an empty panel.
if (!exists("has_cvode")) has_cvode = 1
if (has_cvode) {
  plot c u (px("cvode")):(ok("cvode")) w lp pt 6 lc 2 t 'CVODE'
} else {
  set label 1 'no CVODE run finished (see work_precision.csv, column status)' at graph 0.5, 0.5 center
  plot [1e-10:1e-3][1e-16:1] 1/0 notitle
}
unset multiplot
