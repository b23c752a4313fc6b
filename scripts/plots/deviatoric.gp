# Figure 28(b) of Gili & Alonso (2002): the change of the sample's vertical and horizontal sizes,
# (l11 - l11_0)/l11_0 and (l22 - l22_0)/l22_0, against time in the deviatoric wetting tests (one
# run per phi_mob; l11 vertical, along sigma1). States (states.csv) are marked on l11.
#   gnuplot -e "files='a/timeseries.csv ...'; titles='10deg ...'; states='a/states.csv ...'; out='f.png'" scripts/plots/deviatoric.gp
if (!exists("files")) { print "deviatoric.gp: set files='a/timeseries.csv ...'"; exit }
if (!exists("titles")) titles = files
if (!exists("states")) states = ''
if (!exists("out")) out = 'figure28_sizes.png'
set datafile separator ','
set datafile commentschars '#'
set datafile columnheaders
set terminal pngcairo size 900,650 font 'Sans,11' noenhanced
set output out
set grid
set key outside right top
set title 'Deviatoric wetting: change of the sample sizes against time (cf. Figure 28b)'
set xlabel 't [ms]'
set ylabel 'relative change of l11 (solid, vertical) and l22 (dashed, horizontal)'
count = words(files)
array l11_0[count]
array l22_0[count]
do for [k = 1:count] {
  stats word(files, k) u (column("l11")) every ::0::0 nooutput
  l11_0[k] = STATS_min
  stats word(files, k) u (column("l22")) every ::0::0 nooutput
  l22_0[k] = STATS_min
}
if (states eq '') {
  plot for [k = 1:count] word(files, k) u (column("t")*1e3):((column("l11") - l11_0[k]) / l11_0[k]) w l lw 2 lc k t 'l11, '.word(titles, k), \
       for [k = 1:count] word(files, k) u (column("t")*1e3):((column("l22") - l22_0[k]) / l22_0[k]) w l lw 2 dt 2 lc k t 'l22, '.word(titles, k)
} else {
  plot for [k = 1:count] word(files, k) u (column("t")*1e3):((column("l11") - l11_0[k]) / l11_0[k]) w l lw 2 lc k t 'l11, '.word(titles, k), \
       for [k = 1:count] word(files, k) u (column("t")*1e3):((column("l22") - l22_0[k]) / l22_0[k]) w l lw 2 dt 2 lc k t 'l22, '.word(titles, k), \
       for [k = 1:count] word(states, k) u (column("t")*1e3):((column("l11") - l11_0[k]) / l11_0[k]) w p pt 7 ps 1.1 lc k notitle, \
       for [k = 1:count] word(states, k) u (column("t")*1e3):((column("l11") - l11_0[k]) / l11_0[k]):(stringcolumn("label")) w labels offset 1,0.8 tc lt k notitle
}
