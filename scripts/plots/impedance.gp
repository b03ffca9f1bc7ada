# KP and KD of each joint group over the gait phase, one curve per snapshot of the learning run
# (as Figs. 4-5 of Ponton et al. 2014), from impedance.csv (written by WriteLearnOutputs,
# learn/trot_learner.h): one gnuplot data block per snapshot, in the order of `updates`.
# Run by the library with RunPlotScript (lib/plot.h), which sets:
#   outdir   folder the PNG is written into (renamed into place only on success)
#   duty     final duty factor: the take-off (TO) line, in normalised phase
#   updates  the snapshot updates, space-separated, e.g. '0 10 20'
#   groups   the joint group names in column order, e.g. 'HAA HFE KFE'
# Columns: 3 phase_norm, then KP of each group (5, 6, 7) and KD of each group (8, 9, 10).
set datafile separator ','
set terminal pngcairo size 1200,700 font ',10'
set output outdir.'/impedance.png'
set multiplot layout 2,3 title 'Impedance over the gait phase (TD = touch-down, TO = take-off at the final duty factor)'
set xlabel 'normalised phase'
set key outside right
set key top right font ',8'
set xrange [0:1]
set arrow 1 from 0, graph 0 to 0, graph 1 nohead dt 2 lc rgb 'gray'
set arrow 2 from duty, graph 0 to duty, graph 1 nohead dt 2 lc rgb 'gray'
set label 1 'TD' at graph 0.01, graph 0.95
set label 2 'TO' at duty, graph 0.95
do for [kind = 0:1] {
  do for [k = 1:words(groups)] {
    set ylabel (kind == 0 ? 'KP ' : 'KD ').word(groups, k).(kind == 0 ? ' [Nm/rad]' : ' [Nm s/rad]')
    col = 4 + 3 * kind + k
    plot for [b = 1:words(updates)] 'impedance.csv' index (b - 1) using 3:col with lines lw 2 \
         title 'update '.word(updates, b)
  }
}
unset multiplot
