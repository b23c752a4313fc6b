# Figure 29 of Gili & Alonso (2002): the axial (vertical, l11) and radial (horizontal, l22) strains
# of the wetting stage against the mobilised friction angle, each measured from the state before
# wetting (LA, LB, LC) to a common time after flooding. `table` is written by
# scripts/paper-figures.sh: phi_deg,e11,e22,porosity_change (strains positive in extension).
if (!exists("table")) { print "figure29.gp: set table='figure29.csv'"; exit }
if (!exists("out")) out = 'figure29_strains_vs_phi.png'
if (!exists("after")) after = ''
set datafile separator ','
set datafile commentschars '#'
set datafile columnheaders
set terminal pngcairo size 800,600 font 'Sans,11' noenhanced
set output out
set grid
set key top left
set title 'Wetting strains against phi_mob (cf. Figure 29)'.(after ne '' ? ', '.after.' after flooding' : '')
set xlabel 'mobilised friction angle phi_mob [deg]'
set ylabel 'strain of the wetting stage (extension > 0)'
set xrange [0:35]
set xzeroaxis lw 1
plot table u (column("phi_deg")):(column("e11")) w lp lw 2 pt 7 lc 1 t 'axial, (l11 - l11_L)/l11_L', \
     table u (column("phi_deg")):(column("e22")) w lp lw 2 pt 5 lc 2 t 'radial, (l22 - l22_L)/l22_L', \
     table u (column("phi_deg")):(column("e11") + column("e22")) w lp lw 1 pt 9 lc 3 t 'sum (areal strain)'
