# profiles.png: run in this folder, `gnuplot profiles.gp`
set terminal pngcairo size 640,420 noenhanced font ',10'
set output 'profiles.png'
set grid
set datafile missing 'NaN'
set title 'performance profiles (fraction of runs with normalised score > tau)'
set xlabel 'tau'
set ylabel 'fraction of runs'
set key below
unset logscale y
set ytics autofreq
set yrange [-0.08:1.08]
plot 'profiles.dat' index 0 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'profiles.dat' index 1 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'learned_ccm', 'profiles.dat' index 2 using 1:2 with lines lw 2 lc rgb '#2ca02c' dt 1 title 'sac'
