# accuracy.gp -- log-log plots of error against wall time from accuracy.tsv
# (run in docs/bench by tests/bench/accuracy.sh). One curve per integrator and
# quantity; points go from dt = t_c/10 (left, cheap) to t_c/200 (right).
set terminal pngcairo size 900,600 enhanced font ",11"
set logscale xy
set format y "10^{%L}"
set xlabel "CPU time of the runs [s] (= wall time on an idle core)"
set ylabel "relative error"
set key outside right top
set grid
sel(p, i, q) = sprintf("< awk -F'\t' '$1==\"%s\" && $2==\"%s\" && $4==\"%s\"' accuracy.tsv", p, i, q)

set output "accuracy-collision.png"
set title "(a) head-on binary collisions (ss, sL, LL, s-plate, L-plate; 16 phases): error vs analytic"
plot sel("a","verlet","restitution") u 8:7 w lp pt 7 lc 1 t "e, verlet (mean)", \
     sel("a","verlet-predict","restitution") u 8:7 w lp pt 5 lc 2 t "e, verlet-predict (mean)", \
     sel("a","verlet","restitution_worst") u 8:7 w lp pt 6 dt 2 lc 1 t "e, verlet (worst)", \
     sel("a","verlet-predict","restitution_worst") u 8:7 w lp pt 4 dt 2 lc 2 t "e, verlet-predict (worst)", \
     sel("a","verlet","contact_time") u 8:7 w lp pt 9 lc 3 t "t_c, verlet", \
     sel("a","verlet-predict","contact_time") u 8:7 w lp pt 11 lc 4 t "t_c, verlet-predict"

set output "accuracy-energy.png"
set ylabel "|E(T) - E(0)| / E(0)"
set title "(b) elastic frictionless gas, 0.1 s = 2000 t_c (the two schemes coincide: no dashpot)"
plot sel("b","verlet","energy_drift") u 8:7 w lp pt 7 lc 1 t "end drift, verlet", \
     sel("b","verlet-predict","energy_drift") u 8:7 w p pt 4 ps 2 lc 2 t "end drift, verlet-predict", \
     sel("b","verlet","energy_max_dev") u 8:7 w lp pt 6 dt 2 lc 3 t "max deviation, verlet"

set output "accuracy-fig2.png"
set ylabel "relative error against t_c/500"
set title "(c) fig2 scene: T_s, T_L, G_{LL}(contact) against dt = t_c/500"
plot sel("c","verlet","T_s") u 8:7 w lp pt 7 lc 1 t "T_s, verlet", \
     sel("c","verlet-predict","T_s") u 8:7 w lp pt 5 lc 2 t "T_s, verlet-predict", \
     sel("c","verlet","T_L") u 8:7 w lp pt 9 lc 3 t "T_L, verlet", \
     sel("c","verlet-predict","T_L") u 8:7 w lp pt 11 lc 4 t "T_L, verlet-predict", \
     sel("c","verlet","G_LL_contact") u 8:7 w lp pt 13 lc 6 t "G_{LL}, verlet", \
     sel("c","verlet-predict","G_LL_contact") u 8:7 w lp pt 15 lc 7 t "G_{LL}, verlet-predict", \
     sel("c","verlet","T_s") u 8:($9/$5) w l dt 3 lc 1 t "stat. error T_s", \
     sel("c","verlet","T_L") u 8:($9/$5) w l dt 3 lc 3 t "stat. error T_L", \
     sel("c","verlet","G_LL_contact") u 8:($9/$5) w l dt 3 lc 6 t "stat. error G_{LL}"

set output "accuracy-oblique.png"
set ylabel "relative error against t_c/5000"
set title "(d) oblique small-on-large impact, history friction, r_L/r_s = 3.33 (8 phases)"
plot sel("d","verlet","spin_vt/vn=0.5") u 8:7 w lp pt 7 lc 1 t "spin, v_t/v_n = 0.5, verlet", \
     sel("d","verlet-predict","spin_vt/vn=0.5") u 8:7 w lp pt 5 lc 2 t "spin, 0.5, verlet-predict", \
     sel("d","verlet","vt_vt/vn=0.5") u 8:7 w lp pt 9 lc 3 t "v_t, 0.5, verlet", \
     sel("d","verlet-predict","vt_vt/vn=0.5") u 8:7 w lp pt 11 lc 4 t "v_t, 0.5, verlet-predict", \
     sel("d","verlet","spin_vt/vn=2") u 8:7 w lp pt 6 dt 2 lc 1 t "spin, v_t/v_n = 2, verlet", \
     sel("d","verlet-predict","spin_vt/vn=2") u 8:7 w lp pt 4 dt 2 lc 2 t "spin, 2, verlet-predict", \
     sel("d","verlet","vt_vt/vn=2") u 8:7 w lp pt 8 dt 2 lc 3 t "v_t, 2, verlet", \
     sel("d","verlet-predict","vt_vt/vn=2") u 8:7 w lp pt 10 dt 2 lc 4 t "v_t, 2, verlet-predict"
