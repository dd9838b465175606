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
set yrange [-1870.61243:-41.69224]
plot 'curves-pendulum.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#9467bd' notitle, 'curves-pendulum.dat' index 0 using 1:2 with lines lw 2 lc rgb '#9467bd' dt 1 title 'mbpo', 'curves-pendulum.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-pendulum.dat' index 1 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'curves-pendulum.dat' index 2 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-pendulum.dat' index 2 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm model.noise=0.05', 'curves-pendulum.dat' index 3 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#2ca02c' notitle, 'curves-pendulum.dat' index 3 using 1:2 with lines lw 2 lc rgb '#2ca02c' dt 1 title 'cdm model.noise=0.1', 'curves-pendulum.dat' index 4 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#d62728' notitle, 'curves-pendulum.dat' index 4 using 1:2 with lines lw 2 lc rgb '#d62728' dt 1 title 'cdm model.noise=0.2', -1281.67691 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-1281.7)'
set title 'pendulum: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-1870.45984:-43.75216]
plot 'curves-pendulum.dat' index 5 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#8c564b' notitle, 'curves-pendulum.dat' index 5 using 1:2 with lines lw 2 lc rgb '#8c564b' dt 1 title 'mbpo model.noise=0.05', 'curves-pendulum.dat' index 6 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-pendulum.dat' index 6 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'curves-pendulum.dat' index 7 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-pendulum.dat' index 7 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm model.noise=0.05', 'curves-pendulum.dat' index 8 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#2ca02c' notitle, 'curves-pendulum.dat' index 8 using 1:2 with lines lw 2 lc rgb '#2ca02c' dt 1 title 'cdm model.noise=0.1', 'curves-pendulum.dat' index 9 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#d62728' notitle, 'curves-pendulum.dat' index 9 using 1:2 with lines lw 2 lc rgb '#d62728' dt 1 title 'cdm model.noise=0.2', -1281.67691 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-1281.7)'
set title 'pendulum: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-1870.41187:-44.3998]
plot 'curves-pendulum.dat' index 10 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#e377c2' notitle, 'curves-pendulum.dat' index 10 using 1:2 with lines lw 2 lc rgb '#e377c2' dt 1 title 'mbpo model.noise=0.1', 'curves-pendulum.dat' index 11 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-pendulum.dat' index 11 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'curves-pendulum.dat' index 12 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-pendulum.dat' index 12 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm model.noise=0.05', 'curves-pendulum.dat' index 13 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#2ca02c' notitle, 'curves-pendulum.dat' index 13 using 1:2 with lines lw 2 lc rgb '#2ca02c' dt 1 title 'cdm model.noise=0.1', 'curves-pendulum.dat' index 14 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#d62728' notitle, 'curves-pendulum.dat' index 14 using 1:2 with lines lw 2 lc rgb '#d62728' dt 1 title 'cdm model.noise=0.2', -1281.67691 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-1281.7)'
set title 'pendulum: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-1870.41187:-44.3998]
plot 'curves-pendulum.dat' index 15 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#7f7f7f' notitle, 'curves-pendulum.dat' index 15 using 1:2 with lines lw 2 lc rgb '#7f7f7f' dt 1 title 'mbpo model.noise=0.2', 'curves-pendulum.dat' index 16 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-pendulum.dat' index 16 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'curves-pendulum.dat' index 17 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-pendulum.dat' index 17 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm model.noise=0.05', 'curves-pendulum.dat' index 18 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#2ca02c' notitle, 'curves-pendulum.dat' index 18 using 1:2 with lines lw 2 lc rgb '#2ca02c' dt 1 title 'cdm model.noise=0.1', 'curves-pendulum.dat' index 19 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#d62728' notitle, 'curves-pendulum.dat' index 19 using 1:2 with lines lw 2 lc rgb '#d62728' dt 1 title 'cdm model.noise=0.2', -1281.67691 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-1281.7)'
unset multiplot
