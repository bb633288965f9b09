# impact.gp -- the oblique-impact benchmark's figures from impact.tsv and
# impact-reference.tsv (run in docs/bench by `make bench-impact`; docs/impact.md).
# Blue: regularised Coulomb model, red: Cundall-Strack spring with history;
# black: the benchmark (Chung & Ooi 2011, Test 4); grey: rigid-body theory.
set terminal pngcairo size 1000,640 enhanced font ",11"
set datafile separator "\t"
set grid
set key outside right top
set xlabel "incidence angle {/Symbol q} from the normal [deg]"
set xrange [0:90]

# The benchmark's numbers, as bench_impact.c sets them.
mu = 0.092; e = 0.98; v = 3.9; R = 2.5e-3
f = mu * (1 + e)                   # sliding tangential impulse / (m v_n)
th_star = atan(3.5 * f) * 180 / pi # gross sliding above this angle [deg]
rad(x) = x * pi / 180
et_slide(x) = x >= th_star ? 1 - f / tan(rad(x)) : 1/0
et_roll(x) = x <= th_star ? 5.0 / 7 : 1/0
spin_slide(x) = x >= th_star ? -2.5 * f * v * cos(rad(x)) / R : 1/0
spin_roll(x) = x <= th_star ? -(5.0 / 7) * v * sin(rad(x)) / R : 1/0
reb_slide(x) = x >= th_star ? atan((tan(rad(x)) - 3.5 * f) / e) * 180 / pi : 1/0
set samples 400

sel(s) = sprintf("< awk -F'\t' '$1==\"%s\" && $7 > 0' impact.tsv", s)
ref(q) = sprintf("< awk -F'\t' '$1==\"%s\"' impact-reference.tsv", q)
main = "coulomb_gt0.25 coulomb_gt0.5 coulomb_gt1 history_kt2/7 history_kt1 history_ktmindlin"
lbl = "'Coulomb, {/Symbol g}_t/{/Symbol g}_n = 0.25' 'Coulomb, {/Symbol g}_t/{/Symbol g}_n = 0.5 (default)' 'Coulomb, {/Symbol g}_t/{/Symbol g}_n = 1' 'history, k_t/k_n = 2/7 (default)' 'history, k_t/k_n = 1' 'history, k_t/k_n = 0.873 (Mindlin)'"
col = "#9ecae1 #3182bd #08306b #fc9272 #de2d26 #67000d"
pts = "6 7 4 6 7 4"
pt_of(i) = word(pts, i) + 0

set output "impact-et.png"
set ylabel "tangential restitution of the centre  e_t = v_t'/v_t"
set yrange [0.4:1.02]
set title sprintf("Oblique impact (Chung and Ooi 2011, Test 4): {/Symbol m} = %g, e = %g, v = %g m/s", mu, e, v)
plot ref("e_t_alumina") u 2:3 w lp lw 2 pt 8 ps 1.5 lc rgb "black" t "benchmark, alumina", \
     ref("e_t_alloy") u 2:3 w lp lw 1 dt 2 pt 10 ps 1.2 lc rgb "black" t "benchmark, Al alloy", \
     ref("e_t_experiment") u 2:3 w p pt 5 ps 1.3 lc rgb "black" t "experiment (Kharaz et al.)", \
     et_slide(x) w l lw 3 lc rgb "gray60" t "gross sliding 1 - {/Symbol m}(1+e) cot {/Symbol q}", \
     et_roll(x) w l lw 3 dt 2 lc rgb "gray60" t "rigid rolling 5/7", \
     for [i=1:6] sel(word(main,i)) u 7:9 w lp lw 2 pt pt_of(i) lc rgb word(col,i) t word(lbl,i)

set output "impact-spin.png"
set ylabel "rebound angular velocity [rad/s]"
set yrange [-750:50]
plot ref("spin_alumina") u 2:3 w lp lw 2 pt 8 ps 1.5 lc rgb "black" t "benchmark, alumina", \
     spin_slide(x) w l lw 3 lc rgb "gray60" t "gross sliding -5{/Symbol m}(1+e) v cos {/Symbol q}/(2R)", \
     spin_roll(x) w l lw 3 dt 2 lc rgb "gray60" t "rigid rolling -(5/7) v sin {/Symbol q}/R", \
     for [i=1:6] sel(word(main,i)) u 7:12 w lp lw 2 pt pt_of(i) lc rgb word(col,i) t word(lbl,i)

set output "impact-rebound.png"
set ylabel "contact patch's rebound angle atan(u'/v_n') [deg]"
set yrange [-40:90]
plot ref("rebound_alumina") u 2:3 w lp lw 2 pt 8 ps 1.5 lc rgb "black" t "benchmark, alumina", \
     reb_slide(x) w l lw 3 lc rgb "gray60" t "gross sliding", \
     (x <= th_star ? 0 : 1/0) w l lw 3 dt 2 lc rgb "gray60" t "rigid rolling (u' = 0)", \
     for [i=1:6] sel(word(main,i)) u 7:14 w lp lw 2 pt pt_of(i) lc rgb word(col,i) t word(lbl,i)

# Which knob sets the friction: mu and e moved one at a time, and the share of
# the contact spent at the Coulomb cap.
set output "impact-knobs.png"
set terminal pngcairo size 1200,720 enhanced font ",10"
set multiplot layout 1,2
set key below font ",9" maxrows 3
knobs = "coulomb_gt0.5 coulomb_gt0.5_mu0.5 coulomb_gt0.5_e0.9 history_kt2/7 history_kt2/7_mu0.5 history_kt2/7_e0.9"
klbl = "'Coulomb 0.5, {/Symbol m} = 0.092' 'Coulomb 0.5, {/Symbol m} = 0.5' 'Coulomb 0.5, e = 0.9' 'history 2/7, {/Symbol m} = 0.092' 'history 2/7, {/Symbol m} = 0.5' 'history 2/7, e = 0.9'"
kcol = "#3182bd #3182bd #08306b #de2d26 #de2d26 #67000d"
kdt = "1 2 4 1 2 4"
dt_of(i) = word(kdt, i) + 0
set title "e_t with {/Symbol m} or e changed (grey: sliding lines for {/Symbol m} = 0.092 and 0.5)"
set ylabel "e_t = v_t'/v_t"
set yrange [0.4:1.02]
f5 = 0.5 * (1 + e)
plot et_slide(x) w l lw 3 lc rgb "gray60" t "", \
     (x >= atan(3.5 * f5) * 180 / pi ? 1 - f5 / tan(rad(x)) : 1/0) w l lw 3 dt 2 lc rgb "gray60" t "", \
     for [i=1:6] sel(word(knobs,i)) u 7:9 w lp lw 2 dt dt_of(i) pt 7 ps 0.8 lc rgb word(kcol,i) t word(klbl,i)
set title "share of the contact's steps at the Coulomb cap (gross slip)"
set ylabel "slip fraction"
set yrange [0:1.05]
plot for [i=1:6] sel(word(main,i)) u 7:15 w lp lw 2 pt pt_of(i) lc rgb word(col,i) t word(lbl,i), \
     for [i=2:3] sel(word(knobs,i)) u 7:15 w lp lw 2 dt dt_of(i) pt 7 ps 0.8 lc rgb word(kcol,i) t word(klbl,i), \
     for [i=5:6] sel(word(knobs,i)) u 7:15 w lp lw 2 dt dt_of(i) pt 7 ps 0.8 lc rgb word(kcol,i) t word(klbl,i)
unset multiplot
