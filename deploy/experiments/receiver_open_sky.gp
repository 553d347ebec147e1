# receiver_open_sky.sh: measured code and carrier-phase errors (points) per signal and C/N0 band
# beside the thermal-noise formulas with the receiver's loop parameters (lines).
# gnuplot -e "data='bands.dat'; out='receiver_open_sky.png'" receiver_open_sky.gp
# bands.dat: one block per signal (E1X, G1C, G2X, S1C), columns C/N0, code σ, code theory,
# phase σ mm, phase theory mm, samples.
set terminal pngcairo size 1200,500 font ",10"
set output out
set multiplot layout 1,2
set grid
set key top right
set xlabel "C/N0 (simulated, dB-Hz)"
names = "E1X G1C G2X S1C"
set ylabel "pseudorange error σ (m)"
set title "code: measured (points), thermal-noise formula (lines)"
plot for [i=0:3] data index i using 1:2 with points pt 7 ps 1.2 lc i+1 title word(names, i+1), \
     for [i=0:3] data index i using 1:3 with lines lw 2 dt 2 lc i+1 notitle
set ylabel "carrier-phase error σ (mm)"
set title "carrier phase: measured (points), thermal-noise formula (lines)"
plot for [i=0:3] data index i using 1:4 with points pt 7 ps 1.2 lc i+1 title word(names, i+1), \
     for [i=0:3] data index i using 1:5 with lines lw 2 dt 2 lc i+1 notitle
unset multiplot
