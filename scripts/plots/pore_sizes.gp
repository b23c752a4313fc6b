# Figures 12 and 21 of Gili & Alonso (2002): pore size distributions, one curve per state.
# Each input is a pore-size table written by write_pore_sizes_csv (src/geometry/pore_network.cpp):
# one row per closed pore, equivalent diameter sqrt(4 A_free / pi) [m] in column 2.
#
#   gnuplot -e "files='A.csv B.csv'; titles='A B'; out='figure12.png'" scripts/plots/pore_sizes.gp
#
# files   space-separated tables (required)
# titles  one word per file for the key (default: the file names)
# out     PNG to write (default pore_sizes.png)
# bin     class width in mm (default 0.005 mm = 5 um; the paper's sizes span 0.025-0.12 mm)
# area    'free' (default: docs/theory/pores.md's pore size, from A_free) or 'polygon' (sqrt(4 A_polygon / pi),
#         the polygon through the grain centres, column 4: a comparison with the paper's range)
if (!exists("files")) { print "pore_sizes.gp: set files='a.csv b.csv ...'"; exit }
if (!exists("titles")) titles = files
if (!exists("out")) out = 'pore_sizes.png'
if (!exists("bin")) bin = 0.005
if (!exists("area")) area = 'free'

set datafile separator ','
set datafile commentschars '#'
set datafile columnheaders
set terminal pngcairo size 900,600 font 'Sans,11' noenhanced
set output out
set grid
set title 'Pore size distribution (cf. Figures 12 and 21): closed pores'
set xlabel area eq 'polygon' ? 'equivalent diameter of the pore polygon, sqrt(4 A_polygon / pi) [mm]' \
                             : 'equivalent pore diameter sqrt(4 A_free / pi) [mm]'
set ylabel 'closed pores [% of the number in each state]'
set xrange [0:*]
set yrange [0:*]

count = words(files)
array pores[count]
do for [k = 1:count] {
  stats word(files, k) u 2 nooutput
  pores[k] = STATS_records
}
# Each pore adds 100/N % to the class of its diameter (in mm); classes are centred on their middle.
class_middle(d_mm) = bin * (floor(d_mm / bin) + 0.5)
diameter_mm(free_diameter, polygon_area) = 1e3 * (area eq 'polygon' ? sqrt(4 * polygon_area / pi) : free_diameter)
plot for [k = 1:count] word(files, k) u (class_middle(diameter_mm($2, $4))):(100.0 / pores[k]) \
     smooth frequency w histeps lw 2 t sprintf('%s (%d pores)', word(titles, k), pores[k])
