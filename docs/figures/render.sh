#!/bin/sh
# docs/figures/render.sh -- `make figures`: shortened runs of the figure
# presets, rendered with gnuplot into docs/figures/*.png, and the Fig. 2
# segregation as an animation (fig2-segregation.gif) from the frames the
# Fig. 2 run dumps (--dump-every) along the way.
#
# Shortened: every run uses steps_per_contact = 20 (dt = t_c/20 = 2.5 us
# instead of t_c/50; t_c = 50 us is kept) and 180-600 drive cycles instead
# of the presets' 1,500-3,000 (the cycle counts are below; FIG_SCALE=2 doubles
# them). Two runs go at a time (the machine has two cores). The run
# directories are docs/figures/runs/ (not committed); FIG_REPLOT=1 only
# redraws the PNGs from them.
set -eu
cd "$(dirname "$0")/../.."
BUILD=${BUILD:-build}
H="$BUILD/vlayer-headless"
F=docs/figures
R=$F/runs
SCALE=${FIG_SCALE:-1}
COARSE="--set run.steps_per_contact=20"
mkdir -p "$R"
t0=$(date +%s)

cyc() { echo $(( $1 * SCALE )); }
run() { # name preset length [args...]; length is "--cycles N" or "--steps N"
  name=$1; preset=$2; len=$3; shift 3
  [ "${FIG_REPLOT:-0}" = 1 ] && [ -f "$R/$name/manifest.json" ] && return 0
  echo "figures: $name: $preset $len, seed 1 $*"
  "$H" "$preset" $COARSE $len --out "$R/$name" --force --quiet "$@" >"$R/$name.log" 2>&1 ||
    { echo "figures: $name failed:"; tail -n 5 "$R/$name.log"; exit 1; }
}

FIG2_CYCLES=${FIG2_CYCLES:-$(cyc 600)}
GR_CYCLES=${GR_CYCLES:-$(cyc 240)}
SWEEP_CYCLES=${SWEEP_CYCLES:-$(cyc 180)}
# warmup 0.3 s (9 cycles) of the shortened runs, instead of the presets' 5 s
WARM="--set run.warmup=${FIG_WARMUP:-0.3}"

run fig2-start presets/fig2-segregation.ini "--steps 1"
# the Fig. 2 run dumps FIG2_FRAMES frames for the animation: steps per cycle
# from the preset's 30 Hz drive and the shortened dt = t_c/20 = 2.5 us
FIG2_FRAMES=${FIG2_FRAMES:-60}
FIG2_STEPS_PER_CYCLE=$(awk 'BEGIN { print 1 / (30 * 2.5e-6) }')
FIG2_DUMP=$(awk -v c="$FIG2_CYCLES" -v s="$FIG2_STEPS_PER_CYCLE" -v n="$FIG2_FRAMES" \
  'BEGIN { d = int(c * s / n + 0.5); print d < 1 ? 1 : d }')
run fig2 presets/fig2-segregation.ini "--cycles $FIG2_CYCLES" --dump-every "$FIG2_DUMP" &
run fig3b presets/fig3b-gr.ini "--cycles $GR_CYCLES" $WARM
run fig3c presets/fig3c-logG.ini "--cycles $GR_CYCLES" $WARM
wait
run fig5 presets/fig5-extrapeak.ini "--cycles $GR_CYCLES" $WARM &
for r in 0.036 0.060; do run "fig4-$r" "presets/fig4-rhos-$r.ini" "--cycles $SWEEP_CYCLES" $WARM; done
wait
for r in 0.072 0.097; do run "fig4-$r" "presets/fig4-rhos-$r.ini" "--cycles $SWEEP_CYCLES" $WARM & done
wait

# T_s, T_L, T_FD and T_dep of the sweep, one row per rho_s
python3 - "$R" >"$R/fig4c.tsv" <<'EOF'
import json, sys
print("# rho_s T_dep_J T_dep_err_J T_s_J T_s_err_J T_L_J T_L_err_J T_FD_J T_FD_err_J")
for r in ["0.036", "0.060", "0.072", "0.097"]:
    m = json.load(open("%s/fig4-%s/manifest.json" % (sys.argv[1], r)))
    v = lambda k: "nan" if m.get(k) is None else repr(m[k])
    print(r, *(v(k) for k in ["T_dep", "T_dep_err", "T_s", "T_s_err", "T_L", "T_L_err", "T_FD", "T_FD_err"]))
EOF

# fit parameters for the plots' labels
fitinfo() { sed -n 's/^# depletion fit: P_over_T \([^ ]*\) +- \([^ ]*\) .*/\1 \2/p' "$R/$1/gr.tsv" | sed "s/-*nan/NaN/g"; }
RL=0.004
RS=0.0012012012012012011
gnuplot <<EOF
set terminal pngcairo size 900,900 font ",12"
set size ratio -1
set xrange [0:160]; set yrange [0:160]
set xlabel "x [mm]"; set ylabel "y [mm]"
set style fill solid 0.8 noborder
set output "$F/fig2-start.png"
set title "Fig. 2: top view at the start (116 large, 2595 small; rho_L = 0.132, rho_s = 0.080)"
plot "< tail -n +3 $R/fig2-start/final.xyz" u (\$2*1e3):(\$3*1e3):(\$8*1e3):(strcol(9) eq "L" ? 0xc03030 : 0x7090c0) w circles lc rgb var notitle
set output "$F/fig2-segregated.png"
set title "Fig. 2: top view after $FIG2_CYCLES cycles (large red, small blue)"
plot "< tail -n +3 $R/fig2/final.xyz" u (\$2*1e3):(\$3*1e3):(\$8*1e3):(strcol(9) eq "L" ? 0xc03030 : 0x7090c0) w circles lc rgb var notitle
EOF

# The animation: each frame of the trajectory (extended XYZ: species, x y z,
# velocity, radius, kind, id) as x y radius kind in mm, then one gnuplot page
# per frame into an animated GIF, top view, spheres as circles to scale.
[ -f "$R/fig2/trajectory.xyz" ] ||
  { echo "figures: $R/fig2 has no trajectory.xyz (a run from before --dump-every): run again without FIG_REPLOT"; exit 1; }
FR=$R/fig2-frames
rm -rf "$FR" && mkdir -p "$FR"
awk -v dir="$FR" '
  n == 0 { n = $1 + 0; f++; out = sprintf("%s/%03d.dat", dir, f); k = -1; next }
  k == -1 { match($0, /Time=[^ ]*/); t = substr($0, RSTART + 5, RLENGTH - 5)
            printf "%03d %s\n", f, t >> (dir "/index"); k = 0; next }
  { print $2 * 1e3, $3 * 1e3, $8 * 1e3, $9 > out; if (++k == n) { close(out); n = 0 } }
' "$R/fig2/trajectory.xyz"
{
  echo 'set terminal gif animate delay 12 loop 0 optimize size 560,560'
  echo "set output \"$F/fig2-segregation.gif\""
  echo 'set size ratio -1; set xrange [0:160]; set yrange [0:160]'
  echo 'set xlabel "x [mm]"; set ylabel "y [mm]"; set style fill solid 0.8 noborder'
  while read -r f t; do
    echo "set title sprintf(\"Fig. 2: segregation, %.0f cycles (large red, small blue)\", $t * 30)"
    echo "plot \"$FR/$f.dat\" u 1:2:3:(strcol(4) eq \"L\" ? 0xc03030 : 0x7090c0) w circles lc rgb var notitle"
  done <"$FR/index"
} | gnuplot

for name in fig3b fig3c fig5; do
  set -- $(fitinfo $name) NaN NaN
  pt=$1; pterr=$2
  case $name in
    fig3b) title="Fig. 3b: G_LL(r), rho_s = 0.080, rho_L = 0.030, $GR_CYCLES cycles" ;;
    fig3c) title="Fig. 3c: G_LL(r), rho_s = 0.060, rho_L = 0.026, $GR_CYCLES cycles" ;;
    fig5) title="Fig. 5: G_LL(r), rho_s = 0.120, rho_L = 0.026, $GR_CYCLES cycles" ;;
  esac
  gnuplot <<EOF
set terminal pngcairo size 900,600 font ",12"
set output "$F/$name-gr.png"
set title "$title"
set xlabel "r / (2 r_L)"; set ylabel "G_{LL}(r)"
set xrange [0.8:3]; set yrange [0:*]
set arrow 1 from first (2*$RL+2*$RS)/(2*$RL), graph 0 to first (2*$RL+2*$RS)/(2*$RL), graph 1 nohead dt 2 lc rgb "gray40"
set label 1 "2r_L + 2r_s" at first (2*$RL+2*$RS)/(2*$RL)+0.02, graph 0.92
set key top right
plot "$R/$name/gr.tsv" u (\$1/(2*$RL)):2:3 w yerrorbars pt 7 ps 0.6 lc rgb "black" t "simulation", \
     "" u (\$1/(2*$RL)):(\$6) w l lw 2 lc rgb "red" t sprintf("exp(-V_{ex} P/T), P/T = %.3g +- %.2g m^{-3}", $pt, $pterr)
EOF
done

# Fig. 3c proper: ln G against the overlap volume: a line through 0 of slope P/T
set -- $(fitinfo fig3c) NaN NaN
gnuplot <<EOF
set terminal pngcairo size 900,600 font ",12"
set output "$F/fig3c-logG.png"
R = $RL + $RS
vov(r) = (r < 2*R) ? 4*pi/3*R**3*(1 - 3*r/(4*R) + r**3/(16*R**3)) : 0
set title "Fig. 3c: ln G_{LL} against the overlap volume, 2r_L < r < 2r_L + 2r_s"
set xlabel "V_{ov}(r) [mm^3]"; set ylabel "ln G_{LL}(r)"
plot "$R/fig3c/gr.tsv" u (\$1 > 2*$RL && \$1 < 2*$RL + 2*$RS && \$2 > 0 ? vov(\$1)*1e9 : 1/0):(log(\$2)):(\$3/\$2) w yerrorbars pt 7 lc rgb "black" t "simulation", \
     x*1e-9*$1 w l lw 2 lc rgb "red" t sprintf("P/T = %.3g m^{-3}", $1)
EOF

gnuplot <<EOF
set terminal pngcairo size 900,600 font ",12"
set output "$F/fig4a-vdist.png"
set title "Fig. 4a: horizontal velocity distributions (rho_s = 0.060, rho_L = 0.026, $GR_CYCLES cycles)"
set xlabel "v / v_0"; set ylabel "P(v / v_0)"
set logscale y; set yrange [1e-5:1]; set xrange [-5:5]
plot "$R/fig3c/vdist.tsv" u 1:(\$2 > 0 ? \$2 : 1/0) w p pt 9 lc rgb "red" t "large", \
     "" u 1:(\$4 > 0 ? \$4 : 1/0) w p pt 5 ps 0.7 lc rgb "black" t "small", \
     "" u 1:6 w l lw 2 lc rgb "blue" t "Gaussian"
EOF

gnuplot <<EOF
set terminal pngcairo size 900,600 font ",12"
set output "$F/fig4c-temperatures.png"
set title "Fig. 4c: temperatures against T_{dep} (rho_s = 0.036 ... 0.097, $SWEEP_CYCLES cycles each)"
set xlabel "T_{dep} [J]"; set ylabel "T [J]"
set format x "%.1te%T"; set format y "%.1te%T"
set xrange [0:*]; set yrange [0:*]
set key bottom right
plot "$R/fig4c.tsv" u 2:4:3:5 w xyerrorbars pt 5 lc rgb "black" t "T_s", \
     "" u 2:6:3:7 w xyerrorbars pt 7 lc rgb "red" t "T_L", \
     "" u 2:8:3:9 w xyerrorbars pt 9 lc rgb "dark-green" t "T_{FD}", \
     x w l dt 2 lc rgb "gray" t "T = T_{dep}"
EOF

echo "figures: done in $(( $(date +%s) - t0 )) s: $(ls $F/*.png $F/*.gif | tr '\n' ' ')"
