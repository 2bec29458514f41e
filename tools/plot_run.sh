#!/usr/bin/env bash
# Plots a run's timeseries.csv (the paper's Figs. 6-10) into PNGs beside it.
# usage: tools/plot_run.sh OUT_DIR      (needs gnuplot: apt-get install gnuplot-nox)
set -euo pipefail
dir=${1:?usage: tools/plot_run.sh OUT_DIR}
ts="$dir/timeseries.csv"
[[ -f $ts ]] || { echo "plot_run.sh: no $ts (run safecell run first)" >&2; exit 2; }
command -v gnuplot >/dev/null || { echo "plot_run.sh: gnuplot not found; apt-get install gnuplot-nox" >&2; exit 2; }
# Shade scaling (state column 2) and impedance phases from the summary's phases list.
gnuplot <<GP
set datafile separator ','
set terminal pngcairo size 1100,1400 font ',10'
set key autotitle columnhead top right
set grid
col(n) = column(n)
sc(s) = (strcol(2) eq s) ? 1 : NaN
set output '$dir/safety.png'
set multiplot layout 4,1 title 'safety function, distance, scaling, reference (S: scaling shaded light, I: impedance dark)'
set ylabel 'f'
set yrange [0:15]  # before the first operator estimate f is meaningless (the operator is far/unknown)
plot '$ts' using 1:(sc("scaling")*6) with filledcurves y1=0 lc rgb '#e0ecff' notitle, \
     '' using 1:(sc("impedance")*6) with filledcurves y1=0 lc rgb '#ffe0e0' notitle, \
     '' using 1:8 with lines lw 2 title 'f', '' using 1:23 with lines dt 2 lw 2 title 'f_min'
set ylabel 'd [m], d_dot, d_ddot'
set yrange [-5:15]
plot '$ts' using 1:9 with lines lw 2 title 'd', '' using 1:10 with lines title 'd\_dot', '' using 1:11 with lines title 'd\_ddot'
set ylabel 'Ds [s], Ds_dot'
set autoscale y
plot '$ts' using 1:(strcol(2) eq "impedance" ? NaN : col(5)) with lines lw 2 title 'Ds', \
     '' using 1:(strcol(2) eq "impedance" ? NaN : col(6)) with lines title 'Ds\_dot'
set ylabel 'position [m]'
set xlabel 't [s]'
plot '$ts' using 1:12 with lines lw 2 title 'p_r x', '' using 1:13 with lines lw 2 title 'p_r y', \
     '' using 1:15 with lines dt 2 title 'p_n x', '' using 1:16 with lines dt 2 title 'p_n y'
unset multiplot
set output '$dir/errors.png'
set terminal pngcairo size 1100,700
set multiplot layout 2,1
set logscale y
set xlabel ''
set ylabel '||sigma_r - sigma||'
plot '$ts' using 1:21 with lines lw 2 title 'task error'
set ylabel '||x tilde*||'
set xlabel 't [s]'
plot '$ts' using 1:22 with lines lw 2 title 'observer error'
unset multiplot
set output '$dir/floor.png'
set terminal pngcairo size 900,700
unset logscale y
set size ratio -1
set xlabel 'x [m]'; set ylabel 'y [m]'
plot '$ts' using 15:16 with lines dt 2 lw 2 title 'nominal centroid p_n', '' using 12:13 with lines lw 2 title 'reference centroid p_r', \
     '' using 18:19 with lines lw 2 title 'operator chest p_o'
GP
echo "wrote $dir/safety.png $dir/errors.png $dir/floor.png"
