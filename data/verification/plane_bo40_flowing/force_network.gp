set terminal pngcairo size 1600,1573 background rgb 'white'
if (!exists("outfile")) outfile = 'force_network.png'
set output outfile
unset key
unset border
unset tics
set lmargin at screen 0
set rmargin at screen 1
set bmargin at screen 0
set tmargin at screen 0.977114
set size ratio -1
set xrange [0:40]
set yrange [-0.5:37.9287]
set label 1 'inclined plane, Bo = 40, t = 330.5 t0' at screen 0.01, screen 0.988557 left front font ',14'
plot 'force_network.dat' index 0 using 1:2:3 with circles lc rgb '#b0b0b0' lw 0.5, \
     'force_network.dat' index 1 using 1:2:3 with circles fs solid 1.0 noborder lc rgb 'black', \
     'force_network.dat' index 2 using 1:2:3:4 with vectors nohead lw 0.666667 lc rgb '#1f3a93', \
     'force_network.dat' index 3 using 1:2:3:4 with vectors nohead lw 1.33333 lc rgb '#1f3a93', \
     'force_network.dat' index 4 using 1:2:3:4 with vectors nohead lw 2 lc rgb '#1f3a93', \
     'force_network.dat' index 5 using 1:2:3:4 with vectors nohead lw 6 lc rgb '#1f3a93', \
     'force_network.dat' index 6 using 1:2:3:4 with vectors nohead lw 8 lc rgb '#1f3a93', \
     'force_network.dat' index 7 using 1:2:3:4 with vectors nohead lw 0.666667 lc rgb '#d62728'
