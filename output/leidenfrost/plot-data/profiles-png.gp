set terminal pngcairo size 1400,1000 font ',11' noenhanced
set output '/work/main/output/leidenfrost/.profiles.png.tmp.3480.12'
set multiplot layout 2,2 title 'leidenfrost: N = 60, T0 = 30 m g d, r = 0.95'
set key top right
set xlabel 'z [d]'
set title 'packing fraction'
set ylabel 'packing fraction (dimensionless)'
plot 'packing_fraction.dat' using 1:($2-$3):($2+$3) with filledcurves fs transparent solid 0.3 lc 'gray' title 'particles ± 1 s.e. (narrower than the line: s.e. <= 0.00064)', 'packing_fraction.dat' using 1:2 with lines lc 'black' title 'particles', 'packing_fraction.dat' using 1:4 with lines lw 2 title 'rivas2015'
set title 'granular temperature T'
set ylabel 'T [m g d]'
plot 'temperature.dat' using 1:($2-$3):($2+$3) with filledcurves fs transparent solid 0.3 lc 'gray' title 'particles ± 1 s.e.', 'temperature.dat' using 1:2 with lines lc 'black' title 'particles', 'temperature.dat' using 1:4 with lines lw 2 title 'rivas2015'
set title 'nT'
set ylabel 'nT [m g d^-1]'
plot 'nT.dat' using 1:($2-$3):($2+$3) with filledcurves fs transparent solid 0.3 lc 'gray' title 'particles ± 1 s.e. (narrower than the line: s.e. <= 0.013)', 'nT.dat' using 1:2 with lines lc 'black' title 'particles', 'nT.dat' using 1:4 with lines lw 2 title 'rivas2015'
set title 'Mach number |u|/c: the particles'' value is a noise floor (continuum static, M = 0)'
set ylabel '|u|/c (dimensionless)'
plot 'mach_number.dat' using 1:($2-$3):($2+$3) with filledcurves fs transparent solid 0.3 lc 'gray' title 'particles ± 1 s.e.', 'mach_number.dat' using 1:2 with lines lc 'black' title 'particles', 'mach_number.dat' using 1:4 with lines lw 2 title 'rivas2015'
unset multiplot
