# Figure 32 of Gili & Alonso (2002): a polar diagram of the orientations of the capillary forces
# (scripts/orientation-rose.sh writes the outline). 0 degrees is horizontal (the minor principal
# stress sigma2 in the deviatoric tests), 90 degrees vertical (the major, sigma1).
#   gnuplot -e "rose='x_rose.dat'; out='figure32.png'; name='...'" scripts/plots/orientation_rose.gp
if (!exists("rose")) { print "orientation_rose.gp: set rose='..._rose.dat'"; exit }
if (!exists("out")) out = 'figure32_orientations.png'
if (!exists("name")) name = 'Orientation of the capillary forces (cf. Figure 32)'
set datafile separator ','
set datafile commentschars '#'
set terminal pngcairo size 800,800 font 'Sans,11' noenhanced
set output out
set title name
set angles degrees
set polar
set size square
unset border
unset xtics
unset ytics
set grid polar 30
set rtics
set ttics 0,30 format '%g'
set key bottom center horizontal
set label 1 '0 deg: horizontal (sigma2)' at graph 1.0, 0.47 right
set label 2 '90 deg: vertical (sigma1)' at graph 0.52, 0.97 left
plot rose u 1:2 w l lw 2.5 lc rgb '#1f4fa0' t 'share of the capillary force, all menisci', \
     rose u 1:4 w l lw 2 dt 2 lc rgb '#c03020' t 'share, menisci with a negative total normal force', \
     rose u 1:3 w l lw 1 lc rgb '#808080' t 'share of the number of menisci'
