# stability-pendulum.png: run in this folder, `gnuplot stability-pendulum.gp`
set terminal pngcairo size 1280,420 noenhanced font ',10'
set output 'stability-pendulum.png'
set grid
set datafile missing 'NaN'
set multiplot layout 1,2
set title 'pendulum: stability weight beta_stab'
set xlabel 'env steps'
set ylabel 'beta_stab'
set key below
unset logscale y
set ytics autofreq
set yrange [-0.03681304:0.49697604]
plot 'stability-pendulum.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-pendulum.dat' index 0 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm'
set title 'pendulum: contraction-energy ratio E_{t+1}/E_t (log scale)'
set xlabel 'env steps'
set ylabel 'energy ratio'
set key below
set logscale y
set ytics autofreq
set yrange [0.497636078:1.100701]
set ytics (0.5, 1)
plot 'stability-pendulum.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-pendulum.dat' index 1 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 0.9025 with lines dt 2 lw 1.5 lc rgb '#222222' title 'alpha^2 = 0.9025'
unset multiplot
