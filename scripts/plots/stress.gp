# The stress suite's bar chart (gaitlab stress --out DIR), from stress.dat written there:
#   scenario reach_policy reach_reference   (the fraction of each scenario's range survived by
#   every seed: 0 = fails undisturbed or at the first step, 1 = the whole range; NaN = no reference)
# Variables (gnuplot -e): outdir (where the PNG goes), title, reference (1: draw the RCF bars).
if (strstrt(GPVAL_TERMINALS, 'pngcairo') > 0) { set terminal pngcairo size 1100,520 font ',11' } else { set terminal png size 1100,520 }
set output outdir.'/stress.png'
set title title noenhanced
set termoption noenhanced
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set boxwidth 0.9
set yrange [0:1.05]
set ylabel 'fraction of the range survived'
set xtics rotate by -35 nomirror
set grid ytics
set key outside top center horizontal
if (reference) {
  plot 'stress.dat' u 2:xtic(1) t 'policy' lc rgb '#1f77b4', '' u 3 t 'RCF default' lc rgb '#aaaaaa'
} else {
  plot 'stress.dat' u 2:xtic(1) t 'policy' lc rgb '#1f77b4'
}
