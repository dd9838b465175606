# curves-reacher.png: run in this folder, `gnuplot curves-reacher.gp`
set terminal pngcairo size 1280,840 noenhanced font ',10'
set output 'curves-reacher.png'
set grid
set datafile missing 'NaN'
set multiplot layout 2,2
set title 'reacher: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-45.7573846:-3.37267312]
plot 'curves-reacher.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#2ca02c' notitle, 'curves-reacher.dat' index 0 using 1:2 with linespoints pt 7 ps 1.2 lw 2 lc rgb '#2ca02c' dt 1 title 'cpo', 'curves-reacher.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#d62728' notitle, 'curves-reacher.dat' index 1 using 1:2 with lines lw 2 lc rgb '#d62728' dt 1 title 'learned_ccm', 'curves-reacher.dat' index 2 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#9467bd' notitle, 'curves-reacher.dat' index 2 using 1:2 with lines lw 2 lc rgb '#9467bd' dt 1 title 'mbpo', 'curves-reacher.dat' index 3 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-reacher.dat' index 3 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'curves-reacher.dat' index 4 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-reacher.dat' index 4 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm stability.beta_stab_init=0', -42.834301 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-42.83)'
set title 'reacher: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-45.965751:-0.55972672]
plot 'curves-reacher.dat' index 5 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#8c564b' notitle, 'curves-reacher.dat' index 5 using 1:2 with linespoints pt 7 ps 1.2 lw 2 lc rgb '#8c564b' dt 1 title 'pets', 'curves-reacher.dat' index 6 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#e377c2' notitle, 'curves-reacher.dat' index 6 using 1:2 with linespoints pt 7 ps 1.2 lw 2 lc rgb '#e377c2' dt 1 title 'ppo', 'curves-reacher.dat' index 7 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#7f7f7f' notitle, 'curves-reacher.dat' index 7 using 1:2 with lines lw 2 lc rgb '#7f7f7f' dt 1 title 'sac', 'curves-reacher.dat' index 8 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-reacher.dat' index 8 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'curves-reacher.dat' index 9 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-reacher.dat' index 9 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm stability.beta_stab_init=0', -42.834301 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-42.83)'
set title 'reacher: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-67.1880035:-1.78521987]
plot 'curves-reacher.dat' index 10 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#bcbd22' notitle, 'curves-reacher.dat' index 10 using 1:2 with lines lw 2 lc rgb '#bcbd22' dt 1 title 'td3', 'curves-reacher.dat' index 11 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-reacher.dat' index 11 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'curves-reacher.dat' index 12 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-reacher.dat' index 12 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm stability.beta_stab_init=0', -42.834301 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-42.83)'
unset multiplot
