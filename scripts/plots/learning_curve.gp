# The noiseless learning curve of `gaitlab learn`, cost per term stacked (as Fig. 3 of Ponton et
# al. 2014), from learning_curve.csv (written by WriteLearnOutputs, learn/trot_learner.h).
# Run by the library with RunPlotScript (lib/plot.h), which sets:
#   outdir  folder the PNG is written into (renamed into place only on success)
# By hand: gnuplot -e "outdir='.'" scripts/plots/learning_curve.gp  (in the run's folder)
# Columns: 1 update, 2 total, 4 speed, 5 energy, 6 joint_limits, 7 torques, 8 pitch_roll, 9 fall,
# 10 control.  Row 0 of the data is the header.
set datafile separator ','
set terminal pngcairo size 1000,600 font ',10'
set output outdir.'/learning_curve.png'
set title 'Noiseless cost per term (stacked)'
set xlabel 'update'
set ylabel 'cost'
set key outside right
set style fill solid 0.8 noborder
f = 'learning_curve.csv'
# The area of term c reaches up to the sum of terms 0..c; the highest is drawn first.
plot f every ::1 using 1:($4+$5+$6+$7+$8+$9+$10) with filledcurves x1 lc rgb '#e377c2' title 'control (gains)', \
     f every ::1 using 1:($4+$5+$6+$7+$8+$9) with filledcurves x1 lc rgb '#444444' title 'fall', \
     f every ::1 using 1:($4+$5+$6+$7+$8) with filledcurves x1 lc rgb '#e6c229' title 'pitch-roll variance', \
     f every ::1 using 1:($4+$5+$6+$7) with filledcurves x1 lc rgb '#9467bd' title 'torques', \
     f every ::1 using 1:($4+$5+$6) with filledcurves x1 lc rgb '#d62728' title 'joint limits', \
     f every ::1 using 1:($4+$5) with filledcurves x1 lc rgb '#2ca02c' title 'energy (CoT)', \
     f every ::1 using 1:($4) with filledcurves x1 lc rgb '#1f77b4' title 'speed tracking', \
     f every ::1 using 1:2 with lines lw 2 lc rgb 'black' title 'total'
