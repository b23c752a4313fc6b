# Figure 14 (cf. Gili & Alonso 2002): the change of each meniscus's suction after the sudden load,
# from the tables that scripts/plots/suction_change.sh writes into `dir`.
set datafile separator ','
set datafile columnheaders
set terminal pngcairo size 900,800 font 'Sans,11' noenhanced
set output dir.'/figure14_suction_change.png'
set grid
set multiplot layout 2,1 title 'Local suction change of each meniscus after the sudden load (liquid water; cf. Figure 14)'
set xlabel 't [us]'
set ylabel '(s - s_0)/s_0 [%]'
set key top right
plot dir.'/suction_change.csv' u (column("t")*1e6):(column("relative_change")*100) w p pt 7 ps 0.25 lc rgb '#999999' t 'each meniscus', \
     dir.'/suction_change_summary.csv' u (column("t")*1e6):(column("largest_increase")*100) w lp pt 7 lw 2 lc 1 t 'largest increase', \
     ''                                u (column("t")*1e6):(column("largest_decrease")*100) w lp pt 7 lw 2 lc 2 t 'largest decrease', \
     ''                                u (column("t")*1e6):(column("mean_change")*100) w lp pt 7 lw 2 lc 3 t 'mean'
set xlabel 'distance from the sample centre [mm]'
set cblabel 't [us]'
set palette rgb 33,13,10
plot dir.'/suction_change.csv' u (column("radius")*1e3):(column("relative_change")*100):(column("t")*1e6) w p pt 7 ps 0.4 lc palette notitle
unset multiplot
