# accuracy.gp -- log-log plots of error against CPU time from accuracy.tsv
# (run in docs/bench by bench/accuracy.sh). One colour per integrator;
# along a curve dt goes from t_c/10 (left, cheap) to t_c/200 (right).
set terminal pngcairo size 1000,640 enhanced font ",11"
set logscale xy
set format y "10^{%L}"
set xlabel "CPU time of the runs [s] (= wall time on an idle core)"
set key outside right top
set grid
ints = "verlet verlet-predict verlet-edge verlet-predict-edge"
sel(p, i, q) = sprintf("< awk -F'\t' '$1==\"%s\" && $2==\"%s\" && $4==\"%s\"' accuracy.tsv", p, i, q)

set output "accuracy-collision.png"
set ylabel "relative error against the analytic value"
set title "(a) head-on collisions (ss, sL, LL, s-plate, L-plate; 16 phases)"
plot for [i=1:4] sel("a", word(ints,i), "restitution") u 8:7 w lp pt 7 lc i t "e mean, ".word(ints,i), \
     for [i=1:4] sel("a", word(ints,i), "restitution_worst") u 8:7 w lp pt 6 dt 2 lc i t "e worst, ".word(ints,i), \
     for [i=1:4] sel("a", word(ints,i), "contact_time") u 8:7 w lp pt 9 dt 3 lc i t "t_c, ".word(ints,i)

set output "accuracy-energy.png"
set ylabel "|E(T) - E(0)| / E(0)"
set title "(b) elastic frictionless gas, T = 0.1 s = 2000 t_c"
plot for [i=1:4] sel("b", word(ints,i), "energy_drift") u 8:7 w lp pt 7 lc i t "end drift, ".word(ints,i), \
     for [i=1:4] sel("b", word(ints,i), "energy_max_dev") u 8:7 w lp pt 6 dt 2 lc i t "max deviation, ".word(ints,i)

set output "accuracy-fig2.png"
set ylabel "relative error against dt = t_c/500"
set title "(c) fig2 scene: T_s (circles), T_L (squares), G_{LL}(contact) (triangles); dotted: statistical error"
plot for [i=1:4] sel("c", word(ints,i), "T_s") u 8:7 w lp pt 7 lc i t "T_s, ".word(ints,i), \
     for [i=1:4] sel("c", word(ints,i), "T_L") u 8:7 w lp pt 5 dt 2 lc i t "T_L, ".word(ints,i), \
     for [i=1:4] sel("c", word(ints,i), "G_LL_contact") u 8:7 w lp pt 9 dt 4 lc i t "G_{LL}, ".word(ints,i), \
     sel("c","verlet","T_s") u 8:($9/$5) w l dt 3 lc rgb "black" t "stat. error T_s", \
     sel("c","verlet","T_L") u 8:($9/$5) w l dt 3 lc rgb "gray40" t "stat. error T_L", \
     sel("c","verlet","G_LL_contact") u 8:($9/$5) w l dt 3 lc rgb "gray70" t "stat. error G_{LL}"

set output "accuracy-oblique.png"
set ylabel "relative error against dt = t_c/5000"
set title "(d) oblique small-on-large impact, history friction, r_L/r_s = 3.33 (8 phases)"
plot for [i=1:4] sel("d", word(ints,i), "spin_vt/vn=0.5") u 8:7 w lp pt 7 lc i t "spin, v_t/v_n = 0.5, ".word(ints,i), \
     for [i=1:4] sel("d", word(ints,i), "vt_vt/vn=0.5") u 8:7 w lp pt 5 dt 2 lc i t "v_t, 0.5, ".word(ints,i), \
     for [i=1:4] sel("d", word(ints,i), "spin_vt/vn=2") u 8:7 w lp pt 9 dt 3 lc i t "spin, 2, ".word(ints,i), \
     for [i=1:4] sel("d", word(ints,i), "vt_vt/vn=2") u 8:7 w lp pt 11 dt 4 lc i t "v_t, 2, ".word(ints,i)
