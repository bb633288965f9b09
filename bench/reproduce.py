#!/usr/bin/env python3
"""bench/reproduce.py -- the analysis of `make reproduce` (bench/reproduce.sh).

Reads the task directories of the repro-*.ini sweeps (their manifest.json,
series.tsv, gr.tsv, vdist.tsv, msd.tsv, drag.tsv), averages over the seeds
(mean and standard error of the seed scatter), derives what the paper claims
(cluster plateau and time to half of it, the AO fit of the seed-mean G_LL, the
peak width, v_term against F, T_FD, T_dep in two volume conventions, the
second peak's height) and writes the tables (*.tsv), the gnuplot plots (*.png)
and the report (reproduction.md). A part whose runs are missing is reported
"not run", never filled in.

  python3 bench/reproduce.py --plan
      the parts: name, sweep file, quick duration [s], quick warmup [s]
  python3 bench/reproduce.py --headless BIN --runs DIR --out DIR --doc FILE
      [--quick] [--wall-s S] [--commit C] [--parts "fig2 ..."] [--no-plots]

Standard library only (no numpy), so python3 alone runs it.
"""
import argparse
import configparser
import json
import math
import os
import re
import subprocess
import sys

# ---------------------------------------------------------------- constants
# A difference counts as resolved when it is as improbable under "no
# difference" as Z_RESOLVED Gaussian standard errors (two-sided 4.6 %). The
# errors come from a few seeds (n - 1 degrees of freedom), so the threshold in
# standard errors is Student's t at that probability (z_needed): 2.4 at 8
# seeds, 3.3 at 4, 14 at 2.
Z_RESOLVED = 2.0
# Fewer complete seeds than this at a point: the point is "not run".
MIN_SEEDS = 2
# The random start of a clustering run: the series' mean over its first second.
START_WINDOW_S = 1.0
# The plateau: the series' mean over the last third of the run.
PLATEAU_FRACTION = 1.0 / 3.0
# Centred running mean for the time to half the plateau [s].
SMOOTH_WINDOW_S = 2.0
# Runs whose last samples are this close [s] cover the same span (matched):
# a few sample spacings.
MATCH_TOL_S = 0.1
# The controls of Fig. 2's clustering, in the order they are reported.
CONTROLS = ("ctrl-nosmall", "ctrl-largeonly", "ctrl-frictionless")
# A control whose large spheres' horizontal temperature over the plateau window
# is below this fraction of the mixture's (fig2) has stopped moving: "frozen".
FROZEN_FRACTION = 1e-3
# Time bins of the ensemble-mean series [s].
SERIES_BIN_S = 0.5
# The peak width agrees with the AO form when width/AO - 1 is within this,
# its whole resolved interval for "holds" (verdict_within).
PART_TOLERANCE = 0.2
# |kurtosis - 3| below this: "approximately Gaussian" (the paper's words),
# its whole resolved interval for "holds" (verdict_within).
GAUSS_KURTOSIS_TOL = 0.15
# The second peak (Fig. 5): the peak window is r0 +- PEAK_HALF_RS r_s around
# r0 = 2 r_L + 2 r_s, the baseline the mean of the outer flank from
# FLANK_IN_RS to FLANK_OUT_RS r_s beyond r0 plus the contact peak's AO tail
# (second_peak).
PEAK_HALF_RS = 0.3
FLANK_IN_RS = 0.6
FLANK_OUT_RS = 1.2

# The parts of the study: name, what it is, quick-mode length and warmup [s].
# The full study's lengths and seeds are in the sweep files themselves.
PARTS = [
    ("fig2", "Fig. 2 ensemble", 3.0, 0.0),
    ("fig3b", "Fig. 3b", 2.0, 0.5),
    ("fig3c", "Fig. 3c and 4a", 2.0, 0.5),
    ("fig3c-small-rs", "Fig. 3c, r_s - 60 %", 0.1, 0.03),
    ("fig4b", "Fig. 4b", 2.0, 0.5),
    ("fig4c", "Fig. 4c", 1.5, 0.5),
    ("fig5", "Fig. 5", 1.5, 0.5),
    ("ctrl-nosmall", "control: no small spheres", 3.0, 0.0),
    ("ctrl-largeonly", "control: small replaced by large", 3.0, 0.0),
    ("ctrl-frictionless", "control: frictionless", 3.0, 0.0),
    ("sens-tc", "sensitivity: t_c", 2.0, 0.0),
    ("sens-dt", "sensitivity: dt/t_c", 2.0, 0.0),
    ("sens-gt", "sensitivity: gamma_t/gamma_n", 2.0, 0.0),
    ("sens-history", "sensitivity: history friction", 2.0, 0.0),
    ("sens-mu", "sensitivity: mu", 2.0, 0.0),
    ("sens-muw", "sensitivity: mu_w", 2.0, 0.0),
]


def joblog_seconds(logs, names):
    """Seconds of every process in each part's GNU parallel joblog (LOGS/<part>.joblog):
    a task resumed from its checkpoint has one line per process, so this counts the whole
    cost, where manifest.json's wall_s is the last process's alone."""
    out = {}
    for name in names:
        try:
            with open(os.path.join(logs, name + ".joblog")) as f:
                rows = [line.split("\t") for line in f.read().splitlines()[1:]]
        except OSError:
            continue
        out[name] = sum(float(r[3]) for r in rows if len(r) > 3)
    return out
# The sensitivity scans' reference point (default.ini's own values), as
# `--list` names it in each scan that holds it.
REFERENCE_POINTS = [("sens-gt", "contact.tangential_damping=0.5"), ("sens-mu", "contact.friction=0.2"),
                    ("sens-muw", "contact.friction_wall=0.2"), ("sens-dt", "run.steps_per_contact=10"),
                    ("sens-tc", "contact.contact_time=100 us")]
QUICK_SEEDS = 2  # seeds per point in quick mode (the first of each sweep's list)

NOT_RUN = "not run"
NUMERICS = {}  # (t_c, dt) of the complete runs -> the parts that ran with them


# ------------------------------------------------------------------ helpers
def mean_se(xs):
    """Mean, standard error (sample sd / sqrt(n)) and n of the finite values."""
    v = [x for x in xs if x is not None and isinstance(x, (int, float)) and math.isfinite(x)]
    n = len(v)
    if n == 0:
        return (float("nan"), float("nan"), 0)
    m = sum(v) / n
    if n < 2:
        return (m, float("nan"), n)
    var = sum((x - m) ** 2 for x in v) / (n - 1)
    return (m, math.sqrt(var / n), n)


def jackknife(values_fn, n):
    """Estimate and jackknife standard error of values_fn(excluded index or None)."""
    full = values_fn(None)
    if n < 2 or full is None or not math.isfinite(full):
        return (full if full is not None else float("nan"), float("nan"))
    loo = [values_fn(i) for i in range(n)]
    loo = [x for x in loo if x is not None and math.isfinite(x)]
    if len(loo) < 2:
        return (full, float("nan"))
    m = sum(loo) / len(loo)
    k = len(loo)
    return (full, math.sqrt((k - 1) / k * sum((x - m) ** 2 for x in loo)))


def fin(x):
    return x is not None and isinstance(x, (int, float)) and math.isfinite(x)


def t_two_sided(t, dof):
    """P(|T| > t) for Student's t with an integer dof >= 1 (closed forms,
    Abramowitz and Stegun 26.7.3-4)."""
    th = math.atan(abs(t) / math.sqrt(dof))
    c2, sn = math.cos(th) ** 2, math.sin(th)
    if dof % 2 == 1:
        term, acc = math.cos(th), 0.0
        for k in range(1, (dof - 1) // 2 + 1):  # cos, 2/3 cos^3, ...
            acc += term
            term *= c2 * (2 * k) / (2 * k + 1)
        a = 2 / math.pi * (th + sn * acc) if dof > 1 else 2 * th / math.pi
    else:
        term, acc = 1.0, 0.0
        for k in range(1, dof // 2 + 1):  # 1, 1/2 cos^2, 3/8 cos^4, ...
            acc += term
            term *= c2 * (2 * k - 1) / (2 * k)
        a = sn * acc
    return max(0.0, 1.0 - a)


def z_needed(dof):
    """How many standard errors resolve a difference whose error has dof
    degrees of freedom: the t with the two-sided tail of Z_RESOLVED Gaussian
    standard errors (Z_RESOLVED itself for an unknown dof)."""
    if not fin(dof):
        return Z_RESOLVED
    dof = int(dof)
    if dof < 1:
        return float("inf")
    p = math.erfc(Z_RESOLVED / math.sqrt(2))
    lo, hi = 0.0, 1e4
    for _ in range(200):  # bisection: t_two_sided falls with t
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if t_two_sided(mid, dof) > p else (lo, mid)
    return hi


def welch_dof(a, b):
    """Welch-Satterthwaite degrees of freedom of the difference of two
    (mean, se, n) over seeds, floored (the conservative side)."""
    va, vb = a[1] ** 2, b[1] ** 2
    if not (fin(va) and fin(vb)) or a[2] < 2 or b[2] < 2 or va + vb <= 0:
        return float("nan")
    return math.floor((va + vb) ** 2 / (va * va / (a[2] - 1) + vb * vb / (b[2] - 1)))


def fmt(m, se=None, unit=""):
    """'m ± se' with se to 2 significant digits and m to the same place."""
    if not fin(m):
        return "n/a"
    u = (" " + unit) if unit else ""
    if se is None or not fin(se) or se <= 0:
        return ("%.4g" % m) + u
    scale = max(abs(m), se)
    e = int(math.floor(math.log10(scale))) if scale > 0 else 0
    if e < -2 or e > 3:
        f = 10.0 ** e
        digits = max(0, e - int(math.floor(math.log10(se))) + 1)
        return "(%.*f ± %.*f)e%+03d%s" % (digits, m / f, digits, se / f, e, u)
    digits = max(0, 1 - int(math.floor(math.log10(se))))
    return "%.*f ± %.*f%s" % (digits, m, digits, se, u)


def fmt_ms(t):
    return fmt(t[0], t[1])


def chi2_sf(x, k):
    """P(chi^2_k > x): the regularised upper incomplete gamma Q(k/2, x/2)."""
    if not fin(x) or k <= 0:
        return float("nan")
    a, z = 0.5 * k, 0.5 * x
    if z <= 0:
        return 1.0
    if z < a + 1:  # series for P, then Q = 1 - P
        term = 1.0 / a
        s = term
        n = 1
        while abs(term) > 1e-15 * abs(s) and n < 10000:
            term *= z / (a + n)
            s += term
            n += 1
        return max(0.0, 1.0 - s * math.exp(-z + a * math.log(z) - math.lgamma(a)))
    # continued fraction for Q (Lentz)
    tiny = 1e-300
    b = z + 1 - a
    c = 1 / tiny
    d = 1 / b
    h = d
    for i in range(1, 10000):
        an = -i * (i - a)
        b += 2
        d = an * d + b
        d = tiny if abs(d) < tiny else d
        c = b + an / c
        c = tiny if abs(c) < tiny else c
        d = 1 / d
        delta = d * c
        h *= delta
        if abs(delta - 1) < 1e-15:
            break
    return math.exp(-z + a * math.log(z) - math.lgamma(a)) * h


def read_table(path):
    """Columns of a vlayer .tsv (names on the last '#' line) and its '#' lines."""
    names, rows, meta = None, [], []
    with open(path) as f:
        for line in f:
            if line.startswith("#"):
                meta.append(line[1:].strip())
                names = line[1:].split()
                continue
            if not line.strip():
                continue
            rows.append([float(x) for x in line.split()])
    cols = {}
    if names:
        for i, n in enumerate(names):
            cols[n] = [r[i] if i < len(r) else float("nan") for r in rows]
    return cols, meta


def overlap_volume(r, rl, rs):
    """V_ov(r) of the AO potential [m^3] (positive; 0 beyond 2(r_L + r_s))."""
    R = rl + rs
    if r >= 2 * R:
        return 0.0
    return 4 * math.pi / 3 * R ** 3 * (1 - 3 * r / (4 * R) + r ** 3 / (16 * R ** 3))


def sphere_in_slab(R, zc, z1, z2):
    """Volume of the sphere (radius R, centre height zc) between z1 and z2."""
    a = max(-R, z1 - zc)
    b = min(R, z2 - zc)
    if b <= a:
        return 0.0
    F = lambda z: R * R * z - z ** 3 / 3
    return math.pi * (F(b) - F(a))


def accessible_volume(scene, n_large):
    """The volume the small spheres' centres can reach [m^3]: the slab
    r_s < z < h - r_s less the large spheres' exclusion spheres (radius
    r_L + r_s) within it, a large sphere's centre taken at mid-gap (its range
    r_L..h - r_L changes this by < 1 % at the presets' sizes)."""
    lx, ly, h = scene["box"]["lx"], scene["box"]["ly"], scene["box"]["gap"]
    rl, rs = scene["large"]["radius"], scene["small"]["radius"]
    slab = lx * ly * (h - 2 * rs)
    excl = sphere_in_slab(rl + rs, h / 2, rs, h - rs)
    return slab - n_large * excl


def tdep_conventions(ts):
    """T_dep of each task rescaled from the box volume to (a) the slab the small
    spheres' centres reach, r_s < z < h - r_s (the gap less one small diameter,
    times the area), and (b) that slab less the large spheres' exclusion
    spheres: mean and se over seeds of each, and the factors V_box/V of the
    first task."""
    slab, acc, fac = [], [], None
    for t in ts:
        b = t.m["scene"]["box"]
        vb = b["lx"] * b["ly"] * b["gap"]
        vs = b["lx"] * b["ly"] * (b["gap"] - 2 * t.m["scene"]["small"]["radius"])
        va = accessible_volume(t.m["scene"], t.m["n_large"])
        fac = fac or (vb / vs, vb / va)
        ok = fin(t.m.get("T_dep"))
        slab.append(t.m["T_dep"] * vb / vs if ok else None)
        acc.append(t.m["T_dep"] * vb / va if ok else None)
    return mean_se(slab), mean_se(acc), fac


# ------------------------------------------------------------------- tasks
class Task:
    def __init__(self, point, seed, directory):
        self.point, self.seed, self.dir = point, seed, directory
        self.m = None
        self.status = "missing"


def sweep_duration(path):
    cp = configparser.ConfigParser(inline_comment_prefixes=(";", "#"))
    cp.optionxform = str
    cp.read(path)
    return float(cp.get("sweep", "duration").split()[0])


def list_tasks(headless, sweep, out, duration, quick):
    """Task list from `--sweep FILE --list`, each with its manifest when complete
    (status ok and the run's full length)."""
    cmd = [headless, "--sweep", sweep, "--list"] + (["--out", out] if out else [])
    res = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if res.returncode != 0:
        raise SystemExit("reproduce.py: %s: %s" % (" ".join(cmd), res.stderr.strip()))
    tasks = []
    seeds_seen = []
    for line in res.stdout.splitlines():
        f = line.split("\t")
        if len(f) < 4:
            continue
        t = Task(f[1], int(f[2]), f[3])
        if t.seed not in seeds_seen:
            seeds_seen.append(t.seed)
        tasks.append(t)
    if quick:
        keep = seeds_seen[:QUICK_SEEDS]
        tasks = [t for t in tasks if t.seed in keep]
    for t in tasks:
        p = os.path.join(t.dir, "manifest.json")
        if not os.path.exists(p):
            continue
        try:
            m = json.load(open(p))
        except (OSError, ValueError):
            t.status = "failed"
            continue
        if m.get("status") != "ok":
            t.status = "failed"
        elif m.get("time", 0) < duration - 1.5 * m.get("dt", 0):
            t.status = "partial"
        else:
            t.status, t.m = "done", m
    return tasks


def points_of(tasks):
    """{point: [done tasks]} in file order."""
    out = {}
    for t in tasks:
        out.setdefault(t.point, [])
        if t.status == "done":
            out[t.point].append(t)
    return out


def point_value(point):
    """The numeric value of a one-key point 'key=value' (units mN, us stripped)."""
    if point == "-":
        return None
    v = point.split("=", 1)[1]
    mnum = re.match(r"^([-+0-9.eE]+)\s*(mN|us|)$", v.strip())
    if not mnum:
        return v
    x = float(mnum.group(1))
    return x * {"mN": 1e-3, "us": 1e-6, "": 1.0}[mnum.group(2)]


def scalar(tasks, key):
    return mean_se([t.m.get(key) for t in tasks])


# ---------------------------------------------------------------- clustering
def cluster_stats(t, y):
    """Start, plateau, drift over the plateau window and time to half the rise
    of one clustering series y(t)."""
    if len(t) < 4:
        return None
    t0, t1 = t[0], t[-1]
    start = [v for s, v in zip(t, y) if s < t0 + START_WINDOW_S]
    plat_from = t1 - PLATEAU_FRACTION * (t1 - t0)
    plat = [(s, v) for s, v in zip(t, y) if s >= plat_from]
    if not start or len(plat) < 2:
        return None
    y0 = sum(start) / len(start)
    yp = sum(v for _, v in plat) / len(plat)
    # least-squares slope over the plateau window, times its length
    ms = sum(s for s, _ in plat) / len(plat)
    sxx = sum((s - ms) ** 2 for s, _ in plat)
    slope = sum((s - ms) * (v - yp) for s, v in plat) / sxx if sxx > 0 else float("nan")
    drift = slope * (t1 - plat_from)
    thalf = None
    if yp > y0:
        target = y0 + 0.5 * (yp - y0)
        lo = hi = 0
        acc = 0.0
        n = len(t)
        for i in range(n):  # centred running mean, two pointers
            while hi < n and t[hi] <= t[i] + SMOOTH_WINDOW_S / 2:
                acc += y[hi]
                hi += 1
            while t[lo] < t[i] - SMOOTH_WINDOW_S / 2:
                acc -= y[lo]
                lo += 1
            if acc / (hi - lo) >= target:
                thalf = t[i] - t0
                break
    return {"start": y0, "plateau": yp, "drift": drift, "t_half": thalf}


def cluster_part(tasks, t_max=None):
    """Per-seed cluster statistics of f and n_LL, their means, and the
    ensemble series on SERIES_BIN_S bins; with t_max, of the series up to
    t_max [s] only (a control's length: the mixture compared at matched
    times). "t_end" is the shortest series' last time [s]."""
    per = []
    tlp = []  # T_L over the plateau window, per seed
    bins = {}
    ends = []
    for t in tasks:
        p = os.path.join(t.dir, "series.tsv")
        if not os.path.exists(p):
            continue
        c, _ = read_table(p)
        if t_max is not None:
            keep = sum(1 for s_ in c.get("t_s", []) if s_ <= t_max)
            c = {k: v[:keep] for k, v in c.items()}
        ts, f, n = c.get("t_s", []), c.get("seg_fraction", []), c.get("seg_neighbours", [])
        if ts:
            ends.append(ts[-1])
        sf, sn = cluster_stats(ts, f), cluster_stats(ts, n)
        if sf and sn:
            per.append((t.seed, sf, sn))
            tl = c.get("T_large_J", [])
            cut = ts[-1] - PLATEAU_FRACTION * (ts[-1] - ts[0])
            late = [v for s_, v in zip(ts, tl) if s_ >= cut and fin(v)]
            tlp.append(sum(late) / len(late) if late else None)
        seedbins = {}
        for s, a, b in zip(ts, f, n):
            k = int(s / SERIES_BIN_S)
            seedbins.setdefault(k, []).append((a, b))
        for k, v in seedbins.items():
            bins.setdefault(k, []).append((sum(a for a, _ in v) / len(v), sum(b for _, b in v) / len(v)))
    series = []
    for k in sorted(bins):
        fm = mean_se([a for a, _ in bins[k]])
        nm = mean_se([b for _, b in bins[k]])
        series.append(((k + 0.5) * SERIES_BIN_S, fm, nm))
    res = {"n": len(per), "per_seed": per, "series": series, "T_L_plateau": mean_se(tlp),
           "t_end": min(ends) if ends else float("nan"), "tasks": tasks}
    for name, idx in (("f", 1), ("n", 2)):
        for q in ("start", "plateau", "drift"):
            res[name + "_" + q] = mean_se([p[idx][q] for p in per])
        th = [p[idx]["t_half"] for p in per]
        res[name + "_t_half"] = mean_se(th)
        res[name + "_t_half_missing"] = sum(1 for x in th if x is None)
        # the rise, start to plateau, per seed
        res[name + "_rise"] = mean_se([p[idx]["plateau"] - p[idx]["start"] for p in per])
    return res


def cluster_caveats(cl, q):
    """What limits the plateau and t_half of series q ("f" or "n_LL" as "n"):
    a drift of the plateau window resolved above 0 over the seeds (the runs
    have not plateaued: plateau and t_half are then lower bounds), and the
    seeds that never rose (no t_half; the mean is over the others)."""
    out = []
    d = cl[q + "_drift"]
    if fin(d[0]) and fin(d[1]) and d[0] > z_needed(d[2] - 1) * d[1]:
        out.append("not plateaued: the last third still rises by %s, so the plateau and t_half are lower bounds"
                   % fmt_ms(d))
    k = cl[q + "_t_half_missing"]
    if k:
        out.append("%d of %d seeds never rose, t_half is over the other %d" % (k, cl["n"], cl["n"] - k))
    return out


def write_cluster_tables(outdir, name, cl):
    with open(os.path.join(outdir, name + "-series.tsv"), "w") as f:
        f.write("# %s: largest-cluster fraction f and mean L-L neighbours n_LL from the random start,\n"
                "# mean and standard error over %d seeds in %.2g s bins\n" % (name, cl["n"], SERIES_BIN_S))
        f.write("# t_s f f_se n_LL n_LL_se n_seeds\n")
        for t, fm, nm in cl["series"]:
            f.write("%.6g %.6g %.6g %.6g %.6g %d\n" % (t, fm[0], fm[1], nm[0], nm[1], fm[2]))
    with open(os.path.join(outdir, name + "-seeds.tsv"), "w") as f:
        f.write("# %s per seed: start (first %.3g s), plateau (last %.3g of the run), drift over the\n"
                "# plateau window, time from the start to half the rise (centred %.3g s running mean)\n"
                % (name, START_WINDOW_S, PLATEAU_FRACTION, SMOOTH_WINDOW_S))
        f.write("# seed f_start f_plateau f_drift f_t_half_s n_start n_plateau n_drift n_t_half_s\n")
        for seed, sf, sn in cl["per_seed"]:
            g = lambda x: "nan" if x is None else "%.6g" % x
            f.write("%d %s %s %s %s %s %s %s %s\n" % (seed, g(sf["start"]), g(sf["plateau"]), g(sf["drift"]),
                    g(sf["t_half"]), g(sn["start"]), g(sn["plateau"]), g(sn["drift"]), g(sn["t_half"])))


def halves(tasks, col):
    """Stationarity: per seed, the mean of a series column over the second half
    of the sampled run less that over the first half, relative to the whole
    mean; mean and se over seeds (resolved from 0: still drifting)."""
    d = []
    for t in tasks:
        p = os.path.join(t.dir, "series.tsv")
        if not os.path.exists(p):
            continue
        c, _ = read_table(p)
        y = [v for v in c.get(col, []) if fin(v)]
        if len(y) < 4:
            continue
        h = len(y) // 2
        a, b = sum(y[:h]) / h, sum(y[h:]) / (len(y) - h)
        m = (a + b) / 2
        if m != 0:
            d.append((b - a) / m)
    return mean_se(d)


# ---------------------------------------------------------------------- G(r)
def gr_of(task):
    p = os.path.join(task.dir, "gr.tsv")
    if not os.path.exists(p):
        return None
    c, meta = read_table(p)
    info = {}
    for line in meta:
        for k in ("r_L", "r_s"):
            mm = re.search(r"\b%s ([0-9.eE+-]+) m" % k, line)
            if mm:
                info[k] = float(mm.group(1))
    return c, info


def fit_ao(r, g, se, rl, rs):
    """ln G = a V_ov over 2 r_L < r < 2 r_L + 2 r_s, weighted by the seed
    errors: (a, err, chi2, dof)."""
    sxx = sxy = 0.0
    pts = []
    for ri, gi, ei in zip(r, g, se):
        if 2 * rl < ri < 2 * rl + 2 * rs and gi > 0 and fin(ei) and ei > 0:
            x = overlap_volume(ri, rl, rs)
            y = math.log(gi)
            w = (gi / ei) ** 2
            pts.append((x, y, w))
            sxx += w * x * x
            sxy += w * x * y
    if len(pts) < 2 or sxx <= 0:
        return None
    a = sxy / sxx
    chi2 = sum(w * (y - a * x) ** 2 for x, y, w in pts)
    return (a, 1 / math.sqrt(sxx), chi2, len(pts) - 1)


def half_width(r, g, rl):
    """Distance beyond contact 2 r_L at which G first falls to half its excess
    at contact (linear between bins)."""
    idx = [i for i, ri in enumerate(r) if ri > 2 * rl]
    if not idx:
        return None
    i0 = idx[0]
    gc = g[i0]
    if not fin(gc) or gc <= 1:
        return None
    target = 1 + 0.5 * (gc - 1)
    for i in idx[1:]:
        if g[i] <= target:
            g1, g2 = g[i - 1], g[i]
            frac = (g1 - target) / (g1 - g2) if g1 != g2 else 0
            return r[i - 1] + frac * (r[i] - r[i - 1]) - 2 * rl
    return None


def ao_curve(r, a, rl, rs):
    return [math.exp(a * overlap_volume(ri, rl, rs)) if ri > 2 * rl else float("nan") for ri in r]


def gr_part(tasks):
    """Seed-mean G_LL with its errors, the AO fit on it, the peak width against
    the fit's (jackknife over seeds), and the manifests' P/T, T_dep."""
    grs = []
    for t in tasks:
        g = gr_of(t)
        if g and "G_LL" in g[0]:
            grs.append((t, g[0], g[1]))
    if len(grs) < MIN_SEEDS:
        return None
    r = grs[0][1]["r_m"]
    rl, rs = grs[0][2]["r_L"], grs[0][2]["r_s"]
    nb = len(r)

    def seed_mean(sub):
        """Per bin: the mean over the seeds and its error, the larger of the
        seed scatter's and that of the runs' own errors (few seeds can give a
        bin a scatter near 0 by chance, and the fit would then follow it)."""
        out = []
        for i in range(nb):
            m, se, n = mean_se([g[1]["G_LL"][i] for g in sub])
            own = [g[1]["G_LL_err"][i] for g in sub if "G_LL_err" in g[1] and fin(g[1]["G_LL_err"][i])]
            own_se = math.sqrt(sum(e * e for e in own)) / len(own) if own else float("nan")
            e = max(x for x in (se, own_se) if fin(x)) if (fin(se) or fin(own_se)) else float("nan")
            out.append((m, e, n))
        return out
    G = seed_mean(grs)
    gm = [x[0] for x in G]
    ge = [x[1] for x in G]
    fit = fit_ao(r, gm, ge, rl, rs)

    def width_ratio(excl):
        sub = [g for i, g in enumerate(grs) if i != excl]
        m = seed_mean(sub)
        f = fit_ao(r, [x[0] for x in m], [x[1] for x in m], rl, rs)
        if not f:
            return None
        ws = half_width(r, [x[0] for x in m], rl)
        wa = half_width(r, ao_curve(r, f[0], rl, rs), rl)
        return ws / wa if ws and wa else None

    def fit_pt(excl):
        sub = [g for i, g in enumerate(grs) if i != excl]
        m = seed_mean(sub)
        f = fit_ao(r, [x[0] for x in m], [x[1] for x in m], rl, rs)
        return f[0] if f else None

    wr = jackknife(width_ratio, len(grs))
    # The fit's own error takes the bins as independent; the bins of one seed
    # move together (a cluster raises all of them), so the error of P/T of the
    # seed-mean G comes from the seeds: a jackknife, as for the width.
    pt_jk = jackknife(fit_pt, len(grs))
    if fit:
        fit = (fit[0], pt_jk[1], fit[2], fit[3], fit[1])  # (P/T, its seed error, chi2, dof, fit's own error)
    ws = half_width(r, gm, rl)
    wa = half_width(r, ao_curve(r, fit[0], rl, rs), rl) if fit else None
    ts = [t for t, _, _ in grs]
    tslab, tacc, vfac = tdep_conventions(ts)
    return {"T_dep_slab": tslab, "vol_factors": vfac,
        "n": len(grs), "r": r, "G": G, "rl": rl, "rs": rs, "fit": fit,
        "width_sim": ws, "width_ao": wa, "width_ratio": wr,
        "P_over_T": scalar(ts, "P_over_T"), "chi2_seed": scalar(ts, "fit_chi2_dof"),
        "G_contact": scalar(ts, "G_LL_contact"), "T_dep": scalar(ts, "T_dep"),
        "T_dep_acc": tacc, "T_s": scalar(ts, "T_s"), "T_L": scalar(ts, "T_L"),
        "kurtosis_s": scalar(ts, "kurtosis_s"), "kurtosis_L": scalar(ts, "kurtosis_L"),
        "flagged_PT": sum(1 for t in ts if t.m.get("P_over_T_err_lower_bound")),
        "drift_T_L": halves(ts, "T_large_J"), "drift_T_s": halves(ts, "T_small_J"),
        "drift_f": halves(ts, "seg_fraction"),
        "tasks": ts,
    }


def write_gr_table(outdir, name, g):
    a = g["fit"][0] if g["fit"] else float("nan")
    with open(os.path.join(outdir, name + "-gr.tsv"), "w") as f:
        f.write("# %s: G_LL(r), mean over %d seeds and its error (the larger of the seed scatter's and the runs' own);\n"
                "# AO fit exp(V_ov P/T) of the mean\n"
                "# P/T %.6g 1/m^3, r_L %.6g m, r_s %.6g m\n" % (name, g["n"], a, g["rl"], g["rs"]))
        f.write("# r_m G_LL G_LL_se G_AO\n")
        ao = ao_curve(g["r"], a, g["rl"], g["rs"]) if g["fit"] else [float("nan")] * len(g["r"])
        for ri, (m, se, _), c in zip(g["r"], g["G"], ao):
            f.write("%.6g %.6g %.6g %.6g\n" % (ri, m, se, c))


def second_peak(g):
    """Height of G at r0 = 2 r_L + 2 r_s above the local baseline, per seed,
    then mean and standard error over seeds. The baseline is the level of the
    outer flank (FLANK_IN_RS..FLANK_OUT_RS r_s beyond r0) plus the contact
    peak's tail, G_AO(r) - 1 with the seed-mean fit's P/T (0 from r0 on): the
    inner side of r0 lies on that tail, so a flank there would raise the
    baseline by the contact peak and hide a second one."""
    rl, rs = g["rl"], g["rs"]
    r0 = 2 * rl + 2 * rs
    a = g["fit"][0] if g.get("fit") else 0.0
    tail = lambda ri: math.exp(a * overlap_volume(ri, rl, rs)) - 1 if ri > 2 * rl else 0.0
    hs = []
    for t in g["tasks"]:
        c, _ = read_table(os.path.join(t.dir, "gr.tsv"))
        r, G = c["r_m"], c["G_LL"]
        win = [gi - tail(ri) for ri, gi in zip(r, G) if abs(ri - r0) <= PEAK_HALF_RS * rs]
        fl = [gi for ri, gi in zip(r, G) if FLANK_IN_RS * rs <= ri - r0 <= FLANK_OUT_RS * rs]
        if win and fl:
            hs.append(sum(win) / len(win) - sum(fl) / len(fl))
    # where the seed-mean G less the contact peak's tail peaks within the inner
    # edge of the outer flank on either side of r0
    mid = [(m - tail(ri), ri) for ri, (m, _, _) in zip(g["r"], g["G"])
           if abs(ri - r0) < FLANK_IN_RS * rs and fin(m)]
    rpk = max(mid)[1] if mid else float("nan")
    return {"height": mean_se(hs), "r0": r0, "r_peak": rpk}


# ----------------------------------------------------------------- drag
def table_mean(tasks, fname, xcol, ycol):
    rows = {}
    for t in tasks:
        p = os.path.join(t.dir, fname)
        if not os.path.exists(p):
            continue
        c, _ = read_table(p)
        for x, y in zip(c.get(xcol, []), c.get(ycol, [])):
            rows.setdefault(x, []).append(y)
    return [(x, mean_se(v)) for x, v in sorted(rows.items())]


def drag_part(points):
    """D from the unforced sphere, v_term per force, the fit v = F / k_drag
    through the origin and T_FD."""
    d0 = None
    forces = []
    for pt, ts in points.items():
        F = point_value(pt)
        if len(ts) < MIN_SEEDS or F is None:
            continue
        if F == 0:
            d0 = scalar(ts, "D_L")
            d0_tasks = ts
        else:
            forces.append((F, scalar(ts, "v_term"), ts))
    if d0 is None and not forces:
        return None
    fit = None
    pts = [(F, v) for F, v, _ in forces if fin(v[0]) and fin(v[1]) and v[1] > 0]
    if len(pts) >= 2:
        sxx = sum(F * F / v[1] ** 2 for F, v in pts)
        sxy = sum(F * v[0] / v[1] ** 2 for F, v in pts)
        b = sxy / sxx
        chi2 = sum((v[0] - b * F) ** 2 / v[1] ** 2 for F, v in pts)
        dof = len(pts) - 1
        fit = (b, 1 / math.sqrt(sxx), chi2, dof, chi2_sf(chi2, dof))
    rows = []
    for F, v, ts in forces:
        tfd = (float("nan"), float("nan"))
        if d0 and fin(d0[0]) and fin(v[0]) and v[0] != 0:
            T = d0[0] * F / v[0]
            rel = math.sqrt((d0[1] / d0[0]) ** 2 + (v[1] / v[0]) ** 2) if fin(d0[1]) else float("nan")
            tfd = (T, abs(T) * rel)
        rows.append({"F": F, "v": v, "n": v[2], "T_FD": tfd, "T_L": scalar(ts, "T_L"),
                     "T_s": scalar(ts, "T_s")})
    tfit = (float("nan"), float("nan"))
    if fit and d0 and fin(d0[0]) and fit[0] != 0:
        T = d0[0] / fit[0]
        tfit = (T, abs(T) * math.sqrt((d0[1] / d0[0]) ** 2 + (fit[1] / fit[0]) ** 2))
    res = {"D0": d0, "rows": rows, "fit": fit, "T_FD_fit": tfit,
           "T_L0": scalar(d0_tasks, "T_L") if d0 else None,
           "T_s0": scalar(d0_tasks, "T_s") if d0 else None,
           "v0": scalar(d0_tasks, "v_term") if d0 else None}
    res["msd"] = table_mean(d0_tasks, "msd.tsv", "tau_s", "msd_m2") if d0 else []
    res["drift"] = {F: table_mean(ts, "drag.tsv", "tau_s", "drift_m") for F, _, ts in forces}
    return res


# ------------------------------------------------------------------- verdict
UNDECIDED = "undecided (no error: too few seeds)"


def verdict(ok, part, err=0.0):
    """The claim's verdict; err is the deciding number's error (NaN: undecided)."""
    if not fin(err):
        return UNDECIDED
    return "holds" if ok else ("holds in part" if part else "does not")


def verdict_within(dev, err, tol, dof=float("nan")):
    """The verdict on 'the number is within tol of the model', dev its distance
    from the model: holds when the whole +- Z_RESOLVED err interval lies within
    tol, does not when it lies wholly beyond, holds in part when the value is
    within tol but its interval is not, undecided otherwise (or without an
    error). Consistency with a large error is not agreement."""
    if not (fin(dev) and fin(err)):
        return UNDECIDED
    d, z = abs(dev), z_needed(dof)
    if d + z * err <= tol:
        return "holds"
    if d - z * err > tol:
        return "does not"
    return "holds in part" if d <= tol else "undecided (the error spans the tolerance)"


def seeds_of(counts, name, n):
    """'n of N seeds' of a part's point, and ', partial' when seeds are missing."""
    N = counts.get(name, (0, 0, 0, 0, 0))[4]
    return "%d of %d seeds%s" % (n, N, ", partial" if n < N else "")


SCAN_LABELS = (("sens-tc", "t_c"), ("sens-dt", "dt/t_c"), ("sens-gt", "γ_t/γ_n"), ("sens-history", "history friction"),
               ("sens-mu", "μ"), ("sens-muw", "μ_w"))
SENS_NAMES = {"T_s": "T_s", "T_L": "T_L", "G_contact": "G_LL contact", "P_over_T": "P/T", "n_rise": "n_LL rise"}


def sens_base(R):
    """The sensitivity scans' reference row: the first found of
    REFERENCE_POINTS (the same scene and seeds in each scan that holds it)."""
    for part, point in REFERENCE_POINTS:
        for s in R.get("sens", []):
            if s["part"] == part and s["point"] == point and "T_s" in s:
                return s
    return None


def depends(R, keys, also):
    """Which of the open model choices a claim's numbers depend on, from the
    sensitivity scans: the scans with a row resolved from the reference row in
    one of keys (the largest |z| given), those without, then what the scans
    do not cover (also)."""
    base = sens_base(R)
    if base is None:
        return "scans not run; " + also
    hit, flat = [], []
    for part, label in SCAN_LABELS:
        best = None
        for s in R["sens"]:
            if s["part"] != part or "T_s" not in s or s is base:
                continue
            for k in keys:
                z = z_of(s[k], base[k])
                if fin(z) and abs(z) > z_needed(welch_dof(s[k], base[k])) and (best is None or abs(z) > abs(best[1])):
                    best = (k, z)
        if best:
            hit.append("%s (%s, z %.1f)" % (label, SENS_NAMES[best[0]], best[1]))
        elif any(s["part"] == part and "T_s" in s for s in R["sens"]):
            flat.append(label)
    out = "resolved in the default.ini scans: " + (", ".join(hit) if hit else "none")
    if flat:
        out += "; not resolved: " + ", ".join(flat)
    return out + "; " + also


def drifting(t):
    """True when a drift (mean, se, n) is resolved from 0."""
    return bool(t) and fin(t[0]) and fin(t[1]) and abs(t[0]) > z_needed(t[2] - 1) * t[1]


def drift_txt(t):
    """A relative drift (mean, se, n) and whether it is resolved from 0."""
    return fmt_ms(t) + (" (resolved: still drifting)" if drifting(t) else "")


def still_changing(g):
    """A note when a G(r) part's layer was not stationary over its samples:
    its cluster fraction or T_L resolved from 0 between the halves."""
    return ", ".join("%s %+.0f ± %.0f %%" % (name, 100 * g[key][0], 100 * g[key][1])
                     for key, name in (("drift_f", "cluster fraction"), ("drift_T_L", "T_L"))
                     if drifting(g.get(key)))


def matched(mix, ctrl):
    """The mixture's and the control's cluster statistics over their common
    time span (the longer run is cut, so both plateau windows are the last
    third of the same span), and a note saying so when one was cut."""
    if not (fin(ctrl["t_end"]) and fin(mix["t_end"])) or abs(ctrl["t_end"] - mix["t_end"]) <= MATCH_TOL_S:
        return mix, ctrl, ""
    span = min(ctrl["t_end"], mix["t_end"])
    cut = lambda r: r if r["t_end"] <= span + MATCH_TOL_S else cluster_part(r["tasks"], t_max=span)
    return cut(mix), cut(ctrl), " (both over their first %.0f s)" % span


def frozen(ctrl, mix):
    """True when a control's large spheres have stopped moving horizontally."""
    a, b = ctrl["T_L_plateau"][0], mix["T_L_plateau"][0]
    return fin(a) and fin(b) and a < FROZEN_FRACTION * b


def z_of(a, b):
    """(a - b) in units of the combined standard error."""
    if not (fin(a[0]) and fin(b[0]) and fin(a[1]) and fin(b[1])):
        return float("nan")
    s = math.sqrt(a[1] ** 2 + b[1] ** 2)
    return (a[0] - b[0]) / s if s > 0 else float("nan")


# ------------------------------------------------------------------- plots
def gnuplot(script, outdir, log):
    try:
        res = subprocess.run(["gnuplot"], input=script, text=True, cwd=outdir,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    except FileNotFoundError:
        log.append("gnuplot not found: no plots")
        return
    if res.returncode != 0:
        log.append("gnuplot: " + res.stderr.strip()[-300:])


PNG = 'set terminal pngcairo size 900,600 font ",12"\n'


def plots(outdir, have, R, log):
    """One PNG per figure whose tables were written (the tables are in outdir)."""
    ex = lambda n: os.path.exists(os.path.join(outdir, n))
    if ex("fig2-series.tsv"):
        s = PNG + 'set output "fig2-clusters.png"\nset xlabel "t [s] from the random start"\n' \
            'set ylabel "largest-cluster fraction f"; set y2label "mean n_{LL}"; set ytics nomirror; set y2tics\n' \
            'set key top left\nset title "Fig. 2: clustering, mean and standard error over seeds"\n'
        curves = []
        for n, col in (("fig2", "red"), ("ctrl-nosmall", "blue"), ("ctrl-largeonly", "dark-green"),
                       ("ctrl-frictionless", "orange")):
            if ex(n + "-series.tsv"):
                curves.append('"%s-series.tsv" u 1:2:3 w yerrorlines pt 7 ps 0.3 lc rgb "%s" t "f, %s"' % (n, col, n))
                curves.append('"%s-series.tsv" u 1:4 axes x1y2 w l dt 2 lc rgb "%s" t "n_{LL}, %s"' % (n, col, n))
        gnuplot(s + "plot " + ", ".join(curves) + "\n", outdir, log)
    if have.get("fig2_xyz"):
        L = have.get("fig2_box_mm", 160)
        s = ('set terminal pngcairo size 800,800 font ",12"\nset output "fig2-top-view.png"\nset size ratio -1\n'
             'set xrange [0:%g]; set yrange [0:%g]\nset xlabel "x [mm]"; set ylabel "y [mm]"\n'
             'set style fill solid 0.8 noborder\nset title "Fig. 2: top view at the end, seed %s (large red, small blue)"\n'
             'plot "< tail -n +3 \'%s\'" u ($2*1e3):($3*1e3):($8*1e3):(strcol(9) eq "L" ? 0xc03030 : 0x7090c0) '
             'w circles lc rgb var notitle\n' % (L, L, have.get("fig2_seed", "1"), have["fig2_xyz"]))
        gnuplot(s, outdir, log)
    for n in ("fig3b", "fig3c", "fig3c-small-rs", "fig5"):
        if not ex(n + "-gr.tsv"):
            continue
        g = R.get(n)
        rl = g["rl"] if g else 0.004
        rs = g["rs"] if g else 0.0012
        s = PNG + ('set output "%s-gr.png"\nset xlabel "r / (2 r_L)"; set ylabel "G_{LL}(r)"\n'
                   'set xrange [0.8:2.5]; set yrange [0:*]\nset title "%s: G_{LL}(r), mean and error over seeds, AO fit"\n'
                   'set arrow 1 from first %g, graph 0 to first %g, graph 1 nohead dt 2 lc rgb "gray40"\n'
                   'plot "%s-gr.tsv" u ($1/%g):2:3 w yerrorbars pt 7 ps 0.5 lc rgb "black" t "vlayer", '
                   '"" u ($1/%g):4 w l lw 2 lc rgb "red" t "exp(V_{ov} P/T)"\n'
                   % (n, n, (2 * rl + 2 * rs) / (2 * rl), (2 * rl + 2 * rs) / (2 * rl), n, 2 * rl, 2 * rl))
        gnuplot(s, outdir, log)
    for n in ("fig3c", "fig3c-small-rs"):  # the paper's Fig. 3c: ln G against V_ov, a line through 0
        g = R.get(n)
        if not (g and g["fit"] and ex(n + "-gr.tsv")):
            continue
        s = PNG + ('set output "%s-logG.png"\nRL = %.17g; RS = %.17g; R = RL + RS; a = %.17g\n'
                   'vov(r) = (r < 2*R) ? 4*pi/3*R**3*(1 - 3*r/(4*R) + r**3/(16*R**3)) : 0\n'
                   'set xlabel "V_{ov}(r) [mm^3]"; set ylabel "ln G_{LL}(r)"; set key top left\n'
                   'set title "%s: ln G_{LL} against the overlap volume, 2r_L < r < 2r_L + 2r_s"\n'
                   'plot "%s-gr.tsv" u ($1 > 2*RL && $1 < 2*RL + 2*RS && $2 > 0 ? vov($1)*1e9 : 1/0):(log($2)):($3/$2) '
                   'w yerrorbars pt 7 lc rgb "black" t "vlayer, mean over seeds", x*1e-9*a w l lw 2 lc rgb "red" '
                   't sprintf("P/T = %%.3g m^{-3}", a)\n' % (n, g["rl"], g["rs"], g["fit"][0], n, n))
        gnuplot(s, outdir, log)
    if ex("fig4a-vdist.tsv"):
        s = PNG + ('set output "fig4a-vdist.png"\nset logscale y; set format y "10^{%L}"; set yrange [1e-5:1]; set xrange [-5:5]\n'
                   'set xlabel "v / v_0"; set ylabel "P(v / v_0)"\nset title "Fig. 4a: horizontal velocity distributions"\n'
                   'plot "fig4a-vdist.tsv" u 1:($2>0?$2:1/0):3 w yerrorbars pt 9 lc rgb "red" t "large", '
                   '"" u 1:($4>0?$4:1/0):5 w yerrorbars pt 5 ps 0.6 lc rgb "black" t "small", '
                   '"" u 1:6 w l lc rgb "blue" t "Gaussian"\n')
        gnuplot(s, outdir, log)
    if ex("fig4b-msd.tsv"):
        s = PNG + ('set output "fig4b-msd-drift.png"\nset logscale xy; set format y "10^{%L}"\nset xlabel "t [s]"\n'
                   'set ylabel "<x^2> [m^2] (F = 0), <x> [m] (F > 0)"\nset key top left\n'
                   'set title "Fig. 4b: MSD of the unforced sphere and drift under F, mean over seeds"\n'
                   'plot "fig4b-msd.tsv" u 1:2 w lp pt 7 ps 0.5 lc rgb "black" t "<x^2>, F = 0"')
        if ex("fig4b-drift.tsv"):
            for i, F in enumerate(have.get("forces", [])):
                s += (', "fig4b-drift.tsv" index %d u 1:($2>0?$2:1/0) w lp pt 5 ps 0.5 t "<x>, F = %g mN"'
                      % (i, F * 1e3))
        gnuplot(s + "\n", outdir, log)
    if ex("fig4b-vterm.tsv"):
        s = PNG + ('set output "fig4b-vterm.png"\nset xlabel "F [mN]"; set ylabel "v_{term} [m/s]"\n'
                   'set xrange [0:*]; set yrange [0:*]\nset key top left\nset title "Fig. 4b: linear response"\n'
                   'b = %g\nplot "fig4b-vterm.tsv" u ($1*1e3):2:3 w yerrorbars pt 7 lc rgb "black" t "vlayer", '
                   'b*x*1e-3 w l lc rgb "red" t "v = F / k_{drag}"\n' % have.get("drag_slope", 0))
        gnuplot(s, outdir, log)
    if ex("fig4c-temperatures.tsv"):
        # in units of 10^-6 J: gnuplot's own tic labels of a 10^-7 range are long decimals
        s = PNG + ('set output "fig4c-temperatures.png"\nset xlabel "T_{dep} [10^{-6} J]"; set ylabel "T [10^{-6} J]"\n'
                   'set key bottom right\nset title "Fig. 4c: T_s, T_L, T_{FD} against T_{dep} (box volume)"\n'
                   'u = 1e6\nset xrange [0:*]; set yrange [0:*]\n'
                   'plot "fig4c-temperatures.tsv" u ($2*u):($4*u):($3*u):($5*u) w xyerrorbars pt 5 lc rgb "black" t "T_s", '
                   '"" u ($2*u):($6*u):($3*u):($7*u) w xyerrorbars pt 7 lc rgb "red" t "T_L", '
                   '"" u ($2*u):($8*u):($3*u):($9*u) w xyerrorbars pt 9 lc rgb "dark-green" t "T_{FD}", x w l dt 2 lc rgb "gray" t "T = T_{dep}"\n')
        gnuplot(s, outdir, log)


# ------------------------------------------------------------------- report
def analyse(args):
    quick = args.quick
    want = args.parts.split() if args.parts else [p[0] for p in PARTS]
    os.makedirs(args.out, exist_ok=True)
    log = []
    P = {}  # part -> {point: [done tasks]}
    counts = {}
    for name, _, qdur, _ in PARTS:
        if name not in want:
            continue
        sweep = os.path.join(args.sweeps, "repro-%s.ini" % name)
        out = os.path.join(args.runs, name)
        dur = qdur if quick else sweep_duration(sweep)
        tasks = list_tasks(args.headless, sweep, out, dur, quick)
        P[name] = points_of(tasks)
        for t in tasks:
            if t.status == "done":
                tc = t.m.get("scene", {}).get("contact", {}).get("contact_time")
                key = ("t_c = %g µs" % (tc * 1e6) if fin(tc) else "k_n given", "dt = %g µs" % (t.m["dt"] * 1e6))
                NUMERICS.setdefault(key, [])
                if name not in NUMERICS[key]:
                    NUMERICS[key].append(name)
        counts[name] = (sum(1 for t in tasks if t.status == "done"), len(tasks),
                        sum(1 for t in tasks if t.status == "failed"),
                        sum(t.m.get("wall_s") or 0 for t in tasks if t.status == "done"),
                        len({t.seed for t in tasks}), len({t.point for t in tasks}))

    def pt(name, point="-"):
        ts = P.get(name, {}).get(point, [])
        return ts if len(ts) >= MIN_SEEDS else None

    R = {}
    have = {}
    # clustering: Fig. 2 and the controls
    for name in ("fig2",) + CONTROLS:
        ts = pt(name)
        if ts:
            cl = cluster_part(ts)
            if cl["n"] >= MIN_SEEDS:
                cl["initial_speed"] = ts[0].m.get("scene", {}).get("run", {}).get("initial_speed")
                R[name] = cl
                write_cluster_tables(args.out, name, cl)
                if name == "fig2":
                    t0 = sorted(ts, key=lambda t: t.seed)[0]
                    src = os.path.join(t0.dir, "final.xyz")
                    if os.path.exists(src):
                        have["fig2_xyz"] = os.path.abspath(src)
                        have["fig2_seed"] = str(t0.seed)
                        have["fig2_box_mm"] = t0.m["scene"]["box"]["lx"] * 1e3
    for name in ("fig3b", "fig3c", "fig3c-small-rs", "fig5"):
        ts = pt(name)
        g = gr_part(ts) if ts else None
        if g:
            R[name] = g
            write_gr_table(args.out, name, g)
    if "fig3c" in R:
        vd = {}
        for col in ("P_L", "P_s", "gauss"):
            vd[col] = table_mean(R["fig3c"]["tasks"], "vdist.tsv", "c", col)
        if vd["P_L"]:
            with open(os.path.join(args.out, "fig4a-vdist.tsv"), "w") as f:
                f.write("# Fig. 4a: horizontal velocity distributions of the fig3c runs, c = v / v0, mean and\n"
                        "# standard error over %d seeds\n# c P_L P_L_se P_s P_s_se gauss\n" % R["fig3c"]["n"])
                for (c, l), (_, s), (_, gs) in zip(vd["P_L"], vd["P_s"], vd["gauss"]):
                    f.write("%.6g %.6g %.6g %.6g %.6g %.6g\n" % (c, l[0], l[1], s[0], s[1], gs[0]))
    if "fig5" in R:
        R["fig5_peak"] = second_peak(R["fig5"])
    if "fig4b" in P:
        d = drag_part(P["fig4b"])
        if d:
            R["fig4b"] = d
            if d["msd"]:
                with open(os.path.join(args.out, "fig4b-msd.tsv"), "w") as f:
                    f.write("# Fig. 4b: MSD per component of the unforced sphere, mean and se over seeds\n"
                            "# tau_s msd_m2 msd_se_m2\n")
                    for x, (m, se, _) in d["msd"]:
                        f.write("%.6g %.6g %.6g\n" % (x, m, se))
            if d["drift"]:
                have["forces"] = sorted(d["drift"])
                with open(os.path.join(args.out, "fig4b-drift.tsv"), "w") as f:
                    f.write("# Fig. 4b: drift <x>(t) of the forced sphere, one block per force, mean and se\n"
                            "# over seeds\n# tau_s drift_m drift_se_m\n")
                    for F in have["forces"]:
                        f.write("# F = %g N\n" % F)
                        for x, (m, se, _) in d["drift"][F]:
                            f.write("%.6g %.6g %.6g\n" % (x, m, se))
                        f.write("\n\n")
            with open(os.path.join(args.out, "fig4b-vterm.tsv"), "w") as f:
                f.write("# Fig. 4b: terminal velocity against the force, mean and se over seeds; T_FD = D F / v_term\n"
                        "# F_N v_term_m_s v_term_se T_FD_J T_FD_se n_seeds\n")
                for row in d["rows"]:
                    f.write("%.6g %.6g %.6g %.6g %.6g %d\n" % (row["F"], row["v"][0], row["v"][1],
                                                              row["T_FD"][0], row["T_FD"][1], row["n"]))
            if d["fit"]:
                have["drag_slope"] = d["fit"][0]
    if "fig4c" in P:
        rows = []
        for point, ts in P["fig4c"].items():
            if len(ts) < MIN_SEEDS:
                continue
            rho = point_value(point)
            tslab, tacc, vfac = tdep_conventions(ts)
            rows.append({"rho": rho, "T_dep": scalar(ts, "T_dep"), "T_dep_acc": tacc, "T_dep_slab": tslab,
                         "vol_factors": vfac,
                         "T_s": scalar(ts, "T_s"), "T_L": scalar(ts, "T_L"), "T_FD": scalar(ts, "T_FD"),
                         "P_over_T": scalar(ts, "P_over_T"), "G_contact": scalar(ts, "G_LL_contact"),
                         "drift_T_L": halves(ts, "T_large_J"), "n": len(ts)})
        if rows:
            rows.sort(key=lambda r: r["rho"])
            R["fig4c"] = rows
            with open(os.path.join(args.out, "fig4c-temperatures.tsv"), "w") as f:
                f.write("# Fig. 4c: temperatures [J] against rho_s, mean and se over seeds; T_dep with the box volume\n"
                        "# (as the core) with the slab the small spheres' centres reach (T_dep_slab) and that less the large spheres (T_dep_acc)\n"
                        "# rho_s T_dep T_dep_se T_s T_s_se T_L T_L_se T_FD T_FD_se T_dep_acc T_dep_acc_se P_over_T P_over_T_se "
                        "T_dep_slab T_dep_slab_se n_seeds\n")
                for r in rows:
                    f.write("%g %s %d\n" % (r["rho"], " ".join("%.6g %.6g" % (r[k][0], r[k][1]) for k in
                            ("T_dep", "T_s", "T_L", "T_FD", "T_dep_acc", "P_over_T", "T_dep_slab")), r["n"]))
    # sensitivity
    sens = []
    for name in ("sens-tc", "sens-dt", "sens-gt", "sens-history", "sens-mu", "sens-muw"):
        for point, ts in P.get(name, {}).items():
            if len(ts) < MIN_SEEDS:
                sens.append({"part": name, "point": point, "n": len(ts)})
                continue
            cl = cluster_part(ts)
            sens.append({"part": name, "point": point, "n": len(ts),
                         "T_s": scalar(ts, "T_s"), "T_L": scalar(ts, "T_L"),
                         "G_contact": scalar(ts, "G_LL_contact"), "P_over_T": scalar(ts, "P_over_T"),
                         "n_rise": cl["n_rise"], "n_t_half": cl["n_t_half"], "f_plateau": cl["f_plateau"]})
    R["sens"] = sens
    if any("T_s" in s for s in sens):
        with open(os.path.join(args.out, "sensitivity.tsv"), "w") as f:
            f.write("# sensitivity: mean and se over seeds; n_rise = n_LL plateau - start, n_t_half = time to half of it\n"
                    "# part point T_s T_s_se T_L T_L_se G_contact G_contact_se P_over_T P_over_T_se n_rise n_rise_se "
                    "n_t_half_s n_t_half_se f_plateau f_plateau_se n_seeds\n")
            for s in sens:
                if "T_s" in s:
                    f.write("%s %s %s %d\n" % (s["part"], s["point"].replace(" ", ""), " ".join(
                        "%.6g %.6g" % (s[k][0], s[k][1]) for k in
                        ("T_s", "T_L", "G_contact", "P_over_T", "n_rise", "n_t_half", "f_plateau")), s["n"]))
    if not args.no_plots:
        plots(args.out, have, R, log)
    R["joblog_s"] = joblog_seconds(os.path.join(args.runs, "logs"), [name for name, *_ in PARTS])
    doc = report(args, R, counts)
    with open(args.doc, "w") as f:
        f.write(doc)
    for line in log:
        print("reproduce.py: " + line, file=sys.stderr)
    print("reproduce.py: wrote %s and the tables in %s" % (args.doc, args.out), file=sys.stderr)


def report(args, R, counts):
    rel = os.path.relpath(args.out, os.path.dirname(os.path.abspath(args.doc)) or ".")
    L = []
    w = L.append
    w("# The paper, reproduced%s\n" % (" (quick mode: 2 seeds, short runs; not the study)" if args.quick else ""))
    w("Melby, Prevost, Egolf and Urbach's claims, each against an ensemble of vlayer runs. Written by")
    w("`make reproduce` (`bench/reproduce.sh`, analysis `bench/reproduce.py`) from the runs of this build;")
    w("a row whose runs are missing says \"%s\". Tables: `%s/*.tsv`.\n" % (NOT_RUN, rel))
    w("| | |\n|---|---|")
    w("| build | %s |" % (args.commit or "unknown"))
    w("| numerics | the study's: t_c = 100 µs, dt = t_c/10 = 10 µs, skin 0.8 mm (the figure presets have t_c = 50 µs, "
      "dt = t_c/50; the sensitivity rows below test the coarsening on the default.ini scene, not on each figure's); Fig. 3c with r_s − 60 %%: t_c = 50 µs. In the "
      "runs found: %s |" % ("; ".join("%s, %s: %s" % (k[0], k[1], ", ".join(v)) for k, v in NUMERICS.items()) or "none"))
    w("| seeds per point | %s |" % ", ".join("%s %d" % (k, v[4]) for k, v in counts.items()))
    w("| errors | ± is the standard error of the mean over seeds (sample sd / √n); the peak width and P/T of the fit of "
      "the seed-mean G_LL use a jackknife over seeds; a bin's error is the larger of its seed scatter's and its "
      "runs' own (docs/errors.md). A run whose own error is flagged a lower bound (`X_err_lower_bound`) still "
      "counts as one seed: the ± over seeds does not use the runs' own errors, except as that floor for G's bins; "
      "a flag does say the run is shorter than its correlation time, so the counts of flagged seeds are given |")
    w("| wall time of the run | %s |" % ("%.0f s (this invocation of make reproduce, JOBS=%s)" % (args.wall_s, args.jobs)
                                        if args.wall_s else "n/a"))
    w("| the tasks' own wall times, summed | %.0f s (manifest.json `wall_s`: one thread each; of the last "
      "process where a task was resumed) |" % sum(v[3] for v in counts.values()))
    jl = R.get("joblog_s") or {}
    w("| the joblogs' run times, summed | %s |" % ("%.0f s (GNU parallel's `JobRuntime` of every process, resumed "
                                                  "ones included: %s; a run made outside `make reproduce` is in "
                                                  "none)" % (sum(jl.values()), ", ".join("%s %.0f s" % kv for kv in jl.items()))
                                                  if jl else "n/a"))
    w("| tasks complete / all (failed) | %s |\n" % ", ".join("%s %d/%d%s" % (k, v[0], v[1], " (%d)" % v[2] if v[2] else "")
                                                            for k, v in counts.items()))
    # ---------------------------------------------------------- claims table
    w("## Claims\n")
    w("| claim (paper) | vlayer (mean ± se over seeds) | verdict | depends on |")
    w("|---|---|---|---|")
    # 1 segregation: a resolved rise of f, and a rise of n_LL resolved above
    # each control's that still moves: a clustering the controls share is not
    # shown to be depletion
    f2 = R.get("fig2")
    if f2:
        rise = f2["f_rise"]
        ok = fin(rise[0]) and fin(rise[1]) and rise[0] > z_needed(rise[2] - 1) * rise[1]
        part = fin(rise[0]) and rise[0] > 0
        ctrl, tested, shared = "", 0, []
        for cname, label in (("ctrl-nosmall", "without small spheres"),
                             ("ctrl-largeonly", "with the small replaced by large ones")):
            c = R.get(cname)
            if not c:
                ctrl += "; control %s %s" % (label, NOT_RUN)
                continue
            mix, c, span = matched(f2, c)
            ctrl += "; %s n_LL rises %s" % (label, fmt_ms(c["n_rise"]))
            if frozen(c, mix):
                ctrl += " but that control is degenerate: its large spheres stop moving horizontally (T_L → 0)"
                continue
            zc = z_of(mix["n_rise"], c["n_rise"])
            ctrl += " (mixture − control%s: %.1f σ)" % (span, zc) if fin(zc) else ""
            tested += 1
            if not (fin(zc) and zc > z_needed(welch_dof(mix["n_rise"], c["n_rise"]))):
                shared.append(cname)
        if ok and shared:
            ok, ctrl = False, ctrl + "; %s cluster%s as much: not shown to be depletion" % (
                " and ".join(shared), "s" if len(shared) == 1 else "")
        elif ok and not tested:
            ok, ctrl = False, ctrl + "; no control tests that it is depletion"
        # the frictionless control keeps the small spheres (depletion stays):
        # it says how much the clustering owes to friction, not whether it is
        # depletion
        c = R.get("ctrl-frictionless")
        if c:
            mix, c, span = matched(f2, c)
            zc = z_of(mix["n_rise"], c["n_rise"])
            ctrl += "; frictionless spheres and plates (small spheres kept) n_LL rises %s" % fmt_ms(c["n_rise"])
            if fin(zc):
                ctrl += " (mixture %s, mixture − control%s: %.1f σ)" % (fmt_ms(mix["n_rise"]), span, zc)
                if zc > z_needed(welch_dof(mix["n_rise"], c["n_rise"])):
                    ctrl += ": how much they cluster depends on friction"
        else:
            ctrl += "; frictionless control %s" % NOT_RUN
        cav = cluster_caveats(f2, "f")
        txt = ("%s: f %s → %s, n_LL %s → %s, half the rise of f at %s s%s%s" %
               (seeds_of(counts, "fig2", f2["n"]), fmt_ms(f2["f_start"]), fmt_ms(f2["f_plateau"]), fmt_ms(f2["n_start"]), fmt_ms(f2["n_plateau"]),
                fmt_ms(f2["f_t_half"]), " (f %s)" % "; ".join(cav) if cav else "", ctrl))
        w("| Segregation by depletion: large spheres from a random start cluster (the paper's Fig. 2: one compact "
          "cluster; the plateau of f says how much of them), and the controls without small spheres do not | "
          "%s | %s | %s |"
          % (txt, verdict(ok, part, rise[1]), depends(R, ("n_rise",), "friction (the frictionless control), box size, the random start")))
    else:
        w("| Segregation by depletion: large spheres from a random start cluster (Fig. 2), and the controls without "
          "small spheres do not | %s | %s | |" % (NOT_RUN, NOT_RUN))
    # 2 peak width
    for key, claim in (("fig3b", "Peak width and shape of G_LL from the AO form exp(−V_ex P/T) (Fig. 3b)"),
                       ("fig3c-small-rs", "The same agreement with r_s reduced by 60 % (Fig. 3c text)")):
        g = R.get(key)
        if g and g["fit"]:
            wr = g["width_ratio"]
            chi = g["fit"][2] / g["fit"][3] if g["fit"][3] > 0 else float("nan")
            moving = still_changing(g)
            w("| %s | %s: half-excess width / AO's %s; fit of the seed-mean G: P/T %s m⁻³, χ²/dof %.2f (%d dof); "
              "P/T per seed %s m⁻³%s | %s%s | %s |"
              % (claim, seeds_of(counts, key, g["n"]), fmt_ms(wr), fmt(g["fit"][0], g["fit"][1]), chi, g["fit"][3], fmt_ms(g["P_over_T"]),
                 "; not stationary: second half against first, %s" % moving if moving else "",
                 verdict_within(wr[0] - 1, wr[1], PART_TOLERANCE, g["n"] - 1),
                 " (of a layer still changing)" if moving else "",
                 depends(R, ("G_contact", "P_over_T"), "the 2-D projection of G, the bin width")))
        elif g:
            w("| %s | %d seeds ran, but no bin of the fit window has pairs (runs too short) | undecided | |"
              % (claim, g["n"]))
        else:
            w("| %s | %s | %s | |" % (claim, NOT_RUN, NOT_RUN))
    # 4 Gaussian
    g = R.get("fig3c")
    if g and fin(g["kurtosis_s"][0]):
        ks, kl = g["kurtosis_s"], g["kurtosis_L"]
        dev_s = abs(ks[0] - 3)
        v = verdict_within(ks[0] - 3, ks[1], GAUSS_KURTOSIS_TOL, ks[2] - 1)
        if v == "holds" and fin(kl[0]) and dev_s >= abs(kl[0] - 3):
            v = "holds in part"  # the small spheres not closer to Gaussian than the large ones
        w("| Small spheres' horizontal velocities Gaussian over the whole range, large ones near the centre (Fig. 4a) "
          "| %s: kurtosis small %s, large %s (Gaussian 3) | %s | e (not scanned); the scans do not measure the "
          "kurtosis |" % (seeds_of(counts, "fig3c", g["n"]), fmt_ms(ks), fmt_ms(kl), v))
    else:
        w("| Small spheres' horizontal velocities Gaussian (Fig. 4a) | %s | %s | |" % (NOT_RUN, NOT_RUN))
    # 5 T_dep rising
    rows = R.get("fig4c")
    if rows and len(rows) >= 2:
        lo, hi = rows[0], rows[-1]

        def ratio(k):
            a, b = lo[k], hi[k]
            if not (fin(a[0]) and fin(b[0]) and a[0] != 0):
                return (float("nan"), float("nan"))
            r = b[0] / a[0]
            return (r, abs(r) * math.sqrt((a[1] / a[0]) ** 2 + (b[1] / b[0]) ** 2))
        rd, rs_, rl = ratio("T_dep"), ratio("T_s"), ratio("T_L")
        # holds: T_dep's rise resolved, and resolved beyond both granular temperatures' changes
        beyond = [z_of(rd, x) for x in (rs_, rl)]
        zn = z_needed(min(lo["n"], hi["n"]) - 1)  # the ratios' errors come from the fewer seeds
        ok = (fin(rd[0]) and fin(rd[1]) and rd[0] - 1 > zn * rd[1]
              and all(fin(z) and z > zn for z in beyond))
        part = fin(rd[0]) and rd[0] > 1
        npts = counts.get("fig4c", (0,) * 6)[5]
        w("| T_dep a strong function of ρ_s, unlike T_s and T_L (Fig. 4c) | %d of %d densities, %s seeds each: "
          "from ρ_s = %g to %g: T_dep × %s, T_s × %s, T_L × %s | %s | %s |"
          % (len(rows), npts, "/".join(str(r["n"]) for r in rows), lo["rho"], hi["rho"], fmt_ms(rd), fmt_ms(rs_),
             fmt_ms(rl), verdict(ok, part, rd[1]),
             depends(R, ("T_s", "T_L", "P_over_T"), "the pressure's volume convention (a constant factor at fixed "
                     "ρ_L: rescales T_dep, not its trend), the box's virial pressure taken as the pressure on the large spheres")))
    else:
        w("| T_dep a strong function of ρ_s, unlike T_s and T_L (Fig. 4c) | %s | %s | |" % (NOT_RUN, NOT_RUN))
    # 6 T_FD
    d = R.get("fig4b")
    if rows and d:
        closest, differs, n = 0, 0, 0
        for r in rows:
            tfd = r["T_FD"][0]
            if not fin(tfd):
                continue
            n += 1
            dists = {k: abs(tfd - r[k][0]) for k in ("T_s", "T_L", "T_dep") if fin(r[k][0])}
            if dists and min(dists, key=dists.get) == "T_L":
                closest += 1
            if abs(z_of(r["T_FD"], r["T_dep"])) > z_needed(welch_dof(r["T_FD"], r["T_dep"])):
                differs += 1
        ok = n > 0 and closest == n and differs == n
        w("| T_FD = D F / v_term differs from T_dep and is closest to T_L (Fig. 4b, 4c) | T_FD closest to T_L at %d "
          "of %d densities, resolved from T_dep at %d of %d; single tracer (ρ_s 0.096): T_FD %s J (D of the unforced "
          "sphere, k_drag from the fit), T_L %s J, T_s %s J | %s | %s |"
          % (closest, n, differs, n, fmt_ms(d["T_FD_fit"]), fmt_ms(d["T_L0"]) if d["T_L0"] else "n/a",
             fmt_ms(d["T_s0"]) if d["T_s0"] else "n/a", verdict(ok, closest > n / 2 or differs > n / 2) if n else UNDECIDED,
             depends(R, ("T_s", "T_L"), "the drag's linear response, checked at ρ_s = 0.096 only (the Fig. 4b "
                     "section); the Fig. 4c densities' T_FD is at one force, 2 mN; T_dep's volume convention")))
    else:
        w("| T_FD differs from T_dep and is closest to T_L (Fig. 4b, 4c) | %s | %s | |" % (NOT_RUN, NOT_RUN))
    # 7 second peak
    pk = R.get("fig5_peak")
    if pk:
        h = pk["height"]
        zz = h[0] / h[1] if fin(h[1]) and h[1] > 0 else float("nan")
        near = abs(pk["r_peak"] - pk["r0"]) <= PEAK_HALF_RS * R["fig5"]["rs"]
        zn = z_needed(h[2] - 1)
        ok = fin(zz) and zz > zn and near
        moving = still_changing(R["fig5"])
        w("| A second peak of G_LL at r = 2r_L + 2r_s at high ρ_s (Fig. 5) | %s: height above the local baseline %s "
          "(%.1f σ); the seed-mean G less the contact peak's AO tail peaks at %.2f mm (2r_L + 2r_s = %.2f mm)%s | %s%s | %s |"
          % (seeds_of(counts, "fig5", R["fig5"]["n"]), fmt_ms(h), zz, pk["r_peak"] * 1e3, pk["r0"] * 1e3,
             "; not stationary: second half against first, %s" % moving if moving else "",
             verdict(ok, fin(zz) and zz > zn, h[1]), " (of a layer still changing)" if moving else "",
             depends(R, ("G_contact",), "the peak and flank windows")))
    else:
        w("| A second peak of G_LL at r = 2r_L + 2r_s at high ρ_s (Fig. 5) | %s | %s | |" % (NOT_RUN, NOT_RUN))
    w("\nVerdicts. A number is *resolved* when it is as improbable under \"no difference\" as %g Gaussian "
      "standard errors (two-sided %.1f %%): the errors come from the seeds, so the threshold is Student's t for "
      "their n − 1 degrees of freedom, %.2g standard errors at 8 seeds, %.2g at 4, %.2g at 2 (between two rows, "
      "Welch's degrees of freedom). Per row: segregation *holds* when the rise of f is resolved and each control "
      "that still moves has an n_LL rise resolved below the mixture's, *holds in part* when f rises but that is "
      "not resolved or no control tests it. The peak-width and Gaussian rows *hold* when the whole interval value "
      "± (threshold × error) of width/AO − 1 (kurtosis − 3) lies within %g (%g), *do not* when it lies wholly "
      "beyond, *hold in part* when the value is within but its interval is not, and are *undecided* otherwise: "
      "agreement within a large error is not agreement; *of a layer still changing*: the part's cluster fraction or "
      "T_L differs between the second and the first half of the samples, resolved (the verdict is then of a layer "
      "that had not reached its steady state). T_dep *holds* when its rise from the lowest to the "
      "highest ρ_s is resolved, and resolved beyond T_s's and T_L's, *in part* when it rises. T_FD *holds* when "
      "at every density it is closest to T_L and resolved from T_dep, *in part* when either is so at more than "
      "half. The second peak *holds* when its height is resolved and the seed-mean G peaks within %g r_s of "
      "2r_L + 2r_s, *in part* when only the height is resolved. *Undecided (no error)*: fewer than 2 seeds. "
      "\"n of N seeds, partial\": the row uses the n complete seeds of the sweep's N."
      % (Z_RESOLVED, 100 * math.erfc(Z_RESOLVED / math.sqrt(2)), z_needed(7), z_needed(3), z_needed(1),
         PART_TOLERANCE, GAUSS_KURTOSIS_TOL, PEAK_HALF_RS))
    w("The oblique-impact benchmark of the two tangential models (Chung & Ooi 2011, Test 4) is "
      "[docs/impact.md](%s), not redone here.\n" % ("impact.md" if not args.quick else "../docs/impact.md"))
    # ---------------------------------------------------------- per figure
    w("## Fig. 2: segregation from the random start\n")
    if f2:
        w("Series: `fig2-series.tsv` (%d seeds), per seed `fig2-seeds.tsv`. Start: the first %.3g s; plateau: the "
          "last third of the run; stationarity: the drift of the plateau window (least-squares slope × its length), "
          "f %s, n_LL %s (a drift resolved from 0 means the run is not yet at its plateau). Time to half the rise "
          "(per seed, the first time its centred %.3g s running mean reaches start + half of plateau − start): "
          "f %s s, n_LL %s s.%s"
          % (f2["n"], START_WINDOW_S, fmt_ms(f2["f_drift"]), fmt_ms(f2["n_drift"]), SMOOTH_WINDOW_S,
             fmt_ms(f2["f_t_half"]), fmt_ms(f2["n_t_half"]),
             "".join(" %s: %s." % (lab, "; ".join(cluster_caveats(f2, q)))
                     for q, lab in (("f", "f"), ("n", "n_LL")) if cluster_caveats(f2, q))))
        w("\n![clusters](%s/fig2-clusters.png)\n![top view](%s/fig2-top-view.png)\n" % (rel, rel))
    else:
        w(NOT_RUN + ".\n")
    w("## Controls: is the clustering depletion?\n")
    w("| run | f start | f plateau | n_LL start | n_LL plateau | n_LL rise | t_half of n_LL [s] | T_L, last third [J] | seeds |")
    w("|---|---|---|---|---|---|---|---|---|")
    # the mixture over each shorter control's span too: the rows it is compared with
    ctrl_rows = [("fig2, %.0f s" % f2["t_end"], f2, False) if f2 else ("fig2", None, False)]
    if f2:
        cuts = {}  # the mixture cut to a shorter control's span, by its rounded length [s]
        for n in CONTROLS:
            if R.get(n):
                mix = matched(f2, R[n])[0]
                if mix is not f2:
                    cuts.setdefault(round(mix["t_end"]), mix)
        ctrl_rows += [("fig2, first %d s" % sp, cuts[sp], False) for sp in sorted(cuts)]
    for name in CONTROLS:
        ctrl_rows.append(("%s, %.0f s" % (name, R[name]["t_end"]) if R.get(name) else name, R.get(name), True))
    for label, c, is_ctrl in ctrl_rows:
        if c:
            fz = False
            if is_ctrl and f2:
                mix, cc, _ = matched(f2, c)
                fz = frozen(cc, mix)
            w("| %s | %s | %s | %s | %s | %s | %s | %s%s | %d |" % (label, fmt_ms(c["f_start"]), fmt_ms(c["f_plateau"]),
              fmt_ms(c["n_start"]), fmt_ms(c["n_plateau"]), fmt_ms(c["n_rise"]),
              ("≥ " if any("not plateaued" in x for x in cluster_caveats(c, "n")) else "") + fmt_ms(c["n_t_half"]),
              fmt_ms(c["T_L_plateau"]), " (frozen)" if fz else "", c["n"]))
        else:
            w("| %s | %s | | | | | | | 0 |" % (label, NOT_RUN))
    w("\nf is not comparable across different numbers of large spheres (the random start differs); n_LL is. "
      "A t_half is a lower bound where its run has not plateaued (its drift column in `*-seeds.tsv`). "
      "A clustering that survives without small spheres is not depletion. *Frozen*: the flat plates drive only "
      "vertically, so without small spheres nothing keeps the large ones moving horizontally; the no-small controls "
      "start with random velocities of %s m/s rms (`run.initial_speed`), and when their T_L has decayed below "
      "%g of the mixture's the control cannot test depletion either way: no clustering, but no motion either.\n"
      % (fmt(R["ctrl-nosmall"]["initial_speed"]) if "ctrl-nosmall" in R else "n/a", FROZEN_FRACTION))
    for key, title in (("fig3b", "Fig. 3b: G_LL and the AO fit"), ("fig3c", "Fig. 3c: G_LL and the AO fit"),
                       ("fig3c-small-rs", "Fig. 3c with r_s − 60 %"), ("fig5", "Fig. 5: the second peak")):
        w("## %s\n" % title)
        g = R.get(key)
        if not g:
            w(NOT_RUN + ".\n")
            continue
        chi = "%.2f (%d dof)" % (g["fit"][2] / g["fit"][3], g["fit"][3]) if g["fit"] and g["fit"][3] else "n/a"
        w("%d seeds. G_LL at contact %s; P/T per seed %s m⁻³ (the ± is the seeds' scatter, sound whatever the "
          "runs' flags; %d of %d seeds flag their own error a lower bound: those runs are shorter than their "
          "configuration's correlation time, so their means may still carry the start), "
          "the runs' own χ²/dof %s; fit of the seed-mean G_LL weighted by the bins' errors: P/T %s m⁻³ (± from a jackknife "
          "over seeds; the fit's own error, which takes the bins as independent, is %s), χ²/dof %s (the bins of "
          "one seed move together and this χ² counts them as independent, so it is not a calibrated goodness of "
          "fit: scatter that moves all bins along the AO shape is absorbed by P/T and lowers it; a χ²/dof well "
          "above 1 still says the shape misses). T_s %s J, T_L %s J; "
          "T_dep = P_small/(P/T) %s J with the box volume, %s J with the slab the small spheres' centres reach (the gap "
          "less one small diameter, times the area), %s J with that slab less the large spheres' exclusion spheres."
          % (g["n"], fmt_ms(g["G_contact"]), fmt_ms(g["P_over_T"]), g["flagged_PT"], g["n"], fmt_ms(g["chi2_seed"]),
             fmt(g["fit"][0], g["fit"][1]) if g["fit"] else "n/a", fmt(g["fit"][4]) if g["fit"] else "n/a", chi,
             fmt_ms(g["T_s"]), fmt_ms(g["T_L"]),
             fmt_ms(g["T_dep"]), fmt_ms(g["T_dep_slab"]), fmt_ms(g["T_dep_acc"])))
        w(" Stationarity, second half of the samples against the first, relative: T_L %s, T_s %s, largest-cluster "
          "fraction %s (over the seeds; resolved from 0: the averages still drift and the run is not stationary)."
          % (drift_txt(g["drift_T_L"]), drift_txt(g["drift_T_s"]), drift_txt(g["drift_f"])))
        if key == "fig5" and "fig5_peak" in R:
            pk = R["fig5_peak"]
            w(" Second peak: per seed, the mean over r0 ± %.2g r_s of G less the contact peak's tail (the AO curve "
              "of the seed-mean fit, less 1), less the mean of G over the outer flank %.2g–%.2g r_s beyond r0: %s. "
              "The AO curve of Eq. 2 is 1 from r0 on; a flank inside r0 would sit on the contact peak and hide a "
              "second one (a bump of 0.5 at r0 over an AO peak of P/T 4e7 m⁻³ measured below 0 that way). Where the "
              "fit misses the tail, the miss enters the height: read it with the fit's χ²/dof above."
              % (PEAK_HALF_RS, FLANK_IN_RS, FLANK_OUT_RS, fmt_ms(pk["height"])))
        w("\n![%s](%s/%s-gr.png)\n" % (key, rel, key))
        if key in ("fig3c", "fig3c-small-rs") and g["fit"]:
            w("![%s ln G](%s/%s-logG.png)\n" % (key, rel, key))
        if key == "fig3c":
            w("### Fig. 4a: velocity distributions (the fig3c runs, as in the paper)\n")
            w("Kurtosis of v_x, v_y: small %s, large %s (3 for a Gaussian). `fig4a-vdist.tsv`.\n"
              % (fmt_ms(g["kurtosis_s"]), fmt_ms(g["kurtosis_L"])))
            w("![fig4a](%s/fig4a-vdist.png)\n" % rel)
    w("## Fig. 4b: drag and diffusion of one large sphere\n")
    if d:
        w("| F [mN] | v_term [m/s] | T_FD = D F / v_term [J] | seeds |\n|---|---|---|---|")
        for r in d["rows"]:
            w("| %g | %s | %s | %d |" % (r["F"] * 1e3, fmt_ms(r["v"]), fmt_ms(r["T_FD"]), r["n"]))
        if d["fit"]:
            b, be, chi2, dof, p = d["fit"]
            p_res = math.erfc(Z_RESOLVED / math.sqrt(2))
            lin = ("v_term is not proportional to F at these forces (p below %.1f %%): T_FD from the fit mixes in "
                   "the nonlinear response, compare the per-force T_FD above" % (100 * p_res) if fin(p) and p < p_res
                   else "consistent with linear response at these forces" if fin(p) else "no test (no dof)")
            v0 = d.get("v0")
            w("\nLinear response: v = F / k_drag through the origin, weighted by the seeds' errors, k_drag = %s kg/s, "
              "χ² = %.2f for %d dof (p = %.2g, approximate: the weights are estimated from the seeds): %s. The "
              "unforced sphere's drift v_term %s m/s (0 expected). D of the unforced sphere %s m²/s; T_FD = D k_drag "
              "from the fit %s J.\n"
              % (fmt(1 / b, be / b ** 2), chi2, dof, p, lin, fmt_ms(v0) if v0 else "n/a",
                 fmt_ms(d["D0"]) if d["D0"] else "n/a", fmt_ms(d["T_FD_fit"])))
        else:
            w("\nToo few forces for the linear-response fit.\n")
        w("![msd](%s/fig4b-msd-drift.png)\n![vterm](%s/fig4b-vterm.png)\n" % (rel, rel))
    else:
        w(NOT_RUN + ".\n")
    w("## Fig. 4c: temperatures against T_dep\n")
    if rows:
        w("| ρ_s | T_dep (box) [J] | T_dep (slab) [J] | T_dep (slab less large) [J] | T_s [J] | T_L [J] | T_FD [J] | P/T [m⁻³] | T_L drift | seeds |")
        w("|---|---|---|---|---|---|---|---|---|---|")
        for r in rows:
            w("| %g | %s | %s | %s | %s | %s | %s | %s | %s | %d |" % (r["rho"], fmt_ms(r["T_dep"]), fmt_ms(r["T_dep_slab"]),
              fmt_ms(r["T_dep_acc"]),
              fmt_ms(r["T_s"]), fmt_ms(r["T_L"]), fmt_ms(r["T_FD"]), fmt_ms(r["P_over_T"]), drift_txt(r["drift_T_L"]), r["n"]))
        w("\nT_L drift: the second half of the samples' mean T_L against the first half's, relative (stationarity).")
        vf = rows[0]["vol_factors"] or (float("nan"), float("nan"))
        w("\nThe volume convention: the core's virial pressure divides by the box volume L_x L_y h; the small "
          "spheres' centres reach only the slab r_s < z < h − r_s (the gap less one small diameter, times the "
          "area), and within it not the large spheres' exclusion spheres (radius r_L + r_s, a large centre taken "
          "at mid-gap). Both the kinetic and the contact terms of P_small scale with 1/V, and P/T comes from G "
          "alone, so T_dep(V) = T_dep(box) × V_box/V: × %.3f for the slab (h/(h − 2r_s), the same at every ρ_s), "
          "× %.3f for the slab less the large spheres (a factor that changes with ρ_L only, fixed here). Either "
          "rescales T_dep by the same factor at every ρ_s: it moves T_dep against T_s and T_L, so which "
          "temperature T_dep is closest to depends on the convention, but not its trend with ρ_s. T_FD here is the presets' (four tagged spheres, 2 mN, D of all large "
          "spheres with the drift removed), not the single tracer of Fig. 4b.\n" % vf)
        w("![fig4c](%s/fig4c-temperatures.png)\n" % rel)
    else:
        w(NOT_RUN + ".\n")
    # ---------------------------------------------------------- sensitivity
    w("## Sensitivity to what the paper leaves open\n")
    w("The default.ini scene (Fig. 2's mixture, 96 mm box, not the figures' scenes) from the random start, one "
      "knob changed per row; each row's ± is the seed scatter. T_s, T_L, G_LL contact and P/T are the runs' time "
      "averages over the whole run from the random start (no warmup), so they include the clustering transient: "
      "the rows compare like with like (same scene, seeds and length), they are not stationary values. z is the "
      "difference from the reference row (t_c = 100 µs, dt = t_c/10, Coulomb, γ_t/γ_n = 0.5, μ = μ_w = 0.2; the "
      "same runs in every scan that holds it) in combined standard errors, which takes the rows as independent; "
      "where a seed's random start is the same in two rows, they are positively correlated, the combined error "
      "overstates the difference's error and |z| errs small. A |z| is resolved beyond Student's t for Welch's degrees of freedom (%.2g at 4 seeds per "
      "row). n_LL rise is the plateau of the mean number of large neighbours less its start, the clustering "
      "measure; t_half its time to half the rise (a lower bound where the 15 s runs have not plateaued).\n"
      % z_needed(6))
    w("| scan | value | T_s [J] | T_L [J] | G_LL contact | P/T [m⁻³] | n_LL rise | t_half [s] | seeds |")
    w("|---|---|---|---|---|---|---|---|---|")
    # the reference row: the same scene appears in several scans (same bits); the first found
    base = sens_base(R)
    for s in R["sens"]:
        if "T_s" not in s:
            w("| %s | %s | %s | | | | | | %d |" % (s["part"], s["point"], NOT_RUN, s["n"]))
            continue

        def zc(k):
            if base is None or s is base:
                return fmt_ms(s[k])
            z = z_of(s[k], base[k])
            return "%s (z %.1f)" % (fmt_ms(s[k]), z) if fin(z) else fmt_ms(s[k])
        w("| %s | %s | %s | %s | %s | %s | %s | %s | %d |" % (s["part"], s["point"], zc("T_s"), zc("T_L"),
          zc("G_contact"), zc("P_over_T"), zc("n_rise"), fmt_ms(s["n_t_half"]), s["n"]))
    if not R["sens"]:
        w("| all | | %s | | | | | | 0 |" % NOT_RUN)
    # which friction knob acts: the largest |z| of T_s and of the n_LL rise in each scan
    knob = []
    for part, label in (("sens-gt", "γ_t/γ_n"), ("sens-mu", "μ"), ("sens-muw", "μ_w"), ("sens-history", "history")):
        zs = {"T_s": [], "n_rise": []}
        for s_ in R["sens"]:
            if s_["part"] == part and "T_s" in s_ and base is not None and s_ is not base:
                for k in zs:
                    z = z_of(s_[k], base[k])
                    if fin(z):
                        zs[k].append(abs(z))
        if zs["T_s"]:
            knob.append("%s: T_s %.1f, n_LL rise %.1f" % (label, max(zs["T_s"]),
                                                           max(zs["n_rise"]) if zs["n_rise"] else float("nan")))
    w("\nWhich friction knob acts: with γ_t = 0.5 γ_n the regularised Coulomb force min(γ_t |v_t|, μ|F_n|) is "
      "capped by μ|F_n| only in fast sliding contacts, so γ_t/γ_n may set the friction where μ does not. "
      "The largest |z| from the reference row in each scan (resolved beyond about %.2g at 4 seeds a row): %s. "
      "These are the default.ini scene's numbers; the knob that acts there need not be the one that acts in "
      "each figure's scene.\n" % (z_needed(6), "; ".join(knob) if knob else NOT_RUN))
    return "\n".join(L) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--plan", action="store_true", help="print the parts and their quick lengths")
    ap.add_argument("--headless", default="build/vlayer-headless")
    ap.add_argument("--sweeps", default="presets/sweeps")
    ap.add_argument("--runs", default="runs/repro")
    ap.add_argument("--out", default="docs/reproduction")
    ap.add_argument("--doc", default="docs/reproduction.md")
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--wall-s", type=float, default=0)
    ap.add_argument("--jobs", default="2")
    ap.add_argument("--commit", default="")
    ap.add_argument("--parts", default="")
    ap.add_argument("--no-plots", action="store_true")
    args = ap.parse_args()
    if args.plan:
        for name, _, qd, qw in PARTS:
            print("%s\t%s\t%g\t%g" % (name, os.path.join(args.sweeps, "repro-%s.ini" % name), qd, qw))
        return
    analyse(args)


if __name__ == "__main__":
    main()
