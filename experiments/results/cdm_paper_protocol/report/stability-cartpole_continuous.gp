# stability-cartpole_continuous.png: run in this folder, `gnuplot stability-cartpole_continuous.gp`
set terminal pngcairo size 1280,420 noenhanced font ',10'
set output 'stability-cartpole_continuous.png'
set grid
set datafile missing 'NaN'
set multiplot layout 1,2
set title 'cartpole_continuous: stability weight beta_stab'
set xlabel 'env steps'
set ylabel 'beta_stab'
set key below
unset logscale y
set ytics autofreq
set yrange [-0.059587984:0.804437784]
plot 'stability-cartpole_continuous.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-cartpole_continuous.dat' index 0 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'stability-cartpole_continuous.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'stability-cartpole_continuous.dat' index 1 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm stability.beta_stab_init=0'
set title 'cartpole_continuous: contraction-energy ratio E_{t+1}/E_t (log scale)'
set xlabel 'env steps'
set ylabel 'energy ratio'
set key below
set logscale y
set ytics autofreq
set yrange [0.218629743:1.7139025]
set ytics (0.3, 0.5, 1)
plot 'stability-cartpole_continuous.dat' index 2 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-cartpole_continuous.dat' index 2 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'stability-cartpole_continuous.dat' index 3 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'stability-cartpole_continuous.dat' index 3 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm stability.beta_stab_init=0', 0.9025 with lines dt 2 lw 1.5 lc rgb '#222222' title 'alpha^2 = 0.9025'
unset multiplot
