# mu(I) = mu1 + (mu2 - mu1) / (1 + I0 / I) to q/p and to tau/sigma_yy
mu(I, m1, m2, i0) = m1 + (m2 - m1) / (1 + i0 / I)
set fit quiet errorvariables
a1 = 0.27; a2 = 0.56; a0 = 0.09
fit mu(x, a1, a2, a0) 'flow_curve.dat' using 1:3:4 yerrors via a1, a2, a0
b1 = 0.27; b2 = 0.56; b0 = 0.09
fit mu(x, b1, b2, b0) 'flow_curve.dat' using 1:5:6 yerrors via b1, b2, b0
set print 'fit.txt'
print sprintf("q/p:          mu1 = %.5f +- %.5f, mu2 = %.5f +- %.5f, I0 = %.5f +- %.5f", a1, a1_err, a2, a2_err, a0, a0_err)
print sprintf("tau/sigma_yy: mu1 = %.5f +- %.5f, mu2 = %.5f +- %.5f, I0 = %.5f +- %.5f", b1, b1_err, b2, b2_err, b0, b0_err)
set terminal pngcairo size 800,600 font ',11' noenhanced
set output 'flow_curve.png'
set logscale x
set xlabel 'I (measured)'
set ylabel 'friction'
set key top left
set grid
set title 'eta = 0 flow curve: q/p (the tables) and tau/sigma_yy (what a plane balances)'
plot 'flow_curve.dat' using 1:3:4 with yerrorbars pt 7 lc 'blue' title 'q/p', \
     mu(x, a1, a2, a0) lc 'blue' title 'mu(I) fit to q/p', \
     'flow_curve.dat' using 1:5:6 with yerrorbars pt 5 lc 'red' title 'tau/sigma_yy', \
     mu(x, b1, b2, b0) lc 'red' title 'mu(I) fit to tau/sigma_yy'
