# gnuplot docs/verification/oblique_impact.gp  (written by silo verify scenarios/verification/oblique_impact_wall.json)
set terminal pngcairo size 900,600 font ',11'
set output 'docs/verification/oblique_impact.png'
set datafile separator ','
set key top left
set grid
set xlabel 'incoming slip at the contact point / normal speed, u_{t0} / v_n  (0 to 89 degrees of incidence)'
set ylabel 'change on rebound / v_n'
set xrange [0:12]
set title "Oblique disc-wall impact: silo-dem (native) against the analytic reference\ndashpot-limited at small incidence, sliding (impulse = mu x integral |F_n|) at large"
plot 'docs/verification/oblique_impact_theory.csv' skip 1 using 1:2 with lines lw 2 lc rgb '#1f77b4' title 'tangential velocity, theory', \
     'docs/verification/oblique_impact.csv' skip 1 using 2:($3-$2) with points pt 7 ps 1.2 lc rgb '#1f77b4' title 'tangential velocity, DEM', \
     'docs/verification/oblique_impact_theory.csv' skip 1 using 1:3 with lines lw 2 lc rgb '#d62728' title 'spin R omega, theory', \
     'docs/verification/oblique_impact.csv' skip 1 using 2:5 with points pt 5 ps 1.2 lc rgb '#d62728' title 'spin R omega, DEM'
