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
plot 'profiles.dat' index 0 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'profiles.dat' index 1 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm contraction.alpha=0.9', 'profiles.dat' index 2 using 1:2 with lines lw 2 lc rgb '#2ca02c' dt 1 title 'cdm contraction.alpha=0.93', 'profiles.dat' index 3 using 1:2 with lines lw 2 lc rgb '#d62728' dt 1 title 'cdm contraction.alpha=0.97', 'profiles.dat' index 4 using 1:2 with lines lw 2 lc rgb '#9467bd' dt 1 title 'cdm contraction.alpha=0.98', 'profiles.dat' index 5 using 1:2 with lines lw 2 lc rgb '#8c564b' dt 1 title 'cdm contraction.lambda_eig=0.0001', 'profiles.dat' index 6 using 1:2 with lines lw 2 lc rgb '#e377c2' dt 1 title 'cdm contraction.lambda_eig=0.0005', 'profiles.dat' index 7 using 1:2 with lines lw 2 lc rgb '#7f7f7f' dt 1 title 'cdm contraction.lambda_eig=0.005', 'profiles.dat' index 8 using 1:2 with lines lw 2 lc rgb '#bcbd22' dt 1 title 'cdm contraction.lambda_eig=0.01', 'profiles.dat' index 9 using 1:2 with lines lw 2 lc rgb '#17becf' dt 1 title 'cdm displacement.method=finite_difference', 'profiles.dat' index 10 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 2 title 'cdm displacement.sigma=0.001 displacement.method=finite_difference', 'profiles.dat' index 11 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 2 title 'cdm displacement.sigma=0.005 displacement.method=finite_difference', 'profiles.dat' index 12 using 1:2 with lines lw 2 lc rgb '#2ca02c' dt 2 title 'cdm displacement.sigma=0.02 displacement.method=finite_difference', 'profiles.dat' index 13 using 1:2 with lines lw 2 lc rgb '#d62728' dt 2 title 'cdm displacement.sigma=0.05 displacement.method=finite_difference', 'profiles.dat' index 14 using 1:2 with lines lw 2 lc rgb '#9467bd' dt 2 title 'cdm stability.beta_stab_init=0.01', 'profiles.dat' index 15 using 1:2 with lines lw 2 lc rgb '#8c564b' dt 2 title 'cdm stability.beta_stab_init=0.05', 'profiles.dat' index 16 using 1:2 with lines lw 2 lc rgb '#e377c2' dt 2 title 'cdm stability.beta_stab_init=0.2', 'profiles.dat' index 17 using 1:2 with lines lw 2 lc rgb '#7f7f7f' dt 2 title 'cdm stability.beta_stab_init=0.5'
