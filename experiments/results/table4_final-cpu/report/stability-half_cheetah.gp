# stability-half_cheetah.png: run in this folder, `gnuplot stability-half_cheetah.gp`
set terminal pngcairo size 1280,420 noenhanced font ',10'
set output 'stability-half_cheetah.png'
set grid
set datafile missing 'NaN'
set multiplot layout 1,2
set title 'half_cheetah: stability weight beta_stab'
set xlabel 'env steps'
set ylabel 'beta_stab'
set key below
unset logscale y
set ytics autofreq
set yrange [-0.00928312:0.12532212]
plot 'stability-half_cheetah.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-half_cheetah.dat' index 0 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'stability-half_cheetah.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'stability-half_cheetah.dat' index 1 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm stability.beta_stab_init=0'
set title 'half_cheetah: contraction-energy ratio E_{t+1}/E_t (log scale)'
set xlabel 'env steps'
set ylabel 'energy ratio'
set key below
set logscale y
set ytics autofreq
set yrange [0.696967743:16.0600596]
set ytics (1, 2, 3, 5, 10)
plot 'stability-half_cheetah.dat' index 2 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-half_cheetah.dat' index 2 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'stability-half_cheetah.dat' index 3 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'stability-half_cheetah.dat' index 3 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm stability.beta_stab_init=0', 0.9025 with lines dt 2 lw 1.5 lc rgb '#222222' title 'alpha^2 = 0.9025'
unset multiplot
