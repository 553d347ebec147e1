# deploy/experiments/baseline.gp: P_V per station (bar chart).
# gnuplot -e "data='results.dat'; out='baseline_pv.png'; scen='NAME'" baseline.gp
set terminal pngcairo size 800,500 font ",10"
set output out
set title sprintf("%s: P_V per reference station (age of data 0)", scen) noenhanced
set ylabel "P_V (% of epochs)" noenhanced
set yrange [0:110]
set style fill solid 0.6 border -1
set boxwidth 0.6
set grid ytics
unset key
plot data using 0:4:xtic(1) with boxes, \
     data using 0:($4+4):7 with labels font ",11"
