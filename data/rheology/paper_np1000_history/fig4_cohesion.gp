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
set logscale x
set xlabel 'I'
set ylabel 'c/(p {/Symbol h})'
set key right top
set title 'cohesion (P4, consistent form) vs I'
plot for [j=2:N] data index (j-1) using 1:($17 == 0 ? $7 : 1/0):8 with yerrorbars pt 7 ps 1.2 lc j title label(j), for [j=2:N] data index (j-1) using 1:($17 > 0 ? $7 : 1/0):8 with yerrorbars pt 6 ps 1.2 lc j notitle, 1/0 with points pt 6 ps 1.2 lc 'black' title 'open: shear band (not fitted)'
