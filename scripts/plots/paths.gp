# One quantity of timeseries.csv against another along one or more runs, with the paper's named
# states (states.csv from scripts/path-states.sh) marked and labelled. Used for Figures 19, 22, 23,
# 28 and 30 of Gili & Alonso (2002).
#
#   gnuplot -e "files='a/timeseries.csv b/timeseries.csv'; titles='ACD AEF'; xcol='t'; ycol='porosity'; \
#               states='a/states.csv b/states.csv'; out='fig.png'; name='Porosity along ...'" scripts/plots/paths.gp
#
# files    timeseries.csv of each run (required); titles: one word each for the key (default files)
# xcol, ycol column names (default t and porosity); t is drawn in ms, p and s in kPa, l11 and l22 in mm,
#          phi_mob in degrees, anything else as it is
# states   states.csv of each run, in the same order ('' or missing: no labels)
# t0       time origin of each run in s, one number per run (default 0), e.g. t0='0 1.5e-3'
# tmin, tmax  only the rows with tmin <= t <= tmax of each run (s, one number per run; default all)
# xrange   e.g. xrange='[0:3]' (default autoscale)
# relative 'yes': y as the change from its first value in each run (y - y0)/y0 (for l11, l22)
# out      PNG to write; name: the chart's title
if (!exists("files")) { print "paths.gp: set files='a/timeseries.csv ...'"; exit }
if (!exists("titles")) titles = files
if (!exists("xcol")) xcol = 't'
if (!exists("ycol")) ycol = 'porosity'
if (!exists("states")) states = ''
if (!exists("t0")) t0 = ''
if (!exists("relative")) relative = 'no'
if (!exists("tmin")) tmin = ''
if (!exists("tmax")) tmax = ''
if (!exists("xrange")) xrange = '[*:*]'
if (!exists("out")) out = 'paths.png'
if (!exists("name")) name = ''
if (!exists("xlabel")) xlabel = ''
if (!exists("ylabel")) ylabel = ''

set datafile separator ','
set datafile commentschars '#'
set datafile columnheaders
set terminal pngcairo size 900,650 font 'Sans,11' noenhanced
set output out
set grid
set key outside right top
set title name

scale(c) = (c eq 't') ? 1e3 : ((c eq 'p' || c eq 's') ? 1e-3 : ((c eq 'l11' || c eq 'l22') ? 1e3 : ((c eq 'phi_mob') ? 180.0 / pi : 1.0)))
unit(c) = (c eq 't') ? 't [ms]' : ((c eq 'p') ? 'net mean stress p [kPa]' : ((c eq 's') ? 'suction s [kPa]' : \
          ((c eq 'l11' || c eq 'l22') ? c.' [mm]' : ((c eq 'phi_mob') ? 'phi_mob [deg]' : c))))
set xlabel (xlabel ne '' ? xlabel : unit(xcol))
set ylabel (ylabel ne '' ? ylabel : (relative eq 'yes' ? '('.ycol.' - '.ycol.'_0) / '.ycol.'_0' : unit(ycol)))

shift(k) = (words(t0) >= k) ? real(word(t0, k)) : 0.0
lo(k) = (words(tmin) >= k) ? real(word(tmin, k)) : -1e300
hi(k) = (words(tmax) >= k) ? real(word(tmax, k)) : 1e300
inside(k) = column("t") >= lo(k) - 1e-12 && column("t") <= hi(k) + 1e-12
eval('set xrange '.xrange)
# The first value of y in each run, for relative changes.
count = words(files)
array first[count]
do for [k = 1:count] {
  stats word(files, k) u (column(ycol)) every ::0::0 nooutput
  first[k] = STATS_min
}
xv(k) = !inside(k) ? NaN : (xcol eq 't') ? (column("t") - shift(k)) * 1e3 : column(xcol) * scale(xcol)
yv(k) = (relative eq 'yes') ? (column(ycol) - first[k]) / first[k] : column(ycol) * scale(ycol)
sxv(k) = !inside(k) ? NaN : (xcol eq 't') ? (column("t") - shift(k)) * 1e3 : column(xcol) * scale(xcol)
syv(k) = (relative eq 'yes') ? (column(ycol) - first[k]) / first[k] : column(ycol) * scale(ycol)

if (states eq '') {
  plot for [k = 1:count] word(files, k) u (xv(k)):(yv(k)) w l lw 2 lc k t word(titles, k)
} else {
  plot for [k = 1:count] word(files, k) u (xv(k)):(yv(k)) w l lw 2 lc k t word(titles, k), \
       for [k = 1:words(states)] word(states, k) u (sxv(k)):(syv(k)) w p pt 7 ps 1.2 lc k notitle, \
       for [k = 1:words(states)] word(states, k) u (sxv(k)):(syv(k)):(stringcolumn("label")) w labels offset 1,0.8 tc lt k notitle
}
