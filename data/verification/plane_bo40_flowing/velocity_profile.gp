# Written by cohflow (coupling/curve_plot.cc); gnuplot -e "outfile='x.png'" this.gp
set terminal pngcairo size 800,800 font ',11' noenhanced
set output outfile
set title "time-averaged velocity profile, inclined plane, Bo = 40, t = 330.5 t0"
set xlabel 'u  [sqrt(g d)]'
set ylabel 'z  [d]'
set grid
set key top left
set arrow from graph 0, first 0 to graph 1, first 0 nohead dt 2 lc 'gray40'
set arrow from graph 0, first 34.05721618 to graph 1, first 34.05721618 nohead dt 2 lc 'gray40'
plot 'velocity_profile.dat' index 0 using 1:2:3 with xerrorbars pt 7 ps 0.6 lc 'blue' title "DEM (coarse-grained, +- standard error)"
