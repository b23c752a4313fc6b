# Stability map of `wetgrain bench stability` (docs/benchmarks.md). `dir` holds stability.csv;
# writes stability.png. Explicit: energy growth against the step, blow-ups at the top edge;
# CVODE: error and steps against rtol, one line per maximum step (scene atol) and per atol.
if (!exists("name")) name = dir
set datafile separator ','
set datafile commentschars '#'
set datafile columnheaders
set terminal pngcairo size 1500,560 font 'Sans,11' noenhanced
set grid
f = dir.'/stability.csv'
set output dir.'/stability.png'
set multiplot layout 1,3 title name.': where the integrators fail'
set logscale xy
set format x '%.0e'
set format y '%.0e'
set key below
set xlabel 'explicit step dt [s]'
set ylabel 'largest kinetic energy / reference (finished runs); blow-ups at 1e10'
ex(s) = strcol("integrator") eq "explicit" && strcol("status") eq s
xe(d) = strcol("integrator") eq "explicit" ? column("dt_or_rtol") : 1/0
xc(d) = strcol("integrator") eq "cvode" ? column("dt_or_rtol") : 1/0
plot f u (xe(0)):(ex("ok") ? column("energy_growth") : 1/0) w lp pt 7 lc 1 t 'explicit: finished', \
     f u (xe(0)):(ex("blow-up") ? 1e10 : 1/0) w p pt 2 ps 2 lc 7 t 'explicit: blew up'
array H[4] = [0, 1e-6, 1e-7, 1e-8]
array A[3] = [1e-10, 1e-9, 1e-8]
cv(h, a) = strcol("integrator") eq "cvode" && strcol("status") eq "ok" && column("max_step") == h && abs(column("atol_position") - a) < 1e-3 * a
set xlabel 'CVODE rtol'
set ylabel 'error against the reference'
plot for [k=1:4] f u (xc(0)):(cv(H[k], 1e-12) && column("error") > 0 ? column("error") : 1/0) w lp pt 6 t sprintf('max step %g s, atol 1e-12 m', H[k]), \
     for [k=1:3] f u (xc(0)):(cv(0, A[k]) && column("error") > 0 ? column("error") : 1/0) w lp pt 4 dt 2 t sprintf('no max step, atol %g m', A[k])
set ylabel 'CVODE steps'
plot for [k=1:4] f u (xc(0)):(cv(H[k], 1e-12) ? column("steps") : 1/0) w lp pt 6 t sprintf('max step %g s, atol 1e-12 m', H[k]), \
     for [k=1:3] f u (xc(0)):(cv(0, A[k]) ? column("steps") : 1/0) w lp pt 4 dt 2 t sprintf('no max step, atol %g m', A[k])
unset multiplot
