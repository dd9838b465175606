# stability-walker2d.png: run in this folder, `gnuplot stability-walker2d.gp`
set terminal pngcairo size 1280,420 noenhanced font ',10'
set output 'stability-walker2d.png'
set grid
set datafile missing 'NaN'
set multiplot layout 1,2
set title 'walker2d: stability weight beta_stab'
set xlabel 'env steps'
set ylabel 'beta_stab'
set key below
unset logscale y
set ytics autofreq
set yrange [0.09708888:0.13930012]
plot 'stability-walker2d.dat' index 0 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-walker2d.dat' index 0 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm'
set title 'walker2d: contraction-energy ratio E_{t+1}/E_t (log scale)'
set xlabel 'env steps'
set ylabel 'energy ratio'
set key below
set logscale y
set ytics autofreq
set yrange [0.724218378:9.56928544]
set ytics (1, 2, 3, 5)
plot 'stability-walker2d.dat' index 1 using 1:3:4 with filledcurves fs transparent solid 0.15 noborder lc rgb '#1f77b4' notitle, 'stability-walker2d.dat' index 1 using 1:2 with lines lw 2 lc rgb '#1f77b4' dt 1 title 'cdm', 0.9025 with lines dt 2 lw 1.5 lc rgb '#222222' title 'alpha^2 = 0.9025'
unset multiplot
