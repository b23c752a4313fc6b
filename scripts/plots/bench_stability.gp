# Stability map of `wetgrain bench stability` (docs/benchmarks.md). `dir` holds stability.csv;
# writes stability.png. Explicit: energy growth against the step, blow-ups at the top edge;
# CVODE: error and cost against rtol, one line per maximum step.
if (!exists("name")) name = dir
set datafile separator ','
set datafile commentschars '#'
set datafile columnheaders
set terminal pngcairo size 1500,480 font 'Sans,11' noenhanced
set grid
f = dir.'/stability.csv'
set output dir.'/stability.png'
set multiplot layout 1,3 title name.': where the integrators fail'
set logscale xy
set format x '%.0e'
set format y '%.0e'
set xlabel 'explicit step dt [s]'
set ylabel 'largest kinetic energy / reference (ok runs); blow-ups drawn at 1e6'
set key top left
ex(s) = strcol("integrator") eq "explicit" && strcol("status") eq s
plot f u (column("dt_or_rtol")):(ex("ok") ? column("energy_growth") : 1/0) w lp pt 7 lc 1 t 'explicit: finished', \
     f u (column("dt_or_rtol")):(ex("blow-up") ? 1e6 : 1/0) w p pt 2 ps 2 lc 7 t 'explicit: blew up'
set xlabel 'CVODE rtol'
set ylabel 'error against the reference'
cv(h) = strcol("integrator") eq "cvode" && strcol("status") eq "ok" && column("max_step") == h && column("error") > 0
plot for [h in "0 1e-06 1e-07 1e-08"] f u (column("dt_or_rtol")):(cv(real(h)) ? column("error") : 1/0) w lp pt 6 t 'max step '.h
set ylabel 'CVODE steps'
plot for [h in "0 1e-06 1e-07 1e-08"] f u (column("dt_or_rtol")):(strcol("integrator") eq "cvode" && column("max_step") == real(h) ? column("steps") : 1/0) w lp pt 6 t 'max step '.h
unset multiplot
