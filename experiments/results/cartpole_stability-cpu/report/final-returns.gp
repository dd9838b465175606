# final-returns.png: run in this folder, `gnuplot final-returns.gp`
set terminal pngcairo size 640,420 noenhanced font ',10'
set output 'final-returns.png'
set grid
set datafile missing 'NaN'
set xtics rotate by -30 left
unset key
set yrange [*:*]
set title 'cartpole_continuous: final return (mean, 95 % CI)'
set ylabel 'final return'
set xrange [-0.7:2.7]
plot 'final-returns.dat' index 0 using 1:2:3:4:xtic(5) with yerrorbars lc 1 lw 2 pt 7 ps 1.5
