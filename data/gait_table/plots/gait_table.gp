# gnuplot script written by gaitlab fit --plots; run `gnuplot gait_table.gp` in this folder.
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) { set terminal pngcairo size 1100,800 font ',11' } else { set terminal png size 1100,800 }
vmin = 0.25; vmax = 2
set palette defined (0 '#30123b', 1 '#4686fb', 2 '#1ae4b6', 3 '#a2fc3c', 4 '#fabb39', 5 '#e4460a', 6 '#7a0403')

# (a) KFE stiffness over phase and speed (cf. Pontón et al. 2014, Fig. 6)
set output 'kp_kfe_surface.png'
set multiplot layout 1,2 title 'KFE stiffness K_P over gait phase and speed: GP mean, learned policies in black'
set xrange [0:1]
set yrange [0:2.1]
set xlabel 'phase (0 = touch-down)'
set ylabel 'speed (m/s)'
set zlabel 'K_P KFE (Nm/rad)' rotate parallel
set ticslevel 0
set view 58,32
set pm3d at s
set grid
unset key
unset colorbox
splot 'kp_kfe_surface.dat' u 1:2:3 with pm3d, 'kp_kfe_learned.dat' u 1:2:3 with lines lw 3 lc rgb 'black'
set colorbox
set cblabel 'K_P KFE (Nm/rad)'
set xlabel 'normalised phase (0 = touch-down)'
set title 'black: learned speeds; dashed: lift-off (phase = d); pale: extrapolated' font ',10'
set key bottom right box opaque
set object 1 rect from graph 0, graph 0 to graph 1, first vmin fc rgb '#ffffff' fs transparent solid 0.45 noborder front
set object 2 rect from graph 0, first vmax to graph 1, graph 1 fc rgb '#ffffff' fs transparent solid 0.45 noborder front
plot 'kp_kfe_surface.dat' u 1:2:3 with image notitle, 'kp_kfe_learned.dat' u 1:2 with lines lw 2 lc rgb 'black' title 'learned', 'liftoff.dat' u 1:2 with lines dt 2 lw 2 lc rgb 'black' title 'lift-off'
unset multiplot
unset object 1
unset object 2
unset title
unset pm3d
unset key
unset cblabel
set xrange [*:*]
set yrange [*:*]

# (b) WCPG parameters over speed: GP mean +- 2 sd and the learned values
set output 'wcpg_vs_speed.png'
set grid
set xrange [0:2.1]
set multiplot layout 3,2 title 'WCPG parameters over speed: GP mean, +-2 sd band, learned policies (dots); dashed = learned range'
set xlabel 'speed (m/s)'
set ylabel 'H (m)'
set key top right box opaque
set arrow 1 from vmin, graph 0 to vmin, graph 1 nohead dt 2 lc rgb 'grey40'
set arrow 2 from vmax, graph 0 to vmax, graph 1 nohead dt 2 lc rgb 'grey40'
plot 'wcpg.dat' u 1:($2-2*$3):($2+2*$3) with filledcurves fc rgb '#b8cff5' title '+-2 sd', '' u 1:2 with lines lw 2 lc rgb '#1f4e9c' title 'GP mean', 'wcpg_learned.dat' u 1:2 with points pt 7 ps 1.3 lc rgb '#c0392b' title 'learned'
set xlabel 'speed (m/s)'
set ylabel 'L (m)'
set key top left box opaque
set arrow 1 from vmin, graph 0 to vmin, graph 1 nohead dt 2 lc rgb 'grey40'
set arrow 2 from vmax, graph 0 to vmax, graph 1 nohead dt 2 lc rgb 'grey40'
plot 'wcpg.dat' u 1:($4-2*$5):($4+2*$5) with filledcurves fc rgb '#b8cff5' title '+-2 sd', '' u 1:4 with lines lw 2 lc rgb '#1f4e9c' title 'GP mean', 'wcpg_learned.dat' u 1:3 with points pt 7 ps 1.3 lc rgb '#c0392b' title 'learned'
set xlabel 'speed (m/s)'
set ylabel 'd'
set key top right box opaque
set arrow 1 from vmin, graph 0 to vmin, graph 1 nohead dt 2 lc rgb 'grey40'
set arrow 2 from vmax, graph 0 to vmax, graph 1 nohead dt 2 lc rgb 'grey40'
plot 'wcpg.dat' u 1:($6-2*$7):($6+2*$7) with filledcurves fc rgb '#b8cff5' title '+-2 sd', '' u 1:6 with lines lw 2 lc rgb '#1f4e9c' title 'GP mean', 'wcpg_learned.dat' u 1:4 with points pt 7 ps 1.3 lc rgb '#c0392b' title 'learned'
set xlabel 'speed (m/s)'
set ylabel 'f (Hz)'
set key top left box opaque
set arrow 1 from vmin, graph 0 to vmin, graph 1 nohead dt 2 lc rgb 'grey40'
set arrow 2 from vmax, graph 0 to vmax, graph 1 nohead dt 2 lc rgb 'grey40'
plot 'wcpg.dat' u 1:($8-2*$9):($8+2*$9) with filledcurves fc rgb '#b8cff5' title '+-2 sd', '' u 1:8 with lines lw 2 lc rgb '#1f4e9c' title 'GP mean', 'wcpg_learned.dat' u 1:5 with points pt 7 ps 1.3 lc rgb '#c0392b' title 'learned'
set xlabel 'speed (m/s)'
set ylabel 'V (m/s)'
set key top left box opaque
set arrow 1 from vmin, graph 0 to vmin, graph 1 nohead dt 2 lc rgb 'grey40'
set arrow 2 from vmax, graph 0 to vmax, graph 1 nohead dt 2 lc rgb 'grey40'
plot 'wcpg.dat' u 1:($10-2*$11):($10+2*$11) with filledcurves fc rgb '#b8cff5' title '+-2 sd', '' u 1:10 with lines lw 2 lc rgb '#1f4e9c' title 'GP mean', 'wcpg_learned.dat' u 1:6 with points pt 7 ps 1.3 lc rgb '#c0392b' title 'learned'
unset multiplot
unset arrow 1
unset arrow 2
