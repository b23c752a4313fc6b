# Test 6.2 (Gili & Alonso 2002, Figure 17): porosity, the menisci's mean suction, the flooded pores
# and the kinetic energy against time while the boundary suction is lowered 90 -> 10 -> 0 kPa.
# `dir` holds timeseries.csv.
set datafile separator ','
set datafile commentschars '#'
set datafile columnheaders
set terminal pngcairo size 900,950 font 'Sans,11' noenhanced
set grid
set output dir.'/figure17_collapse.png'
set multiplot layout 5,1 title 'Wetting collapse: porosity, suction, flooding and kinetic energy against time (cf. Figure 17)'
set lmargin 12
set ylabel 'porosity n'
set y2label 'core porosity'
set y2tics
set ytics nomirror
set key horizontal top center
plot dir.'/timeseries.csv' u (column("t")*1e3):(column("porosity")) w l lw 2 lc 1 t 'boundary polygon', \
     ''                    u (column("t")*1e3):(column("core_porosity")) axes x1y2 w l lw 2 lc 5 t 'core (0.6 R_s, right axis)'
unset y2label
unset y2tics
set ytics mirror
set ylabel 'suction [kPa]'
set key top right
plot dir.'/timeseries.csv' u (column("t")*1e3):(column("s")/1000) w l lw 2 lc 2 t 'boundary', \
     ''                    u (column("t")*1e3):(column("mean_suction")/1000) w l lw 2 lc 3 t 'menisci (volume-weighted mean)'
set ylabel 'count'
plot dir.'/timeseries.csv' u (column("t")*1e3):(column("flooded_pores")) w l lw 2 lc 7 t 'flooded pores', \
     ''                    u (column("t")*1e3):(column("menisci")) w l lw 2 lc 8 t 'menisci'
set ylabel 'water balance error'
plot dir.'/timeseries.csv' u (column("t")*1e3):(column("water_balance_error")) w l lw 1 lc 6 notitle
set xlabel 't [ms]'
set ylabel 'kinetic energy [J]'
set logscale y
plot dir.'/timeseries.csv' u (column("t")*1e3):(column("kinetic_energy")) w l lw 2 lc 4 notitle
unset multiplot
