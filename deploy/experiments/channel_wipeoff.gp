# channel_wipeoff.sh's figure: rms full-cycle phase error and s_θ against C/N0, Costas vs wiped,
# GPS L1 C/A and SBAS L1, with the thermal-noise PLL formulas (thermal_noise.hpp).
set terminal pngcairo size 1200,800 font ",10"
set output out
set multiplot layout 2,2
set grid
set key top right
set xlabel "C/N0 (dB-Hz)"
set ylabel "rms phase error, full cycle (deg)"
set logscale y
set title "GPS L1 C/A: T_a 10 ms both (Costas / wiped atan2)"
plot data u (strcol(1) eq "G1C" ? $2 : 1/0):4 w lp pt 7 lc rgb "#c0392b" t "Costas", \
     data u (strcol(1) eq "G1C" ? $2 : 1/0):5 w lp pt 5 lc rgb "#2471a3" t "wiped", \
     data u (strcol(1) eq "G1C" ? $2 : 1/0):10 w l dt 2 lc rgb "#c0392b" t "theory, Costas", \
     data u (strcol(1) eq "G1C" ? $2 : 1/0):11 w l dt 2 lc rgb "#2471a3" t "theory, atan2"
set title "SBAS L1: Costas T_a 2 ms (one symbol) / wiped 10 ms across symbol edges"
plot data u (strcol(1) eq "S1C" ? $2 : 1/0):4 w lp pt 7 lc rgb "#c0392b" t "Costas", \
     data u (strcol(1) eq "S1C" ? $2 : 1/0):5 w lp pt 5 lc rgb "#2471a3" t "wiped", \
     data u (strcol(1) eq "S1C" ? $2 : 1/0):10 w l dt 2 lc rgb "#c0392b" t "theory, Costas", \
     data u (strcol(1) eq "S1C" ? $2 : 1/0):11 w l dt 2 lc rgb "#2471a3" t "theory, atan2"
unset logscale y
set ylabel "mean s_θ (N_L = 10 intervals)  /  time on the wrong half cycle"
set yrange [0:1.05]
set key bottom right
set title "GPS L1 C/A"
plot data u (strcol(1) eq "G1C" ? $2 : 1/0):8 w lp pt 7 lc rgb "#c0392b" t "s_θ Costas", \
     data u (strcol(1) eq "G1C" ? $2 : 1/0):9 w lp pt 5 lc rgb "#2471a3" t "s_θ wiped", \
     data u (strcol(1) eq "G1C" ? $2 : 1/0):6 w lp pt 6 dt 3 lc rgb "#c0392b" t "wrong half, Costas", \
     data u (strcol(1) eq "G1C" ? $2 : 1/0):7 w lp pt 4 dt 3 lc rgb "#2471a3" t "wrong half, wiped"
set title "SBAS L1"
plot data u (strcol(1) eq "S1C" ? $2 : 1/0):8 w lp pt 7 lc rgb "#c0392b" t "s_θ Costas", \
     data u (strcol(1) eq "S1C" ? $2 : 1/0):9 w lp pt 5 lc rgb "#2471a3" t "s_θ wiped", \
     data u (strcol(1) eq "S1C" ? $2 : 1/0):6 w lp pt 6 dt 3 lc rgb "#c0392b" t "wrong half, Costas", \
     data u (strcol(1) eq "S1C" ? $2 : 1/0):7 w lp pt 4 dt 3 lc rgb "#2471a3" t "wrong half, wiped"
unset multiplot
