# final-returns.png: run in this folder, `gnuplot final-returns.gp`
set terminal pngcairo size 1920,840 noenhanced font ',10'
set output 'final-returns.png'
set grid
set datafile missing 'NaN'
set multiplot layout 2,3
set xtics rotate by -30 left
unset key
set yrange [*:*]
set title 'cartpole_continuous: final return (mean, 95 % CI)'
set ylabel 'final return'
set xrange [-0.7:1.7]
plot 'final-returns.dat' index 0 using 1:2:3:4:xtic(5) with yerrorbars lc 1 lw 2 pt 7 ps 1.5
set title 'half_cheetah: final return (mean, 95 % CI)'
set ylabel 'final return'
set xrange [-0.7:1.7]
plot 'final-returns.dat' index 1 using 1:2:3:4:xtic(5) with yerrorbars lc 1 lw 2 pt 7 ps 1.5
set title 'pendulum: final return (mean, 95 % CI)'
set ylabel 'final return'
set xrange [-0.7:1.7]
plot 'final-returns.dat' index 2 using 1:2:3:4:xtic(5) with yerrorbars lc 1 lw 2 pt 7 ps 1.5
set title 'reacher: final return (mean, 95 % CI)'
set ylabel 'final return'
set xrange [-0.7:1.7]
plot 'final-returns.dat' index 3 using 1:2:3:4:xtic(5) with yerrorbars lc 1 lw 2 pt 7 ps 1.5
set title 'walker2d: final return (mean, 95 % CI)'
set ylabel 'final return'
set xrange [-0.7:1.7]
plot 'final-returns.dat' index 4 using 1:2:3:4:xtic(5) with yerrorbars lc 1 lw 2 pt 7 ps 1.5
unset multiplot
