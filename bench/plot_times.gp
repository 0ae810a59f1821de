# Total time against points, log-log, from pcl_ipd_bench's CSV: one panel per sampled shape, one
# colour per method; solid lines without noise, dashed with noise sigma = `noisy` spacings.
#   gnuplot -e "csv='docs/benchmarks.csv'; out='docs/benchmark_times.png'" bench/plot_times.gp
# Optional: shapes='sphere torus', noisy=0.1. Runs that did not finish (status other than ok) are
# left out, so a method's line ends where it timed out or crashed.
if (!exists("csv")) csv = "docs/benchmarks.csv"
if (!exists("out")) out = "docs/benchmark_times.png"
if (!exists("shapes")) shapes = "sphere torus genus2 cube thinSlab"
if (!exists("noisy")) noisy = 0.1

methods = "ipd gp3 cgal cgal-ss"
names = "ImprovedIPD 'GP3 + normals' 'CGAL advancing front' 'CGAL scale space'"
colours = "#1b6ca8 #d95f02 #1b9e77 #7570b3"

set datafile separator comma
set datafile columnheaders
set terminal pngcairo size 1500,900 font "DejaVu Sans,11"
set output out
set logscale xy
set format x "10^{%T}"
set format y "10^{%T}"
set grid xtics ytics mxtics mytics lc rgb "#dddddd"
set xlabel "points"
set ylabel "total time [s]"
set key top left box opaque

# The same axes in every panel, a little wider than the data, so the panels compare at a glance.
stats csv using (strcol("kind") eq "sampled" ? column("points") : NaN) name "X" nooutput
stats csv using ((strcol("kind") eq "sampled" && strcol("status") eq "ok") ? column("total_s") : NaN) \
  name "Y" nooutput
set xrange [X_min / 1.5 : X_max * 1.5]
set yrange [Y_min / 2 : Y_max * 2]

panels = words(shapes)
cols = panels > 2 ? 3 : panels
rows = (panels + cols - 1) / cols
set multiplot layout rows, cols title "pcl\\_ipd\\_bench: total time per method (solid: no noise, dashed: noise ".sprintf("%g", noisy)." spacings)"

# Rows of other shapes, methods or noise levels, and unfinished runs, repeat the line's last point
# instead of giving NaN, at which gnuplot would break the line; the CSV lists sizes in ascending
# order, so the repeats add nothing visible. Row 0 starts each line afresh.
match(s, m, sigma) = strcol("family") eq s && strcol("method") eq m && \
                     abs(column("noise_sigma") - sigma) < 1e-9 && strcol("status") eq "ok"
px(s, m, sigma) = (column(0) == 0 ? (lx = NaN, ly = NaN) : 0, \
                   match(s, m, sigma) ? (lx = column("points")) : lx)
py(s, m, sigma) = match(s, m, sigma) ? (ly = column("total_s")) : ly

do for [p = 1:panels] {
  shape = word(shapes, p)
  set title shape
  plot for [k = 1:words(methods)] csv using (px(shape, word(methods, k), 0)):(py(shape, word(methods, k), 0)) \
         with linespoints lw 2 pt 7 ps 0.8 lc rgb word(colours, k) dt 1 title word(names, k), \
       for [k = 1:words(methods)] csv using (px(shape, word(methods, k), noisy)):(py(shape, word(methods, k), noisy)) \
         with linespoints lw 1.5 pt 6 ps 0.8 lc rgb word(colours, k) dt 2 notitle
}
unset multiplot
