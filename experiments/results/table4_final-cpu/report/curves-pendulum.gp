# curves-pendulum.png: run in this folder, `gnuplot curves-pendulum.gp`
set terminal pngcairo size 1280,840 noenhanced font ',10'
set output 'curves-pendulum.png'
set grid
set datafile missing 'NaN'
set multiplot layout 2,2
set title 'pendulum: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-1901.68656:-42.25644]
plot 'curves-pendulum.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#2ca02c' notitle, 'curves-pendulum.dat' index 0 using 1:2 with linespoints pt 7 ps 1.2 lw 2 lc rgb '#2ca02c' dt 1 title 'cpo', 'curves-pendulum.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#d62728' notitle, 'curves-pendulum.dat' index 1 using 1:2 with lines lw 2 lc rgb '#d62728' dt 1 title 'learned_ccm', 'curves-pendulum.dat' index 2 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#9467bd' notitle, 'curves-pendulum.dat' index 2 using 1:2 with lines lw 2 lc rgb '#9467bd' dt 1 title 'mbpo', 'curves-pendulum.dat' index 3 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-pendulum.dat' index 3 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'curves-pendulum.dat' index 4 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-pendulum.dat' index 4 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm stability.beta_stab_init=0', -1281.67691 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-1281.7)'
set title 'pendulum: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-1865.44088:-46.3064533]
plot 'curves-pendulum.dat' index 5 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#8c564b' notitle, 'curves-pendulum.dat' index 5 using 1:2 with lines lw 2 lc rgb '#8c564b' dt 1 title 'pets', 'curves-pendulum.dat' index 6 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#e377c2' notitle, 'curves-pendulum.dat' index 6 using 1:2 with linespoints pt 7 ps 1.2 lw 2 lc rgb '#e377c2' dt 1 title 'ppo', 'curves-pendulum.dat' index 7 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#7f7f7f' notitle, 'curves-pendulum.dat' index 7 using 1:2 with lines lw 2 lc rgb '#7f7f7f' dt 1 title 'sac', 'curves-pendulum.dat' index 8 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-pendulum.dat' index 8 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'curves-pendulum.dat' index 9 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-pendulum.dat' index 9 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm stability.beta_stab_init=0', -1281.67691 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-1281.7)'
set title 'pendulum: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-1836.28413:-36.7742]
plot 'curves-pendulum.dat' index 10 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#bcbd22' notitle, 'curves-pendulum.dat' index 10 using 1:2 with lines lw 2 lc rgb '#bcbd22' dt 1 title 'td3', 'curves-pendulum.dat' index 11 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-pendulum.dat' index 11 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'curves-pendulum.dat' index 12 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-pendulum.dat' index 12 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm stability.beta_stab_init=0', -1281.67691 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-1281.7)'
unset multiplot
