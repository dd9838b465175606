# curves-cartpole_continuous.png: run in this folder, `gnuplot curves-cartpole_continuous.gp`
set terminal pngcairo size 1280,840 noenhanced font ',10'
set output 'curves-cartpole_continuous.png'
set grid
set datafile missing 'NaN'
set multiplot layout 2,2
set title 'cartpole_continuous: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [20.288:213.312]
plot 'curves-cartpole_continuous.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#2ca02c' notitle, 'curves-cartpole_continuous.dat' index 0 using 1:2 with linespoints pt 7 ps 1.2 lw 2 lc rgb '#2ca02c' dt 1 title 'cpo', 'curves-cartpole_continuous.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#d62728' notitle, 'curves-cartpole_continuous.dat' index 1 using 1:2 with lines lw 2 lc rgb '#d62728' dt 1 title 'learned_ccm', 'curves-cartpole_continuous.dat' index 2 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#9467bd' notitle, 'curves-cartpole_continuous.dat' index 2 using 1:2 with lines lw 2 lc rgb '#9467bd' dt 1 title 'mbpo', 'curves-cartpole_continuous.dat' index 3 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-cartpole_continuous.dat' index 3 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'curves-cartpole_continuous.dat' index 4 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-cartpole_continuous.dat' index 4 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm stability.beta_stab_init=0', 33.6 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (33.6)'
set title 'cartpole_continuous: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [20.288:213.312]
plot 'curves-cartpole_continuous.dat' index 5 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#8c564b' notitle, 'curves-cartpole_continuous.dat' index 5 using 1:2 with linespoints pt 7 ps 1.2 lw 2 lc rgb '#8c564b' dt 1 title 'pets', 'curves-cartpole_continuous.dat' index 6 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#e377c2' notitle, 'curves-cartpole_continuous.dat' index 6 using 1:2 with linespoints pt 7 ps 1.2 lw 2 lc rgb '#e377c2' dt 1 title 'ppo', 'curves-cartpole_continuous.dat' index 7 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#7f7f7f' notitle, 'curves-cartpole_continuous.dat' index 7 using 1:2 with lines lw 2 lc rgb '#7f7f7f' dt 1 title 'sac', 'curves-cartpole_continuous.dat' index 8 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-cartpole_continuous.dat' index 8 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'curves-cartpole_continuous.dat' index 9 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-cartpole_continuous.dat' index 9 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm stability.beta_stab_init=0', 33.6 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (33.6)'
set title 'cartpole_continuous: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-5.9559964:215.256]
plot 'curves-cartpole_continuous.dat' index 10 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#bcbd22' notitle, 'curves-cartpole_continuous.dat' index 10 using 1:2 with lines lw 2 lc rgb '#bcbd22' dt 1 title 'td3', 'curves-cartpole_continuous.dat' index 11 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-cartpole_continuous.dat' index 11 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'curves-cartpole_continuous.dat' index 12 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-cartpole_continuous.dat' index 12 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm stability.beta_stab_init=0', 33.6 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (33.6)'
unset multiplot
