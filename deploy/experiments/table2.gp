# deploy/experiments/table2.gp: the Table-2 protocol, availability (P_V) against P_F: our ladder's
# rungs (numbered, joined in ladder order), the chosen rung, each rnx2rtkp mode, the reference's P_F
# (dashed) and the paper's Table 2 / Table 1 points.
# gnuplot -e "data='table2.dat'; out='table2.png'; ttl='TITLE'; refpf=0.5" table2.gp
set terminal pngcairo size 1000,650 font ",10"
set output out
set title ttl noenhanced
set xlabel "P_F, wrong fixes (% of epochs)" noenhanced
set ylabel "availability P_V (% of epochs)" noenhanced
set grid
set key outside right top noenhanced
set xrange [0:*]
set yrange [0:100]
set arrow 1 from refpf, graph 0 to refpf, graph 1 nohead dt 2 lc rgb "#2ca02c"
plot data index 0 using 2:3 with linespoints pt 7 ps 1.2 lc rgb "#1f77b4" title "ours, ladder rungs", \
     '' index 0 using 2:3:(sprintf("%d", $1)) with labels offset 1.2,0.6 notitle, \
     '' index 3 using 2:3 with points pt 6 ps 3 lw 2 lc rgb "#1f77b4" title "ours, chosen rung", \
     '' index 1 using 2:3 with points pt 5 ps 1.5 lc rgb "#2ca02c" title "rnx2rtkp modes", \
     '' index 1 using 2:3:1 with labels offset 0,-1.2 tc rgb "#2ca02c" notitle, \
     '' index 2 using 2:3 with points pt 9 ps 1.5 lc rgb "#888888" title "the paper", \
     '' index 2 using 2:3:1 with labels offset 0,1.2 tc rgb "#888888" notitle
