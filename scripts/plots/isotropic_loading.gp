# Figure 11 of Gili & Alonso (2002): porosity against net mean stress on the loading-unloading
# path of test 6.1; and porosity, p and kinetic energy against time. `dir` holds timeseries.csv.
# Columns are taken by name from the header row.
set datafile separator ','
set datafile commentschars '#'
set datafile columnheaders
set terminal pngcairo size 900,700 font 'Sans,11' noenhanced
set grid

set output dir.'/figure11_porosity_vs_p.png'
set title 'Test 6.1: isotropic loading and unloading at s = 90 kPa (cf. Figure 11)'
set xlabel 'net mean stress p [kPa]'
set ylabel 'porosity n'
plot dir.'/timeseries.csv' u (column("p")/1000):(column("porosity")) w l lw 2 lc 1 t 'wetgrain', \
     ''                    u (column("p")/1000):(column("porosity")) every ::0::0 w p pt 7 ps 1.5 lc 2 t 'start (point A)'

set output dir.'/timeline.png'
set multiplot layout 4,1 title 'Porosity, applied p, negative contacts and kinetic energy against time'
unset title
set xlabel ''
set ylabel 'porosity n'
plot dir.'/timeseries.csv' u (column("t")*1e3):(column("porosity")) w l lw 2 lc 1 notitle
set ylabel 'p [kPa]'
set key top right
plot dir.'/timeseries.csv' u (column("t")*1e3):(column("p")/1000) w l lw 2 lc 2 t 'applied p', \
     ''                    u (column("t")*1e3):(column("love_weber_p")/1000) w l lw 1 lc 3 t 'Love-Weber p of the contact forces'
set ylabel 'negative share'
plot dir.'/timeseries.csv' u (column("t")*1e3):(column("negative_normal_fraction")) w l lw 2 lc 6 t 'all solid contacts', \
     ''                    u (column("t")*1e3):(column("negative_drawn_fraction")) w l lw 2 lc 7 t 'contacts drawn (> 15 % of max)'
set xlabel 't [ms]'
set ylabel 'kinetic energy [J]'
set logscale y
plot dir.'/timeseries.csv' u (column("t")*1e3):(column("kinetic_energy")) w l lw 2 lc 4 notitle
unset multiplot
