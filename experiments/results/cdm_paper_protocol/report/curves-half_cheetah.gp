# curves-half_cheetah.png: run in this folder, `gnuplot curves-half_cheetah.gp`
set terminal pngcairo size 640,420 noenhanced font ',10'
set output 'curves-half_cheetah.png'
set grid
set datafile missing 'NaN'
set title 'half_cheetah: evaluation return (mean over seeds, 95 % CI band)'
set xlabel 'env steps'
set ylabel 'return'
set key below
unset logscale y
set ytics autofreq
set yrange [-356.07722:564.426409]
plot 'curves-half_cheetah.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'curves-half_cheetah.dat' index 0 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 'curves-half_cheetah.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#ff7f0e' notitle, 'curves-half_cheetah.dat' index 1 using 1:2 with lines lw 2 lc rgb '#ff7f0e' dt 1 title 'cdm stability.beta_stab_init=0', -292.594211 with lines dt 2 lw 1.5 lc rgb '#222222' title 'random policy (-292.6)'
