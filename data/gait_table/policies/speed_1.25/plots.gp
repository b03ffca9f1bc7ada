set datafile separator ','
set terminal pngcairo size 1000,600 font ',10'
set output 'learning_curve.png'
set title 'Noiseless cost per term (stacked)'
set xlabel 'update'
set ylabel 'cost'
set key outside right
set style fill solid 0.8 noborder
plot 'learning_curve.csv' every ::1 using 1:($4+$5+$6+$7+$8+$9+$10) with filledcurves x1 lc rgb '#e377c2' title 'control (gains)', 'learning_curve.csv' every ::1 using 1:($4+$5+$6+$7+$8+$9) with filledcurves x1 lc rgb '#444444' title 'fall', 'learning_curve.csv' every ::1 using 1:($4+$5+$6+$7+$8) with filledcurves x1 lc rgb '#e6c229' title 'pitch-roll variance', 'learning_curve.csv' every ::1 using 1:($4+$5+$6+$7) with filledcurves x1 lc rgb '#9467bd' title 'torques', 'learning_curve.csv' every ::1 using 1:($4+$5+$6) with filledcurves x1 lc rgb '#d62728' title 'joint limits', 'learning_curve.csv' every ::1 using 1:($4+$5) with filledcurves x1 lc rgb '#2ca02c' title 'energy (CoT)', 'learning_curve.csv' every ::1 using 1:($4) with filledcurves x1 lc rgb '#1f77b4' title 'speed tracking', 'learning_curve.csv' every ::1 using 1:2 with lines lw 2 lc rgb 'black' title 'total'
set output 'impedance.png'
set terminal pngcairo size 1200,700 font ',10'
unset title
set multiplot layout 2,3 title 'Impedance over the gait phase (TD = touch-down, TO = take-off at the final duty factor)'
set xlabel 'normalised phase'
set key top right font ',8'
set xrange [0:1]
unset arrow
set arrow from 0, graph 0 to 0, graph 1 nohead dt 2 lc rgb 'gray'
set arrow from 0.40542, graph 0 to 0.40542, graph 1 nohead dt 2 lc rgb 'gray'
set label 1 'TD' at graph 0.01, graph 0.95
set label 2 'TO' at 0.40542, graph 0.95
set ylabel 'KP HAA [Nm/rad]'
plot 'impedance.csv' index 0 using 3:5 with lines lw 2 title 'update 0', 'impedance.csv' index 1 using 3:5 with lines lw 2 title 'update 10', 'impedance.csv' index 2 using 3:5 with lines lw 2 title 'update 20', 'impedance.csv' index 3 using 3:5 with lines lw 2 title 'update 30', 'impedance.csv' index 4 using 3:5 with lines lw 2 title 'update 40', 'impedance.csv' index 5 using 3:5 with lines lw 2 title 'update 50'
unset arrow
set arrow from 0, graph 0 to 0, graph 1 nohead dt 2 lc rgb 'gray'
set arrow from 0.40542, graph 0 to 0.40542, graph 1 nohead dt 2 lc rgb 'gray'
set label 1 'TD' at graph 0.01, graph 0.95
set label 2 'TO' at 0.40542, graph 0.95
set ylabel 'KP HFE [Nm/rad]'
plot 'impedance.csv' index 0 using 3:6 with lines lw 2 title 'update 0', 'impedance.csv' index 1 using 3:6 with lines lw 2 title 'update 10', 'impedance.csv' index 2 using 3:6 with lines lw 2 title 'update 20', 'impedance.csv' index 3 using 3:6 with lines lw 2 title 'update 30', 'impedance.csv' index 4 using 3:6 with lines lw 2 title 'update 40', 'impedance.csv' index 5 using 3:6 with lines lw 2 title 'update 50'
unset arrow
set arrow from 0, graph 0 to 0, graph 1 nohead dt 2 lc rgb 'gray'
set arrow from 0.40542, graph 0 to 0.40542, graph 1 nohead dt 2 lc rgb 'gray'
set label 1 'TD' at graph 0.01, graph 0.95
set label 2 'TO' at 0.40542, graph 0.95
set ylabel 'KP KFE [Nm/rad]'
plot 'impedance.csv' index 0 using 3:7 with lines lw 2 title 'update 0', 'impedance.csv' index 1 using 3:7 with lines lw 2 title 'update 10', 'impedance.csv' index 2 using 3:7 with lines lw 2 title 'update 20', 'impedance.csv' index 3 using 3:7 with lines lw 2 title 'update 30', 'impedance.csv' index 4 using 3:7 with lines lw 2 title 'update 40', 'impedance.csv' index 5 using 3:7 with lines lw 2 title 'update 50'
unset arrow
set arrow from 0, graph 0 to 0, graph 1 nohead dt 2 lc rgb 'gray'
set arrow from 0.40542, graph 0 to 0.40542, graph 1 nohead dt 2 lc rgb 'gray'
set label 1 'TD' at graph 0.01, graph 0.95
set label 2 'TO' at 0.40542, graph 0.95
set ylabel 'KD HAA [Nm s/rad]'
plot 'impedance.csv' index 0 using 3:8 with lines lw 2 title 'update 0', 'impedance.csv' index 1 using 3:8 with lines lw 2 title 'update 10', 'impedance.csv' index 2 using 3:8 with lines lw 2 title 'update 20', 'impedance.csv' index 3 using 3:8 with lines lw 2 title 'update 30', 'impedance.csv' index 4 using 3:8 with lines lw 2 title 'update 40', 'impedance.csv' index 5 using 3:8 with lines lw 2 title 'update 50'
unset arrow
set arrow from 0, graph 0 to 0, graph 1 nohead dt 2 lc rgb 'gray'
set arrow from 0.40542, graph 0 to 0.40542, graph 1 nohead dt 2 lc rgb 'gray'
set label 1 'TD' at graph 0.01, graph 0.95
set label 2 'TO' at 0.40542, graph 0.95
set ylabel 'KD HFE [Nm s/rad]'
plot 'impedance.csv' index 0 using 3:9 with lines lw 2 title 'update 0', 'impedance.csv' index 1 using 3:9 with lines lw 2 title 'update 10', 'impedance.csv' index 2 using 3:9 with lines lw 2 title 'update 20', 'impedance.csv' index 3 using 3:9 with lines lw 2 title 'update 30', 'impedance.csv' index 4 using 3:9 with lines lw 2 title 'update 40', 'impedance.csv' index 5 using 3:9 with lines lw 2 title 'update 50'
unset arrow
set arrow from 0, graph 0 to 0, graph 1 nohead dt 2 lc rgb 'gray'
set arrow from 0.40542, graph 0 to 0.40542, graph 1 nohead dt 2 lc rgb 'gray'
set label 1 'TD' at graph 0.01, graph 0.95
set label 2 'TO' at 0.40542, graph 0.95
set ylabel 'KD KFE [Nm s/rad]'
plot 'impedance.csv' index 0 using 3:10 with lines lw 2 title 'update 0', 'impedance.csv' index 1 using 3:10 with lines lw 2 title 'update 10', 'impedance.csv' index 2 using 3:10 with lines lw 2 title 'update 20', 'impedance.csv' index 3 using 3:10 with lines lw 2 title 'update 30', 'impedance.csv' index 4 using 3:10 with lines lw 2 title 'update 40', 'impedance.csv' index 5 using 3:10 with lines lw 2 title 'update 50'
unset multiplot
