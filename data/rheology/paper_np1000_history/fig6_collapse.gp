# Written by cohflow (coupling/figures.cc); gnuplot -e "outfile='x.png'" this.gp
if (!exists('outfile')) outfile = 'figure.png'
set terminal pngcairo size 900,650 enhanced font 'Sans,12'
set output outfile
data = 'figures.dat'
N = 4
etas = '0 5 10 20 '
eta(j) = real(word(etas, j))
set key left top
set grid
set bars small
mu1 = 0.2647132524
mu2 = 0.5568708004
I0 = 0.08664499404
k0 = 0.01440125168
beta = 4.490185254
alpha = 0
nu_max0 = 0.8129365395
eta0 = 117.1125534
qpmax = 0.7683009797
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
plot for [j=2:N] data index (j-1) using 13:($17 == 0 ? $7 : 1/0):8 with yerrorbars pt 7 ps 1.2 lc j title label(j), for [j=2:N] data index (j-1) using 13:($17 > 0 ? $7 : 1/0):8 with yerrorbars pt 6 ps 1.2 lc j notitle, 1/0 with points pt 6 ps 1.2 lc 'black' title 'open: shear band (not fitted)', cp(x, 1) with lines dt 2 lw 2 lc 'black' title sprintf('eq. 8: k_0 = %.3f, {/Symbol b} = %.2f', k0, beta)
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
