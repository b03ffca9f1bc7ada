# The gait table's plots (gaitlab fit --plots, gaitlab table), drawn from the data files that
# WriteGaitTablePlotData writes into the folder it runs in:
#   kp_kfe_surface.dat  phase_norm speed kp_kfe, one block per grid speed (GP mean)
#   kp_kfe_learned.dat  phase_norm speed kp_kfe, one block per learned policy
#   liftoff.dat         d speed, per grid speed
#   wcpg.dat            speed H H_sd L L_sd d d_sd f f_sd V V_sd extrapolated
#   wcpg_learned.dat    speed H L d f V
# Variables (gnuplot -e): outdir (where the PNGs go), vmin/vmax (the learned range, m/s),
# smin/smax (the grid's range, m/s), keys (five words, the key corner of each WCPG panel: 'left'
# for a rising trend, 'right' for a falling one).
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) { set terminal pngcairo size 1100,800 font ',11' } else { set terminal png size 1100,800 }
set palette defined (0 '#30123b', 1 '#4686fb', 2 '#1ae4b6', 3 '#a2fc3c', 4 '#fabb39', 5 '#e4460a', 6 '#7a0403')

# (a) KFE stiffness over phase and speed (cf. Pontón et al. 2014, Fig. 6)
set output outdir.'/kp_kfe_surface.png'
set multiplot layout 1,2 title 'KFE stiffness K_P over gait phase and speed: GP mean, learned policies in black'
set xrange [0:1]
set yrange [smin:smax]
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
set output outdir.'/wcpg_vs_speed.png'
set grid
set xrange [smin:smax]
set multiplot layout 3,2 title 'WCPG parameters over speed: GP mean, +-2 sd band, learned policies (dots); dashed = learned range'
array labels[5] = ['H (m)', 'L (m)', 'd', 'f (Hz)', 'V (m/s)']
do for [k = 1:5] {
  m = 2 * k        # wcpg.dat: the mean's column; its sd follows
  sd = m + 1
  learned = k + 1  # wcpg_learned.dat: the learned values' column
  set xlabel 'speed (m/s)'
  set ylabel labels[k]
  eval sprintf("set key top %s box opaque", word(keys, k))
  set arrow 1 from vmin, graph 0 to vmin, graph 1 nohead dt 2 lc rgb 'grey40'
  set arrow 2 from vmax, graph 0 to vmax, graph 1 nohead dt 2 lc rgb 'grey40'
  plot 'wcpg.dat' u 1:(column(m) - 2 * column(sd)):(column(m) + 2 * column(sd)) with filledcurves fc rgb '#b8cff5' title '+-2 sd', \
       '' u 1:m with lines lw 2 lc rgb '#1f4e9c' title 'GP mean', \
       'wcpg_learned.dat' u 1:learned with points pt 7 ps 1.3 lc rgb '#c0392b' title 'learned'
}
unset multiplot
