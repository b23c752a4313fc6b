# Figure 15 of Gili & Alonso (2002): the suction of each meniscus against its distance from the
# sample's centre, at several times (menisci_NNN.csv written at every snapshot by `wetgrain run`).
#   gnuplot -e "files='d/menisci_001.csv d/menisci_004.csv'; titles='t1 t2'; out='fig15.png'" scripts/plots/menisci_suction.gp
if (!exists("files")) { print "menisci_suction.gp: set files='a.csv b.csv ...'"; exit }
if (!exists("titles")) titles = files
if (!exists("out")) out = 'figure15_menisci_suction.png'
set datafile separator ','
set datafile commentschars '#'
set datafile columnheaders
set terminal pngcairo size 900,600 font 'Sans,11' noenhanced
set output out
set grid
set key outside right top
set title 'Suction of each meniscus against its distance from the centre (cf. Figure 15)'
set xlabel 'distance from the sample centre [mm]'
set ylabel 'meniscus suction [kPa]'
plot for [k=1:words(files)] word(files, k) u (column("radius")*1e3):(column("suction")/1000) w p pt 7 ps 0.5 t word(titles, k)
