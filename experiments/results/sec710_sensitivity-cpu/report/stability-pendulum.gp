# stability-pendulum.png: run in this folder, `gnuplot stability-pendulum.gp`
set terminal pngcairo size 1280,2100 noenhanced font ',10'
set output 'stability-pendulum.png'
set grid
set datafile missing 'NaN'
set multiplot layout 5,2
set title 'pendulum: stability weight beta_stab'
set xlabel 'env steps'
set ylabel 'beta_stab'
set key below
unset logscale y
set ytics autofreq
set yrange [-0.00919258667:0.12409992]
plot 'stability-pendulum.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'stability-pendulum.dat' index 0 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm contraction.alpha=0.9', 'stability-pendulum.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#2ca02c' notitle, 'stability-pendulum.dat' index 1 using 1:2 with lines lw 2 lc rgb '#2ca02c' dt 1 title 'cdm contraction.alpha=0.93', 'stability-pendulum.dat' index 2 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#d62728' notitle, 'stability-pendulum.dat' index 2 using 1:2 with lines lw 2 lc rgb '#d62728' dt 1 title 'cdm contraction.alpha=0.97', 'stability-pendulum.dat' index 3 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#9467bd' notitle, 'stability-pendulum.dat' index 3 using 1:2 with lines lw 2 lc rgb '#9467bd' dt 1 title 'cdm contraction.alpha=0.98', 'stability-pendulum.dat' index 4 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-pendulum.dat' index 4 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm'
set title 'pendulum: contraction-energy ratio E_{t+1}/E_t (log scale)'
set xlabel 'env steps'
set ylabel 'energy ratio'
set key below
set logscale y
set ytics autofreq
set yrange [0.748814618:1.06538524]
set ytics (1)
plot 'stability-pendulum.dat' index 5 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'stability-pendulum.dat' index 5 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm contraction.alpha=0.9', 'stability-pendulum.dat' index 6 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#2ca02c' notitle, 'stability-pendulum.dat' index 6 using 1:2 with lines lw 2 lc rgb '#2ca02c' dt 1 title 'cdm contraction.alpha=0.93', 'stability-pendulum.dat' index 7 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#d62728' notitle, 'stability-pendulum.dat' index 7 using 1:2 with lines lw 2 lc rgb '#d62728' dt 1 title 'cdm contraction.alpha=0.97', 'stability-pendulum.dat' index 8 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#9467bd' notitle, 'stability-pendulum.dat' index 8 using 1:2 with lines lw 2 lc rgb '#9467bd' dt 1 title 'cdm contraction.alpha=0.98', 'stability-pendulum.dat' index 9 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-pendulum.dat' index 9 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 0.9025 with lines dt 2 lw 1.5 lc rgb '#222222' title 'alpha^2 = 0.9025'
set title 'pendulum: stability weight beta_stab'
set xlabel 'env steps'
set ylabel 'beta_stab'
set key below
unset logscale y
set ytics autofreq
set yrange [-0.00939288:0.12680388]
plot 'stability-pendulum.dat' index 10 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#8c564b' notitle, 'stability-pendulum.dat' index 10 using 1:2 with lines lw 2 lc rgb '#8c564b' dt 1 title 'cdm contraction.lambda_eig=0.0001', 'stability-pendulum.dat' index 11 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#e377c2' notitle, 'stability-pendulum.dat' index 11 using 1:2 with lines lw 2 lc rgb '#e377c2' dt 1 title 'cdm contraction.lambda_eig=0.0005', 'stability-pendulum.dat' index 12 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#7f7f7f' notitle, 'stability-pendulum.dat' index 12 using 1:2 with lines lw 2 lc rgb '#7f7f7f' dt 1 title 'cdm contraction.lambda_eig=0.005', 'stability-pendulum.dat' index 13 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#bcbd22' notitle, 'stability-pendulum.dat' index 13 using 1:2 with lines lw 2 lc rgb '#bcbd22' dt 1 title 'cdm contraction.lambda_eig=0.01', 'stability-pendulum.dat' index 14 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-pendulum.dat' index 14 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm'
set title 'pendulum: contraction-energy ratio E_{t+1}/E_t (log scale)'
set xlabel 'env steps'
set ylabel 'energy ratio'
set key below
set logscale y
set ytics autofreq
set yrange [0.633412566:1.2686206]
set ytics (1)
plot 'stability-pendulum.dat' index 15 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#8c564b' notitle, 'stability-pendulum.dat' index 15 using 1:2 with lines lw 2 lc rgb '#8c564b' dt 1 title 'cdm contraction.lambda_eig=0.0001', 'stability-pendulum.dat' index 16 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#e377c2' notitle, 'stability-pendulum.dat' index 16 using 1:2 with lines lw 2 lc rgb '#e377c2' dt 1 title 'cdm contraction.lambda_eig=0.0005', 'stability-pendulum.dat' index 17 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#7f7f7f' notitle, 'stability-pendulum.dat' index 17 using 1:2 with lines lw 2 lc rgb '#7f7f7f' dt 1 title 'cdm contraction.lambda_eig=0.005', 'stability-pendulum.dat' index 18 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#bcbd22' notitle, 'stability-pendulum.dat' index 18 using 1:2 with lines lw 2 lc rgb '#bcbd22' dt 1 title 'cdm contraction.lambda_eig=0.01', 'stability-pendulum.dat' index 19 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-pendulum.dat' index 19 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 0.9025 with lines dt 2 lw 1.5 lc rgb '#222222' title 'alpha^2 = 0.9025'
set title 'pendulum: stability weight beta_stab'
set xlabel 'env steps'
set ylabel 'beta_stab'
set key below
unset logscale y
set ytics autofreq
set yrange [-0.00912429333:0.12317796]
plot 'stability-pendulum.dat' index 20 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#17becf' notitle, 'stability-pendulum.dat' index 20 using 1:2 with lines lw 2 lc rgb '#17becf' dt 1 title 'sigma_fd_0.01', 'stability-pendulum.dat' index 21 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-pendulum.dat' index 21 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 2 title 'sigma_fd_0.001', 'stability-pendulum.dat' index 22 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'stability-pendulum.dat' index 22 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 2 title 'sigma_fd_0.005', 'stability-pendulum.dat' index 23 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#2ca02c' notitle, 'stability-pendulum.dat' index 23 using 1:2 with lines lw 2 lc rgb '#2ca02c' dt 2 title 'sigma_fd_0.02', 'stability-pendulum.dat' index 24 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-pendulum.dat' index 24 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm'
set title 'pendulum: contraction-energy ratio E_{t+1}/E_t (log scale)'
set xlabel 'env steps'
set ylabel 'energy ratio'
set key below
set logscale y
set ytics autofreq
set yrange [0.709615424:1.06968804]
set ytics (1)
plot 'stability-pendulum.dat' index 25 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#17becf' notitle, 'stability-pendulum.dat' index 25 using 1:2 with lines lw 2 lc rgb '#17becf' dt 1 title 'sigma_fd_0.01', 'stability-pendulum.dat' index 26 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-pendulum.dat' index 26 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 2 title 'sigma_fd_0.001', 'stability-pendulum.dat' index 27 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'stability-pendulum.dat' index 27 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 2 title 'sigma_fd_0.005', 'stability-pendulum.dat' index 28 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#2ca02c' notitle, 'stability-pendulum.dat' index 28 using 1:2 with lines lw 2 lc rgb '#2ca02c' dt 2 title 'sigma_fd_0.02', 'stability-pendulum.dat' index 29 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-pendulum.dat' index 29 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 0.9025 with lines dt 2 lw 1.5 lc rgb '#222222' title 'alpha^2 = 0.9025'
set title 'pendulum: stability weight beta_stab'
set xlabel 'env steps'
set ylabel 'beta_stab'
set key below
unset logscale y
set ytics autofreq
set yrange [-0.0185779733:0.25080264]
plot 'stability-pendulum.dat' index 30 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#d62728' notitle, 'stability-pendulum.dat' index 30 using 1:2 with lines lw 2 lc rgb '#d62728' dt 2 title 'sigma_fd_0.05', 'stability-pendulum.dat' index 31 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#9467bd' notitle, 'stability-pendulum.dat' index 31 using 1:2 with lines lw 2 lc rgb '#9467bd' dt 2 title 'cdm stability.beta_stab_init=0.01', 'stability-pendulum.dat' index 32 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#8c564b' notitle, 'stability-pendulum.dat' index 32 using 1:2 with lines lw 2 lc rgb '#8c564b' dt 2 title 'cdm stability.beta_stab_init=0.05', 'stability-pendulum.dat' index 33 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#e377c2' notitle, 'stability-pendulum.dat' index 33 using 1:2 with lines lw 2 lc rgb '#e377c2' dt 2 title 'cdm stability.beta_stab_init=0.2', 'stability-pendulum.dat' index 34 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-pendulum.dat' index 34 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm'
set title 'pendulum: contraction-energy ratio E_{t+1}/E_t (log scale)'
set xlabel 'env steps'
set ylabel 'energy ratio'
set key below
set logscale y
set ytics autofreq
set yrange [0.746917085:1.06574162]
set ytics (1)
plot 'stability-pendulum.dat' index 35 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#d62728' notitle, 'stability-pendulum.dat' index 35 using 1:2 with lines lw 2 lc rgb '#d62728' dt 2 title 'sigma_fd_0.05', 'stability-pendulum.dat' index 36 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#9467bd' notitle, 'stability-pendulum.dat' index 36 using 1:2 with lines lw 2 lc rgb '#9467bd' dt 2 title 'cdm stability.beta_stab_init=0.01', 'stability-pendulum.dat' index 37 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#8c564b' notitle, 'stability-pendulum.dat' index 37 using 1:2 with lines lw 2 lc rgb '#8c564b' dt 2 title 'cdm stability.beta_stab_init=0.05', 'stability-pendulum.dat' index 38 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#e377c2' notitle, 'stability-pendulum.dat' index 38 using 1:2 with lines lw 2 lc rgb '#e377c2' dt 2 title 'cdm stability.beta_stab_init=0.2', 'stability-pendulum.dat' index 39 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-pendulum.dat' index 39 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 0.9025 with lines dt 2 lw 1.5 lc rgb '#222222' title 'alpha^2 = 0.9025'
set title 'pendulum: stability weight beta_stab'
set xlabel 'env steps'
set ylabel 'beta_stab'
set key below
unset logscale y
set ytics autofreq
set yrange [-0.0467676533:0.63136332]
plot 'stability-pendulum.dat' index 40 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#7f7f7f' notitle, 'stability-pendulum.dat' index 40 using 1:2 with lines lw 2 lc rgb '#7f7f7f' dt 2 title 'cdm stability.beta_stab_init=0.5', 'stability-pendulum.dat' index 41 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-pendulum.dat' index 41 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm'
set title 'pendulum: contraction-energy ratio E_{t+1}/E_t (log scale)'
set xlabel 'env steps'
set ylabel 'energy ratio'
set key below
set logscale y
set ytics autofreq
set yrange [0.740759985:1.06588832]
set ytics (1)
plot 'stability-pendulum.dat' index 42 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#7f7f7f' notitle, 'stability-pendulum.dat' index 42 using 1:2 with lines lw 2 lc rgb '#7f7f7f' dt 2 title 'cdm stability.beta_stab_init=0.5', 'stability-pendulum.dat' index 43 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-pendulum.dat' index 43 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 0.9025 with lines dt 2 lw 1.5 lc rgb '#222222' title 'alpha^2 = 0.9025'
unset multiplot
