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
set logscale x
set xlabel 'I'
set ylabel '{/Symbol n}'
set key left bottom
set title 'packing fraction vs I'
plot for [j=1:N] data index (j-1) using 1:($17 == 0 ? $5 : 1/0):6 with yerrorbars pt 7 ps 1.2 lc j title label(j), for [j=1:N] data index (j-1) using 1:($17 > 0 ? $5 : 1/0):6 with yerrorbars pt 6 ps 1.2 lc j notitle, 1/0 with points pt 6 ps 1.2 lc 'black' title 'open: shear band (not fitted)'
