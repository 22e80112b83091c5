# Written by cohflow (coupling/curve_plot.cc); gnuplot -e "outfile='x.png'" this.gp
set terminal pngcairo size 800,800 font ',11' noenhanced
set output outfile
set title "continuum, cohesive plane (semi-analytic): reference_l2_error"
set xlabel 'CPU s'
set ylabel 'error against the closed form'
set grid
set key bottom left
set logscale y
set format y '%.0e'
set offsets graph 0.05, graph 0.2, graph 0.05, graph 0.05
plot 'study_reference_l2_error.dat' index 0 using 1:2 with lines lw 2 lc 'red' title "Pareto front", \
     'study_reference_l2_error.dat' index 1 using 1:2 with points pt 7 ps 0.6 lc 'blue' title "runs (labelled by setting)", \
     'study_reference_l2_error.dat' index 1 using 1:2:5 with labels left offset char 0.6,0.4 font ',8' tc 'gray20' notitle
