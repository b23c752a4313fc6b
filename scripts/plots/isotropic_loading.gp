# Figure 11 of Gili & Alonso (2002): porosity against net mean stress on the loading-unloading
# path of test 6.1; and porosity, p and kinetic energy against time. `dir` holds timeseries.csv.
set datafile separator ','
set datafile commentschars '#'
set key autotitle columnhead
set terminal pngcairo size 900,600 font 'Sans,11' noenhanced
set grid

set output dir.'/figure11_porosity_vs_p.png'
set title 'Test 6.1: isotropic loading and unloading at s = 90 kPa (cf. Figure 11)'
set xlabel 'net mean stress p [kPa]'
set ylabel 'porosity n'
plot dir.'/timeseries.csv' u ($2/1000):6 w l lw 2 lc 1 notitle, \
     ''                    u ($2/1000):6 every ::0::0 w p pt 7 ps 1.5 lc 2 t 'start (point A)', \
     ''                    u ($2/1000):6 every ::0 w p pt 0 notitle

set output dir.'/timeline.png'
set title 'Test 6.1: porosity, applied p and kinetic energy against time'
set multiplot layout 3,1
set xlabel ''
set ylabel 'porosity n'
plot dir.'/timeseries.csv' u ($1*1e3):6 w l lw 2 lc 1 notitle
set ylabel 'p [kPa]'
plot dir.'/timeseries.csv' u ($1*1e3):($2/1000) w l lw 2 lc 2 notitle, \
     ''                    u ($1*1e3):($12/1000) w l lw 1 lc 3 t 'Love-Weber p of the contact forces'
set xlabel 't [ms]'
set ylabel 'kinetic energy [J]'
set logscale y
plot dir.'/timeseries.csv' u ($1*1e3):10 w l lw 2 lc 4 notitle
unset multiplot
