# deploy/experiments/sbas_symbol_accuracy.gp: left, the symbol error rate of the SBAS symbols a
# station published as demodulated, per GEO at its simulated C/N0, beside coherent BPSK on one
# 2 ms symbol (SER = erfc(sqrt(C/N0 * 2 ms)) / 2); GEOs with no wrong symbol are drawn at
# 1/(symbols compared) as upper bounds (open triangles). Right, the latency from a symbol's last
# sample to its publication, per batch for its first and last symbol, as distributions.
# gnuplot -e "data='ser.dat'; lat='latency.dat'; out='x.png'" sbas_symbol_accuracy.gp
set terminal pngcairo size 1200,500 font ",10"
set output out
set multiplot layout 1,2
set title "SBAS symbols published as demodulated vs transmitted" noenhanced
set xlabel "simulated C/N0 (dB-Hz)"
set ylabel "symbol error rate"
set logscale y
set format y "10^{%L}"
set grid
set key bottom left
set samples 200
ser(x) = 0.5 * erfc(sqrt(10**(x / 10.0) * 0.002))
stats data using 1 nooutput
set xrange [STATS_min - 1:STATS_max + 1]
set yrange [1e-7:0.2]
plot ser(x) with lines lw 2 title "coherent BPSK, T_s = 2 ms", \
     data using 1:($4 > 0 ? $2 : 1/0) with points pt 7 ps 1.5 title "measured", \
     data using 1:($4 > 0 && $6 < $2 ? $6 : 1/0) with points pt 6 ps 1.8 title "measured, half-cycle slips (inverted runs) left out", \
     data using 1:($4 == 0 ? 1.0 / $5 : 1/0) with points pt 10 ps 1.5 title "none wrong (< 1/n)"
unset logscale y
set format y "%g"
set title "latency from a symbol's last sample to its publication (paced source)" noenhanced
set xlabel "latency (ms)"
set ylabel "fraction of batches at or below"
set key bottom right
set autoscale
stats lat using 1 nooutput
n = STATS_records
set xrange [0:*]
set yrange [0:1]
plot lat using 1:(1.0 / n) smooth cumulative with lines lw 2 title "first symbol of a batch (oldest)", \
     lat using 2:(1.0 / n) smooth cumulative with lines lw 2 title "last symbol of a batch"
unset multiplot
