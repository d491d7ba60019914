# Median validation success over 20 seeds per 1,000 learner updates, on the hard task (starts
# perturbed by up to 40%), at the target rates of docs/learning.md, "apex-6 and the target networks"
# (actor step 2e-5 for both). gnuplot docs/plotting/tau_medians.gp (from the source folder) writes
# the PNG beside it.
set terminal pngcairo size 900,560 font ",11"
set output "docs/plotting/tau_medians.png"
set datafile separator ","
set key noenhanced
set key outside right top
set xlabel "learner updates"
set ylabel "median validation success (20 seeds)"
set yrange [0.35:1.0]
set grid
plot for [i=2:5] "docs/plotting/tau_medians.csv" using 1:i with linespoints lw 1 dt 2 lc i-1 title columnheader(i), \
     for [i=6:9] "" using 1:i with linespoints lw 2 lc i-5 title columnheader(i)
