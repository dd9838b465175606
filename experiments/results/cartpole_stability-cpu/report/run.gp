cd '/work/main/experiments/results/cartpole_stability-cpu/report'
set terminal pngcairo size 1280,1680 noenhanced font ',10'
set output '/work/main/experiments/results/cartpole_stability-cpu/report/run.png'
set grid
set datafile missing 'NaN'
set multiplot layout 4,2
set title 'evaluation return (mean ± std over episodes)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set yrange [11.864:213.936]
plot 'run.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'run.dat' index 0 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'eval_return', 'run.dat' index 1 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'train_return'
set title 'dynamics_loss'
set xlabel 'env steps'
set ylabel 'dynamics_loss'
set key below
unset logscale y
set yrange [-0.00229082:0.21798332]
plot 'run.dat' index 2 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'dynamics_loss'
set title 'metric_loss'
set xlabel 'env steps'
set ylabel 'metric_loss'
set key below
unset logscale y
set yrange [-0.015826148:1.06620805]
plot 'run.dat' index 3 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'metric_loss'
set title 'policy_loss'
set xlabel 'env steps'
set ylabel 'policy_loss'
set key below
unset logscale y
set yrange [-118.28774:7.74248352]
plot 'run.dat' index 4 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'policy_loss'
set title 'q_loss'
set xlabel 'env steps'
set ylabel 'q_loss'
set key below
unset logscale y
set yrange [-0.1404948:6.5748148]
plot 'run.dat' index 5 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'q_loss'
set title 'stability_loss'
set xlabel 'env steps'
set ylabel 'stability_loss'
set key below
unset logscale y
set yrange [-0.006700036:0.308926336]
plot 'run.dat' index 6 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'stability_loss'
set title 'beta_stab'
set xlabel 'env steps'
set ylabel 'beta_stab'
set key below
unset logscale y
set yrange [-0.02756336:0.37210536]
plot 'run.dat' index 7 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'beta_stab'
set title 'energy_ratio'
set xlabel 'env steps'
set ylabel 'energy_ratio'
set key below
unset logscale y
set yrange [0.31656096:0.99224704]
plot 'run.dat' index 8 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'energy_ratio'
unset multiplot
