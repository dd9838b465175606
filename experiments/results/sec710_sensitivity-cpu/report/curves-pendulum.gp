# curves-pendulum.png: run in this folder, `gnuplot curves-pendulum.gp`
set terminal pngcairo size 1280,1260 noenhanced font ',10'
set output 'curves-pendulum.png'
set grid
set datafile missing 'NaN'
set multiplot layout 3,2
set title 'pendulum: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-1842.65131:-46.22736]
plot 'curves-pendulum.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-pendulum.dat' index 0 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm contraction.alpha=0.9', 'curves-pendulum.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#2ca02c' notitle, 'curves-pendulum.dat' index 1 using 1:2 with lines lw 2 lc rgb '#2ca02c' dt 1 title 'cdm contraction.alpha=0.93', 'curves-pendulum.dat' index 2 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#d62728' notitle, 'curves-pendulum.dat' index 2 using 1:2 with lines lw 2 lc rgb '#d62728' dt 1 title 'cdm contraction.alpha=0.97', 'curves-pendulum.dat' index 3 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#9467bd' notitle, 'curves-pendulum.dat' index 3 using 1:2 with lines lw 2 lc rgb '#9467bd' dt 1 title 'cdm contraction.alpha=0.98', 'curves-pendulum.dat' index 4 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-pendulum.dat' index 4 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', -1281.67691 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-1281.7)'
set title 'pendulum: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-1842.28141:-46.00092]
plot 'curves-pendulum.dat' index 5 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#8c564b' notitle, 'curves-pendulum.dat' index 5 using 1:2 with lines lw 2 lc rgb '#8c564b' dt 1 title 'cdm contraction.lambda_eig=0.0001', 'curves-pendulum.dat' index 6 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#e377c2' notitle, 'curves-pendulum.dat' index 6 using 1:2 with lines lw 2 lc rgb '#e377c2' dt 1 title 'cdm contraction.lambda_eig=0.0005', 'curves-pendulum.dat' index 7 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#7f7f7f' notitle, 'curves-pendulum.dat' index 7 using 1:2 with lines lw 2 lc rgb '#7f7f7f' dt 1 title 'cdm contraction.lambda_eig=0.005', 'curves-pendulum.dat' index 8 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#bcbd22' notitle, 'curves-pendulum.dat' index 8 using 1:2 with lines lw 2 lc rgb '#bcbd22' dt 1 title 'cdm contraction.lambda_eig=0.01', 'curves-pendulum.dat' index 9 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-pendulum.dat' index 9 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', -1281.67691 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-1281.7)'
set title 'pendulum: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-1842.90307:-46.2602667]
plot 'curves-pendulum.dat' index 10 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#17becf' notitle, 'curves-pendulum.dat' index 10 using 1:2 with lines lw 2 lc rgb '#17becf' dt 1 title 'sigma_fd_0.01', 'curves-pendulum.dat' index 11 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-pendulum.dat' index 11 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 2 title 'sigma_fd_0.001', 'curves-pendulum.dat' index 12 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-pendulum.dat' index 12 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 2 title 'sigma_fd_0.005', 'curves-pendulum.dat' index 13 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#2ca02c' notitle, 'curves-pendulum.dat' index 13 using 1:2 with lines lw 2 lc rgb '#2ca02c' dt 2 title 'sigma_fd_0.02', 'curves-pendulum.dat' index 14 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-pendulum.dat' index 14 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', -1281.67691 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-1281.7)'
set title 'pendulum: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-1842.33128:-45.32772]
plot 'curves-pendulum.dat' index 15 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#d62728' notitle, 'curves-pendulum.dat' index 15 using 1:2 with lines lw 2 lc rgb '#d62728' dt 2 title 'sigma_fd_0.05', 'curves-pendulum.dat' index 16 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#9467bd' notitle, 'curves-pendulum.dat' index 16 using 1:2 with lines lw 2 lc rgb '#9467bd' dt 2 title 'cdm stability.beta_stab_init=0.01', 'curves-pendulum.dat' index 17 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#8c564b' notitle, 'curves-pendulum.dat' index 17 using 1:2 with lines lw 2 lc rgb '#8c564b' dt 2 title 'cdm stability.beta_stab_init=0.05', 'curves-pendulum.dat' index 18 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#e377c2' notitle, 'curves-pendulum.dat' index 18 using 1:2 with lines lw 2 lc rgb '#e377c2' dt 2 title 'cdm stability.beta_stab_init=0.2', 'curves-pendulum.dat' index 19 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-pendulum.dat' index 19 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', -1281.67691 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-1281.7)'
set title 'pendulum: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-1842.24547:-46.4862]
plot 'curves-pendulum.dat' index 20 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#7f7f7f' notitle, 'curves-pendulum.dat' index 20 using 1:2 with lines lw 2 lc rgb '#7f7f7f' dt 2 title 'cdm stability.beta_stab_init=0.5', 'curves-pendulum.dat' index 21 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-pendulum.dat' index 21 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', -1281.67691 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-1281.7)'
unset multiplot
