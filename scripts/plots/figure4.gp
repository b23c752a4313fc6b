# gnuplot script for scripts/figure4.sh; `dir` holds the CSV tables and receives the PNGs.
set datafile separator ','
set datafile missing 'nan'
set terminal pngcairo size 900,620 font 'Sans,11' noenhanced
set key outside right top
set grid

set output dir.'/figure4_force.png'
set title 'Capillary force between equal spheres R = 20 um (cf. Gili & Alonso 2002, Figure 4)'
set xlabel 'filling angle psi [rad]'
set ylabel 'F / (2 pi sigma R)'
set yrange [0:1.1]
plot \
  dir.'/figure4_gap_-0p2um.csv' u 2:5 w l lw 2 lc 1 t 'D = -0.2 um (over) toroidal', \
  ''                            u 6:9 w p pt 6 lc 1 t 'D = -0.2 um Young-Laplace', \
  dir.'/figure4_gap_0.csv'      u 2:5 w l lw 2 lc 2 t 'D = 0 (strict) toroidal', \
  ''                            u 6:9 w p pt 6 lc 2 t 'D = 0 Young-Laplace', \
  dir.'/figure4_gap_0p2um.csv'  u 2:5 w l lw 2 lc 3 t 'D = 0.2 um (quasi) toroidal', \
  ''                            u 6:9 w p pt 6 lc 3 t 'D = 0.2 um Young-Laplace', \
  dir.'/figure4_gap_0p5um.csv'  u 2:5 w l lw 2 lc 4 t 'D = 0.5 um toroidal', \
  ''                            u 6:9 w p pt 6 lc 4 t 'D = 0.5 um Young-Laplace', \
  dir.'/figure4_gap_1um.csv'    u 2:5 w l lw 2 lc 7 t 'D = 1 um toroidal', \
  ''                            u 6:9 w p pt 6 lc 7 t 'D = 1 um Young-Laplace'

set output dir.'/figure4_error.png'
set title 'Toroidal approximation against exact Young-Laplace, at equal suction'
set xlabel 'suction s [kPa]'
set ylabel 'toroidal / Young-Laplace - 1  [%]'
set logscale x
set autoscale y
plot \
  dir.'/error_gap_0.csv'     u ($1/1000):($10*100) w lp pt 7 ps 0.6 lc 1 t 'force, D = 0, R1 = R2 = 20 um', \
  ''                         u ($1/1000):($11*100) w lp pt 5 ps 0.6 lc 1 dt 2 t 'volume, D = 0', \
  dir.'/error_gap_0p2um.csv' u ($1/1000):($10*100) w lp pt 7 ps 0.6 lc 3 t 'force, D = 0.2 um', \
  ''                         u ($1/1000):($11*100) w lp pt 5 ps 0.6 lc 3 dt 2 t 'volume, D = 0.2 um', \
  dir.'/error_unequal.csv'   u ($1/1000):($10*100) w lp pt 7 ps 0.6 lc 4 t 'force, D = 0, 15 / 25 um', \
  ''                         u ($1/1000):($11*100) w lp pt 5 ps 0.6 lc 4 dt 2 t 'volume, D = 0, 15 / 25 um'
