# Written by cohflow (coupling/figures.cc); gnuplot -e "outfile='x.png'" this.gp
if (!exists('outfile')) outfile = 'figure.png'
set terminal pngcairo size 900,650 enhanced font 'Sans,12'
set output outfile
data = 'figures.dat'
N = 1
etas = '0 '
eta(j) = real(word(etas, j))
set key left top
set grid
set bars small
mu1 = 0.2687312551
mu2 = 0.5723022333
I0 = 0.07263541786
k0 = NaN
beta = NaN
alpha = NaN
nu_max0 = 0.8434944714
eta0 = NaN
qpmax = 0.6810515775
qp_note = ''
if (alpha != alpha) alpha = 0
mu(I) = mu1 + (mu2 - mu1)/(1 + I0/I)
cp(Ic, e) = k0*e/(1 - beta*log(1 - Ic))
# (P4) with I = Ic sqrt(1 + alpha eta): the analytic q/p(Ic)
qp(Ic, e) = mu(Ic*sqrt(1 + alpha*e)) + cp(Ic, e)*sqrt(1 - mu(Ic*sqrt(1 + alpha*e))**2)
label(j) = sprintf('{/Symbol h} = %g', eta(j))
set terminal pngcairo size 1100,850 enhanced font 'Sans,11'
set output outfile
set multiplot layout 2,2 title sprintf('collapse vs I_c = I/sqrt(1 + {/Symbol a h}), {/Symbol a} = %.3f', alpha)
set logscale x
set xlabel 'I_c'
set key right top
set ylabel 'c/(p {/Symbol h})'
set label 1 'no c/p: the table has no cohesive cells' at graph 0.5,0.5 center
plot [0.5:1] [0:1] -1 notitle
unset label 1
set key left bottom
set ylabel '{/Symbol n}/{/Symbol n}_{max}({/Symbol h})'
plot for [j=1:N] data index (j-1) using 13:($17 == 0 ? $14 : 1/0):15 with yerrorbars pt 7 ps 1.2 lc j title label(j), for [j=1:N] data index (j-1) using 13:($17 > 0 ? $14 : 1/0):15 with yerrorbars pt 6 ps 1.2 lc j notitle, 1/0 with points pt 6 ps 1.2 lc 'black' title 'open: shear band (not fitted)'
set key right top
set ylabel 'Z'
plot for [j=1:N] data index (j-1) using 13:($17 == 0 ? $9 : 1/0):10 with yerrorbars pt 7 ps 1.2 lc j title label(j), for [j=1:N] data index (j-1) using 13:($17 > 0 ? $9 : 1/0):10 with yerrorbars pt 6 ps 1.2 lc j notitle, 1/0 with points pt 6 ps 1.2 lc 'black' title 'open: shear band (not fitted)'
set key left top
set ylabel 'a_c'
plot for [j=1:N] data index (j-1) using 13:($17 == 0 ? $11 : 1/0):12 with yerrorbars pt 7 ps 1.2 lc j title label(j), for [j=1:N] data index (j-1) using 13:($17 > 0 ? $11 : 1/0):12 with yerrorbars pt 6 ps 1.2 lc j notitle, 1/0 with points pt 6 ps 1.2 lc 'black' title 'open: shear band (not fitted)'
unset multiplot
