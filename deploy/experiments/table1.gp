# deploy/experiments/table1.gp: Table 1, ours beside the paper's: P_V (top) and P_F (bottom) per row.
# gnuplot -e "data='table1.dat'; out='table1.png'; ttl='TITLE'" table1.gp
set terminal pngcairo size 1000,700 font ",10"
set output out
set multiplot layout 2,1 title ttl noenhanced
set style data histograms
set style histogram clustered gap 1
set style fill solid 0.8 border -1
set boxwidth 0.9
set grid ytics
set xlabel "Table 1 row"
set key top right
set ylabel "P_V (% of epochs)" noenhanced
set yrange [0:100]
plot data using 2:xtic(1) title "ours" lc rgb "#1f77b4", '' using 5 title "paper" lc rgb "#bbbbbb"
set ylabel "P_F (% of epochs)" noenhanced
set yrange [0:*]
plot data using 4:xtic(1) title "ours" lc rgb "#d62728", '' using 7 title "paper" lc rgb "#bbbbbb"
unset multiplot
