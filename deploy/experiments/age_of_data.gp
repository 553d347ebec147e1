# deploy/experiments/age_of_data.gp: P_V and P_F vs server-added age of data.
# gnuplot -e "data='results.dat'; out='age_of_data.png'; scen='NAME'" age_of_data.gp
set terminal pngcairo size 800,500 font ",10"
set output out
set title sprintf("%s: P_V and P_F vs age of data (rover on the master)", scen) noenhanced
set xlabel "server-added age of data (ms)"
set ylabel "P_V (% of epochs)" noenhanced
set y2label "P_F (% of epochs)" noenhanced
set y2tics
set ytics nomirror
set yrange [0:110]
set y2range [0:*]
set grid
set key center right
plot data using 2:4 with linespoints lw 2 pt 7 title "P_V" noenhanced, \
     data using 2:5 axes x1y2 with linespoints lw 2 pt 5 title "P_F (right axis)" noenhanced
