# Median validation success over 20 seeds per 1,000 learner updates, on the study's task (starts
# perturbed by up to 40%), for the actor steps of docs/learning.md, "The fall over training".
# gnuplot docs/plotting/actor_lr_medians.gp (from the source folder) writes the PNG beside it.
set terminal pngcairo size 900,560 font ",11"
set output "docs/plotting/actor_lr_medians.png"
set datafile separator ","
set key noenhanced
set key outside right top
set xlabel "learner updates"
set ylabel "median validation success (20 seeds)"
set yrange [0.35:1.0]
set grid
plot "docs/plotting/actor_lr_medians.csv" using 1:2 with linespoints lw 2 lc rgb "#d62728" title columnheader(2), \
     "" using 1:4 with linespoints lw 2 lc rgb "#1f77b4" title columnheader(4), \
     "" using 1:6 with linespoints lw 1 dt 2 lc rgb "#ff7f0e" title columnheader(6), \
     "" using 1:7 with linespoints lw 1 lc rgb "#2ca02c" title columnheader(7), \
     "" using 1:8 with linespoints lw 1 lc rgb "#9467bd" title columnheader(8), \
     "" using 1:9 with linespoints lw 1 lc rgb "#8c564b" title columnheader(9)
