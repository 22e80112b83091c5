# Written by cohflow (coupling/curve_plot.cc); gnuplot -e "outfile='x.png'" this.gp
set terminal pngcairo size 800,800 font ',11' noenhanced
set output outfile
set title "DEM shear cell, I = 0.1, eta = 10: coordination"
set xlabel 'CPU s'
set ylabel 'relative error, sqrt(bias^2 + noise^2)'
set grid
set key bottom left
set logscale y
set format y '%.0e'
set offsets graph 0.05, graph 0.2, graph 0.05, graph 0.05
plot 'study_coordination.dat' index 0 using 1:2 with lines lw 2 lc 'red' title "Pareto front", \
     'study_coordination.dat' index 1 using 1:2 with points pt 7 ps 0.6 lc 'blue' title "runs (labelled by setting)", \
     'study_coordination.dat' index 1 using 1:2:5 with labels left offset char 0.6,0.4 font ',8' tc 'gray20' notitle, \
     'study_coordination.dat' index 2 using 1:2 with points pt 7 ps 0.6 lc 'gray50' title "flagged (shear band, not converged, ...)", \
     'study_coordination.dat' index 2 using 1:2:5 with labels left offset char 0.6,0.4 font ',8' tc 'gray20' notitle
