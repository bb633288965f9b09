#!/bin/sh
# tests/reproduce_test.sh -- the analysis of `make reproduce` (bench/reproduce.py)
# on synthetic runs whose answers are known: a Fig. 2 sweep of 4 seeds whose
# series.tsv ramp the cluster fraction f linearly from 0.1 (t < 5 s) to a
# plateau of 0.5, 0.6, 0.7 (seeds 1-3) at t = 13, 15, 17 s, so the plateaus
# are 0.5/0.6/0.7 (mean 0.600, standard error 0.058) and half the rise is
# reached at 9, 10, 11 s (mean 10, se 0.58). Seed 4 failed (its manifest
# says so, its series plateaus at 5.0): it must not be counted. Fig. 3b has
# no runs: its rows must say "not run". The rows say how many of the
# sweep's seeds they had; a resolved rise without a control, or with a
# control without small spheres that clusters as much, is only "holds in
# part". Then the analysis' numerics against known values (chi^2 and
# Student's t tails, the AO fit, the error of the seed-mean fit from the
# seeds, verdicts that need an error able to tell, plateau caveats, the
# volume conventions of T_dep, the whole report on synthetic results of
# every part), and every repro-*.ini against --list. Needs the built
# vlayer-headless (for --sweep --list) and python3; a few seconds.
set -u
cd "$(dirname "$0")/.." || exit 2
BUILD=${BUILD:-build}
. tests/checks.sh
# check WHAT CMD...: runs CMD, counts WHAT as held when it exits 0
check() { what=$1; shift; "$@" && ok || bad "$what"; }
H=$BUILD/vlayer-headless
command -v python3 >/dev/null 2>&1 || { echo "python3 missing"; exit 1; }
[ -x "$H" ] || { echo "$H missing: build first"; exit 1; }
T=$(mktemp -d "${TMPDIR:-/tmp}/vlayer-repro.XXXXXX") || exit 2
trap 'rm -rf "$T"' EXIT INT TERM
mkdir -p "$T/sweeps"
# (80 s, the synthetic runs' length, whatever the study's file says)
sed -e 's/^seeds = .*/seeds = 1-4/' -e 's/^duration = .*/duration = 80/' \
  presets/sweeps/repro-fig2.ini >"$T/sweeps/repro-fig2.ini"
cp presets/sweeps/repro-fig3b.ini "$T/sweeps/"

# the synthetic task directories, where --list puts them
# and a control without small spheres that clusters exactly as the mixture
sed 's/^seeds = .*/seeds = 1-4/' presets/sweeps/repro-ctrl-nosmall.ini >"$T/sweeps/repro-ctrl-nosmall.ini"
{ "$H" --sweep "$T/sweeps/repro-fig2.ini" --out "$T/runs/fig2" --list &&
  "$H" --sweep "$T/sweeps/repro-ctrl-nosmall.ini" --out "$T/runs/ctrl-nosmall" --list; } >"$T/list" ||
  { echo "--list failed"; exit 1; }
python3 - "$T/list" <<'EOF' || { echo "could not write the synthetic runs"; exit 1; }
import json, os, sys
plateau = {1: 0.5, 2: 0.6, 3: 0.7, 4: 5.0}
ramp_end = {1: 13.0, 2: 15.0, 3: 17.0, 4: 15.0}
f0, ramp_start, dt_s, duration = 0.1, 5.0, 0.05, 80.0
for line in open(sys.argv[1]):
    idx, _, seed, d = line.rstrip("\n").split("\t")
    seed = int(seed)
    os.makedirs(d, exist_ok=True)
    json.dump({"status": "ok" if seed != 4 else "health", "seed": seed, "time": duration,
               "dt": 1e-5, "steps": 8000000}, open(os.path.join(d, "manifest.json"), "w"))
    with open(os.path.join(d, "series.tsv"), "w") as f:
        f.write("# synthetic\n# t_s seg_fraction seg_neighbours\n")
        for i in range(int(duration / dt_s) + 1):
            t = i * dt_s
            x = min(1.0, max(0.0, (t - ramp_start) / (ramp_end[seed] - ramp_start)))
            fr = f0 + (plateau[seed] - f0) * x
            f.write("%.10g %.10g %.10g\n" % (t, fr, 2 * fr))
EOF

python3 bench/reproduce.py --headless "$H" --sweeps "$T/sweeps" --runs "$T/runs" --out "$T/out" \
  --doc "$T/doc.md" --parts "fig2 fig3b" --no-plots >"$T/py.log" 2>&1
check "the analysis runs on the synthetic sweep" test $? = 0
[ -f "$T/out/fig2-seeds.tsv" ] || { cat "$T/py.log"; }

# per seed: plateau and time to half the rise (the running mean reaches the
# half point at the ramp's middle, or one sample, 0.05 s, later)
per_seed() { # seed plateau t_half
  awk -v s="$1" -v p="$2" -v th="$3" '!/^#/ && $1 == s {
      ok = ($3 - p < 1e-9 && p - $3 < 1e-9) && ($5 >= th - 1e-9 && $5 <= th + 0.051); found = 1 }
    END { exit !(found && ok) }' "$T/out/fig2-seeds.tsv"
}
check "seed 1: plateau 0.5, half the rise at 9 s" per_seed 1 0.5 9
check "seed 2: plateau 0.6, half the rise at 10 s" per_seed 2 0.6 10
check "seed 3: plateau 0.7, half the rise at 11 s" per_seed 3 0.7 11
check "the failed seed 4 is left out" sh -c "! awk '!/^#/ && \$1 == 4' '$T/out/fig2-seeds.tsv' | grep -q ."
check "the claim row gives the mean plateau 0.600 ± 0.058 over 3 seeds" grep -q "→ 0.600 ± 0.058, n_LL" "$T/doc.md"
check "the time to half the rise is 10.00-10.05 ± 0.58 s" grep -q "half the rise of f at 10\.0[0-5] ± 0\.58 s" "$T/doc.md"
check "the claim row says it had 3 of the sweep's 4 seeds (partial)" \
  sh -c "grep '^| Segregation' '$T/doc.md' | grep -q '3 of 4 seeds, partial'"
python3 bench/reproduce.py --headless "$H" --sweeps "$T/sweeps" --runs "$T/runs" --out "$T/out2" \
  --doc "$T/doc2.md" --parts "fig2 ctrl-nosmall" --no-plots >"$T/py2.log" 2>&1
check "a control without small spheres that clusters as much: segregation holds only in part, not shown to be depletion" \
  sh -c "grep '^| Segregation' '$T/doc2.md' | grep 'ctrl-nosmall clusters as much: not shown to be depletion' |
    grep -q '| holds in part |'"
check "the claims without runs say not run" \
  sh -c "grep -c '| not run | not run |' '$T/doc.md' | awk '{ exit !(\$1 >= 5) }'"
check "the Fig. 3b section says not run" sh -c "grep -A2 '^## Fig. 3b' '$T/doc.md' | grep -q '^not run'"
check "the segregation row holds only in part without a control (a resolved rise, depletion untested)" \
  sh -c "grep '^| Segregation' '$T/doc.md' | grep 'no control tests that it is depletion' | grep -q '| holds in part |'"
# the analysis' numerics against known values: the chi^2 tail (exp(-x/2) for
# 2 dof; the 5 % points of 1 and 10 dof), the AO fit of an exact AO curve,
# the volumes of the accessible-volume convention
python3 - >"$T/unit.log" 2>&1 <<'EOF2'
import math, sys
sys.dont_write_bytecode = True  # no __pycache__ in the tree
sys.path.insert(0, "bench")
import reproduce as r
bad = []
def near(what, got, want, tol):
    if not (abs(got - want) <= tol):
        bad.append("%s: %r, expected %r" % (what, got, want))
near("chi2_sf(2, 2)", r.chi2_sf(2.0, 2), math.exp(-1), 1e-12)
near("chi2_sf(3.8415, 1)", r.chi2_sf(3.841458820694124, 1), 0.05, 1e-9)
near("chi2_sf(18.307, 10)", r.chi2_sf(18.307038053275146, 10), 0.05, 1e-9)
rl, rs, a = 0.004, 0.0012, 4.0e7
rr = [0.0001 * (i + 0.5) for i in range(150)]
g = [math.exp(a * r.overlap_volume(x, rl, rs)) if x > 2 * rl else 0.0 for x in rr]
fit = r.fit_ao(rr, g, [0.01 * max(v, 1e-9) for v in g], rl, rs)
near("AO fit P/T of an exact AO curve", fit[0], a, 1e-6 * a)
near("its chi2", fit[2], 0.0, 1e-12)
near("a width against itself", r.half_width(rr, g, rl) / r.half_width(rr, r.ao_curve(rr, a, rl, rs), rl), 1.0, 1e-12)
near("a whole sphere in a slab", r.sphere_in_slab(1.0, 0.0, -5.0, 5.0), 4 * math.pi / 3, 1e-12)
near("half a sphere", r.sphere_in_slab(1.0, 0.0, 0.0, 5.0), 2 * math.pi / 3, 1e-12)
sc = {"box": {"lx": 0.1, "ly": 0.1, "gap": 0.0092}, "large": {"radius": rl}, "small": {"radius": rs}}
near("accessible volume without large spheres", r.accessible_volume(sc, 0), 0.01 * (0.0092 - 2 * rs), 1e-18)
near("mean_se of 0.5, 0.6, 0.7", r.mean_se([0.5, 0.6, 0.7])[1], 0.1 / math.sqrt(3), 1e-12)
# T_dep's volume conventions: the slab the small centres reach is the gap
# less one small diameter, times the area: T_dep x h/(h - 2 r_s)
tt = []
for i, td_ in enumerate((1.0e-6, 1.2e-6)):
    t_ = r.Task("-", i + 1, "/nonexistent")
    t_.m = {"scene": sc, "n_large": 0, "T_dep": td_}
    tt.append(t_)
slab, acc, fac = r.tdep_conventions(tt)
near("T_dep with the slab volume", slab[0], 1.1e-6 * 0.0092 / (0.0092 - 2 * rs), 1e-18)
near("T_dep with the slab less no large spheres", acc[0], slab[0], 1e-18)
near("its factor", fac[0], 0.0092 / (0.0092 - 2 * rs), 1e-12)
# resolved from few seeds: Student's t, not 2 sigma (the 5 % points of t for
# 1, 2, 7, 30 dof; the threshold at 8 seeds above 2.4, at 1000 dof near 2)
for dof, tq in ((1, 12.7062047), (2, 4.30265273), (7, 2.36462425), (30, 2.04227246)):
    near("t_two_sided(%g, %d)" % (tq, dof), r.t_two_sided(tq, dof), 0.05, 1e-6)
near("z_needed at 8 seeds", r.z_needed(7), 2.43, 0.01)
near("z_needed at many seeds", r.z_needed(1000), 2.0, 0.01)
near("Welch dof of two equal 8-seed rows", r.welch_dof((0, 1.0, 8), (0, 1.0, 8)), 14, 0)
# a claim "within tol of the model" holds only when its error can tell:
# consistent with a large error is not agreement
if r.verdict_within(0.0, 0.3, 0.2) == "holds":
    bad.append("verdict_within(0 +- 0.3, tol 0.2) holds: a large error must not make agreement")
if r.verdict_within(0.02, 0.02, 0.2) != "holds":
    bad.append("verdict_within(0.02 +- 0.02, tol 0.2) should hold")
if r.verdict_within(0.5, 0.05, 0.2) != "does not":
    bad.append("verdict_within(0.5 +- 0.05, tol 0.2) should say does not")
# the error of P/T of the seed-mean G_LL comes from the seeds: 6 seeds each an
# exact AO curve of P/T a (1 + 0.1 k), k = -1.5 ... 1.5, with tiny per-bin
# errors. The bins of one seed move together, so the fit's own error (bins as
# independent) is ~5x too small; the seed scatter of a is 1.83e6 /m^3.
import json, os, tempfile
td = tempfile.mkdtemp()
ks = [-1.5, -0.9, -0.3, 0.3, 0.9, 1.5]
tasks = []
for i, k in enumerate(ks):
    d = os.path.join(td, "s%d" % i)
    os.makedirs(d)
    ai = a * (1 + 0.1 * k)
    with open(os.path.join(d, "gr.tsv"), "w") as f:
        f.write("# synthetic\n# samples 1, bin 0.0001 m, r_L %.17g m, r_s %.17g m\n# r_m G_LL G_LL_err\n" % (rl, rs))
        for x in rr:
            gx = math.exp(ai * r.overlap_volume(x, rl, rs)) if x > 2 * rl else 0.0
            f.write("%.10g %.10g %.10g\n" % (x, gx, 1e-3 * gx))
    t = r.Task("-", i + 1, d)
    t.m = {"scene": sc, "n_large": 1, "T_dep": None}
    tasks.append(t)
sd_a = math.sqrt(sum((a * 0.1 * k) ** 2 for k in ks) / (len(ks) - 1))
gp = r.gr_part(tasks)
near("P/T of the seed-mean G_LL: its error from the seeds", gp["fit"][1], sd_a / math.sqrt(len(ks)), 0.2 * sd_a / math.sqrt(len(ks)))
# Fig. 2's plateau: 3 seeds whose f rises linearly to the end (never a
# plateau) must be reported not plateaued; a seed that never rises has no
# t_half and is counted
def series_task(name, fn, n_pts=801):
    d = os.path.join(td, name)
    os.makedirs(d)
    with open(os.path.join(d, "series.tsv"), "w") as f:
        f.write("# t_s seg_fraction seg_neighbours T_large_J\n")
        for i in range(n_pts):
            t = 0.1 * i
            f.write("%.10g %.10g %.10g 1e-6\n" % (t, fn(t), 2 * fn(t)))
    return r.Task("-", 1, d)
rising = [series_task("rise%d" % j, lambda t, j=j: 0.1 + (0.004 + 0.001 * j) * t) for j in range(3)]
cl = r.cluster_part(rising)
if not any("not plateaued" in c for c in r.cluster_caveats(cl, "f")):
    bad.append("seeds that rise to the end are not reported as not plateaued: %r" % (cl["f_drift"],))
import random
rng = random.Random(7)  # a fixed noise, so the check is the same every run
noise = [[rng.gauss(0.0, 0.02) for _ in range(801)] for _ in range(3)]
flat = [series_task("flat%d" % j, lambda t, j=j: 0.1 + 0.3 * min(1.0, t / (10.0 + j)) + noise[j][int(round(t * 10))])
        for j in range(3)]
flat.append(series_task("never", lambda t: 0.1))
cl = r.cluster_part(flat)
cav = r.cluster_caveats(cl, "f")
if any("not plateaued" in c for c in cav) or not any("1 of 4 seeds never rose" in c for c in cav):
    bad.append("plateaued seeds with one that never rose: caveats %r" % (cav,))
# matched times: a mixture run twice as long as its control, identical to it
# over the control's span and rising after it, is compared over that span
# (its cut n_LL rise equals the control's); uncut, it would rise more
base = lambda t, j: 0.1 + 0.3 * min(1.0, t / (10.0 + j)) + noise[j][int(round(t * 10)) % 801]
mix = r.cluster_part([series_task("mix%d" % j, lambda t, j=j: base(t, j) + 0.005 * max(0.0, t - 80.0), 1601)
                      for j in range(3)])
ctl = r.cluster_part([series_task("ctl%d" % j, lambda t, j=j: base(t, j)) for j in range(3)])
mcut, ccut, note = r.matched(mix, ctl)
if not (abs(mcut["n_rise"][0] - ctl["n_rise"][0]) < 1e-9 and "first 80 s" in note and ccut is ctl):
    bad.append("matched: cut mixture rise %r against the control's %r, note %r" % (mcut["n_rise"], ctl["n_rise"], note))
if not mix["n_rise"][0] > ctl["n_rise"][0] + 0.3:
    bad.append("the uncut mixture should rise more than its control: %r, %r" % (mix["n_rise"], ctl["n_rise"]))
# the second peak: an AO contact peak plus a Gaussian bump at 2 r_L + 2 r_s
# is found there; the AO peak alone is no second peak (its maximum between
# the flanks above their line is not at r0, its height not above 0)
def peak_of(bump):
    gg = [(math.exp(a * r.overlap_volume(x, rl, rs)) + bump * math.exp(-((x - 2 * rl - 2 * rs) / (0.15 * rs)) ** 2))
          if x > 2 * rl else 0.0 for x in rr]
    dd = os.path.join(td, "pk%g" % bump)
    os.makedirs(dd)
    with open(os.path.join(dd, "gr.tsv"), "w") as f:
        f.write("# r_m G_LL G_LL_err\n")
        for x, gx in zip(rr, gg):
            f.write("%.10g %.10g 0.01\n" % (x, gx))
    t_ = r.Task("-", 1, dd)
    return r.second_peak({"rl": rl, "rs": rs, "tasks": [t_, t_], "r": rr, "G": [(gx, 0.01, 2) for gx in gg],
                          "fit": (a, 0.0, 0.0, 1)})
# the bump's mean over r0 +- 0.3 r_s: 0.5 sqrt(pi) 0.15 / 0.6 erf(2) = 0.22
pk = peak_of(0.5)
if not (abs(pk["r_peak"] - pk["r0"]) <= r.PEAK_HALF_RS * rs and abs(pk["height"][0] - 0.22) < 0.03):
    bad.append("a bump at 2r_L + 2r_s: peak at %r (r0 %r), height %r" % (pk["r_peak"], pk["r0"], pk["height"]))
pk = peak_of(0.0)
if abs(pk["height"][0]) > 0.01:
    bad.append("the AO peak alone: a second peak of height %r" % (pk["height"],))
# the whole report on synthetic results of every part (the study's analysis
# must not fail on a path the sweep above does not reach)
import argparse
def mtask(seed, **kw):
    t_ = r.Task("-", seed, "/nonexistent")
    t_.m = dict({"scene": sc, "n_large": 3, "T_dep": 2e-6, "T_s": 1e-6 * (1 + 0.01 * seed), "T_L": 3e-6,
                 "T_FD": 4e-6 + 1e-7 * seed, "D_L": 1e-5, "P_over_T": 4e7, "G_LL_contact": 5.0}, **kw)
    return t_
for t_ in tasks:
    t_.m.update({"T_dep": 2e-6, "kurtosis_s": 3.02, "kurtosis_L": 3.6})
R = {"fig3b": r.gr_part(tasks), "fig3c": r.gr_part(tasks), "fig3c-small-rs": r.gr_part(tasks), "fig5": r.gr_part(tasks),
     "fig2": r.cluster_part(flat), "ctrl-nosmall": r.cluster_part(rising)}
R["ctrl-nosmall"]["initial_speed"] = 0.1  # as analyse() sets it
R["fig5_peak"] = r.second_peak(R["fig5"])
R["fig4b"] = r.drag_part({"measure.drag_force=0": [mtask(k) for k in (1, 2, 3)],
                          "measure.drag_force=1 mN": [mtask(k, v_term=1e-3 * (1 + 0.01 * k)) for k in (1, 2, 3)],
                          "measure.drag_force=2 mN": [mtask(k, v_term=2e-3 * (1 + 0.01 * k)) for k in (1, 2, 3)]})
R["fig4c"] = []
for rho, tdep in ((0.036, 1e-6), (0.097, 5e-6)):
    ts_ = [mtask(k, T_dep=tdep * (1 + 0.02 * k)) for k in (1, 2, 3)]
    slab_, acc_, fac_ = r.tdep_conventions(ts_)
    R["fig4c"].append({"rho": rho, "T_dep": r.scalar(ts_, "T_dep"), "T_dep_acc": acc_, "T_dep_slab": slab_,
                       "vol_factors": fac_, "T_s": r.scalar(ts_, "T_s"), "T_L": r.scalar(ts_, "T_L"),
                       "T_FD": r.scalar(ts_, "T_FD"), "P_over_T": r.scalar(ts_, "P_over_T"),
                       "G_contact": r.scalar(ts_, "G_LL_contact"), "drift_T_L": (0.0, 0.01, 3), "n": 3})
R["sens"] = []
for part, pt_ in (("sens-gt", "contact.tangential_damping=0.5"), ("sens-gt", "contact.tangential_damping=1"),
                  ("sens-tc", "contact.contact_time=25 us")):
    big = 1.5 if pt_.endswith("25 us") else 1.0
    R["sens"].append({"part": part, "point": pt_, "n": 4, "T_s": (1e-6 * big, 1e-8, 4), "T_L": (3e-6, 1e-8, 4),
                      "G_contact": (5.0, 0.1, 4), "P_over_T": (4e7, 1e6, 4), "n_rise": (1.0, 0.05, 4),
                      "n_t_half": (5.0, 0.5, 4), "f_plateau": (0.5, 0.01, 4)})
R["sens"].append({"part": "sens-mu", "point": "contact.friction=0", "n": 1})
counts = {k: (3, 3, 0, 0, 3, 2) for k in ("fig2", "fig3b", "fig3c", "fig3c-small-rs", "fig4b", "fig4c", "fig5",
                                          "ctrl-nosmall")}
args = argparse.Namespace(quick=False, out=td, doc=os.path.join(td, "doc.md"), commit="x", wall_s=0, jobs="2")
try:
    doc = r.report(args, R, counts)
except Exception as e:
    import traceback
    bad.append("report on every part failed: " + traceback.format_exc().replace("\n", " | ")[-600:])
    doc = ""
for want in ("| 0.036 |", "T_dep a strong function", "t_c (T_s, z", "Second peak: per seed", "× 1.353 for the slab"):
    if doc and want not in doc:
        bad.append("the report on every part lacks %r" % want)
# the study's cost from the joblogs: every process of a task, resumed ones included
os.makedirs(os.path.join(td, "logs"), exist_ok=True)
with open(os.path.join(td, "logs", "fig2.joblog"), "w") as f:
    f.write("Seq\tHost\tStarttime\tJobRuntime\tSend\tReceive\tExitval\tSignal\tCommand\n"
            "1\t:\t1.0\t  10.5\t0\t0\t0\t0\tx --task 0\n2\t:\t2.0\t  20.25\t0\t0\t0\t0\tx --task 0\n")
jl = r.joblog_seconds(os.path.join(td, "logs"), ["fig2", "fig5"])
if jl != {"fig2": 30.75}:
    bad.append("joblog_seconds: %r, not {'fig2': 30.75}" % jl)
import shutil
shutil.rmtree(td, ignore_errors=True)
print("\n".join(bad) if bad else "all near")
sys.exit(1 if bad else 0)
EOF2
rc=$?
check "the analysis' numerics: $(tail -n 3 "$T/unit.log" | tr '\n' ' ')" test "$rc" = 0

# every part of the plan has its sweep file, and each is valid (--list checks
# every key and every grid point's scene) with at least 4 seeds per point
for p in $(python3 bench/reproduce.py --plan | cut -f1); do
  f=presets/sweeps/repro-$p.ini
  n=$("$H" --sweep "$f" --list 2>"$T/stderr" | cut -f3 | sort -u | wc -l)
  [ "$n" -ge 4 ] && ok || bad "$f: --list failed or fewer than 4 seeds: $(head -c 300 "$T/stderr")"
done

echo "$checks checks, $failed failed"
[ "$failed" = 0 ]
