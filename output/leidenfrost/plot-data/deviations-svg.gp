set terminal svg size 1400,1000 dynamic font ',11' noenhanced
set output '/work/main/output/leidenfrost/.deviations.svg.tmp.3480.18'
set multiplot layout 2,2 title 'leidenfrost: N = 60, T0 = 30 m g d, r = 0.95 — deviation / standard error'
set key top right
set xlabel 'z [d]'
set title 'packing fraction'
set ylabel '(p - c) / s.e. (dimensionless)'
plot 0 notitle lc 'gray', 'packing_fraction.dat' using 1:(($3 > 0) ? (($2 - $4)/$3) : NaN) with linespoints title 'rivas2015'
set title 'granular temperature T'
set ylabel '(p - c) / s.e. (dimensionless)'
plot 0 notitle lc 'gray', 'temperature.dat' using 1:(($3 > 0) ? (($2 - $4)/$3) : NaN) with linespoints title 'rivas2015'
set title 'nT'
set ylabel '(p - c) / s.e. (dimensionless)'
plot 0 notitle lc 'gray', 'nT.dat' using 1:(($3 > 0) ? (($2 - $4)/$3) : NaN) with linespoints title 'rivas2015'
set title 'Mach number |u|/c: the particles'' value is a noise floor (continuum static, M = 0)'
set ylabel '(p - c) / s.e. (dimensionless)'
plot 0 notitle lc 'gray', 'mach_number.dat' using 1:(($3 > 0) ? (($2 - $4)/$3) : NaN) with linespoints title 'rivas2015'
unset multiplot
