/* bench_accuracy.c -- run time against error (docs/accuracy.md).
 *
 *   bench_accuracy [a|b|c|d ...] [--quick]
 *
 * For each integrator (verlet, verlet-predict, verlet-edge, verlet-predict-edge) and dt/t_c in {1/10, 1/20,
 * 1/30, 1/50, 1/100, 1/200} it prints one TSV row per measured quantity:
 *
 *   part integrator steps_per_contact quantity value reference error cpu_s stat_err
 *
 * error is relative: |value - reference| / |reference| (mean over the
 * contact-start phases where there are phases). cpu_s is the CPU time of
 * the runs behind that row (the cpu time on an idle core; CPU time because
 * the machine is shared). stat_err is the statistical standard error of
 * `value` (block averages) where the quantity is a time average, else 0.
 *
 * (a) head-on binary collisions, frictionless, no gravity, plates at rest:
 *     ss, sL, LL, s-plate, L-plate at 0.5 m/s, PHASES contact-start phases
 *     relative to the step grid. Restitution from the free-flight velocities,
 *     contact time from the free-flight lines extrapolated to touching;
 *     the reference is the linear spring-dashpot's exact e and t_c.
 * (b) an elastic (e = 1), frictionless bidisperse gas between plates at rest,
 *     no gravity: relative change of the total energy (kinetic + elastic
 *     energy of the overlaps) over GAS_DURATION_S; reference 0, so the row's
 *     error is |dE| / E0 (relative already).
 * (c) the fig2 scene (116 large, 2595 small, L = 160 mm; in --quick a
 *     same-density 80 mm box): T_s, T_L (m <v_x^2> averaged over x and y)
 *     and G_LL at contact, averaged over FIG2_SAMPLE_PERIODS periods after
 *     FIG2_WARM_PERIODS; reference: the same scene at dt = t_c/500.
 * (d) an oblique small-on-large impact with history friction (size ratio
 *     3.33, mu = 0.2), tangential/normal speed 0.5 (stick-slip) and 2
 *     (gross sliding): the small sphere's rebound spin and tangential velocity
 *     against dt = t_c/5000 (its own convergence is printed as ref_check).
 */
#include "bench.h"

#define IMPACT_SPEED_M_S 0.5          /* approach speed of the collisions [m/s] */
#define PHASES 16                     /* contact-start phases per collision */
#define COLLISION_BOX_M 0.048         /* box side for the two-body scenes [m] */
#define GAS_BOX_M 0.060               /* box side of the elastic gas [m] */
#define GAS_SPEED_M_S 0.3             /* rms initial speed of the gas [m/s] */
#define GAS_DURATION_S 0.1            /* simulated time of the energy test [s] (2000 t_c) */
#define GAS_SAMPLES 50                /* energy samples over the run */
#define FIG2_WARM_PERIODS 3           /* untimed drive periods before sampling */
#define FIG2_SAMPLE_PERIODS 6         /* periods averaged over */
#define FIG2_SAMPLE_DT_S 2.0e-4       /* sampling interval [s] (4 t_c) */
#define FIG2_BLOCKS 6                 /* blocks for the standard error */
#define GCONTACT_HALF_WIDTH_M 0.2e-3  /* G_LL(contact): r in 2 r_L +- this [m] */
#define REF_STEPS_PER_CONTACT 500.0   /* reference of (c) */
#define OBLIQUE_REF_STEPS 5000.0      /* reference of (d) */
#define OBLIQUE_PHASES 8

static const double spc_list[] = { 10, 20, 30, 50, 100, 200 };
#define N_SPC (sizeof spc_list / sizeof spc_list[0])
static const vl_integrator integrators[] = { VL_INTEGRATOR_VERLET, VL_INTEGRATOR_VERLET_PREDICT,
                                             VL_INTEGRATOR_VERLET_EDGE,
                                             VL_INTEGRATOR_VERLET_PREDICT_EDGE };
static const char *integrator_names[] = { "verlet", "verlet-predict", "verlet-edge",
                                          "verlet-predict-edge" };
#define N_INTEG (int)(sizeof integrators / sizeof integrators[0])

static int quick;

static void die(const char *what, const char *msg)
{
    fprintf(stderr, "bench_accuracy: %s: %s\n", what, msg);
    exit(1);
}

static void row(char part, int integ, double spc, const char *q, double value, double ref,
                double err, double cpu, double stat)
{
    printf("%c\t%s\t%g\t%s\t%.10g\t%.10g\t%.4g\t%.4g\t%.3g\n", part, integrator_names[integ], spc,
           q, value, ref, err, cpu, stat);
    fflush(stdout);
}

/* slot of a stable id in the current storage order */
static size_t slot_of(const vl_particles *p, uint32_t id)
{
    for (size_t i = 0; i < p->n; i++)
        if (p->id[i] == id) return i;
    die("slot_of", "id not found");
    return 0;
}

/* ------------------------------------------------------- two-body scenes */

/* Two spheres (or one, for a plate) in mid-gap, no gravity, plates at rest.
 * species of sphere A and B: 0 large, 1 small; b < 0: one sphere, plate. */
static vl_scene two_body_scene(int a, int b, int integ, double spc)
{
    vl_scene s = vl_scene_default();
    s.lx_m = s.ly_m = COLLISION_BOX_M;
    s.gamma = 0.0;
    s.gravity_m_s2 = 0.0;
    s.friction = s.friction_wall = 0.0;
    s.species[0].count = (a == 0) + (b == 0);
    s.species[1].count = (a == 1) + (b == 1);
    s.steps_per_contact = spc;
    s.integrator = integrators[integ];
    /* the set-up moves spheres through each other's random start places */
    s.max_overlap_fraction = 1.0;
    return s;
}

typedef struct collision {
    double e;      /* measured restitution [1] */
    double t_c;    /* measured contact time [s] */
} collision;

/* Head-on collision with the contact starting `phase` of a step after a
 * step boundary (in the continuous free flight). */
static collision head_on(int a, int b, int integ, double spc, double phase)
{
    vl_scene s = two_body_scene(a, b, integ, spc);
    bench_world bw;
    vl_status st;
    if (bench_world_open(&bw, &s, &st)) die("two-body scene", st.message);
    vl_world *w = bw.w;
    const double dt = vl_world_dt(w), v = IMPACT_SPEED_M_S;
    const double zc = 0.5 * s.gap_m, xc = 0.5 * s.lx_m, yc = 0.5 * s.ly_m;
    const double ra = s.species[a].radius_m;
    /* free flight of (LEAD_STEPS - phase) steps before touching */
    const double lead = (5.0 - phase) * dt * v;
    double ra_rb;
    if (b >= 0) {
        const double rb = s.species[b].radius_m;
        ra_rb = ra + rb;
        double pa[3] = { xc - 0.5 * (ra_rb + lead), yc, zc }, va[3] = { 0.5 * v, 0, 0 };
        double pb[3] = { xc + 0.5 * (ra_rb + lead), yc, zc }, vb[3] = { -0.5 * v, 0, 0 };
        vl_world_set_particle(w, 0, pa, va, NULL);
        if (vl_world_set_particle(w, 1, pb, vb, NULL) != VL_OK) die("set-up", vl_world_status(w)->message);
    } else {
        ra_rb = ra;
        double pa[3] = { xc, yc, ra + lead }, va[3] = { 0, 0, -v };
        if (vl_world_set_particle(w, 0, pa, va, NULL) != VL_OK) die("set-up", vl_world_status(w)->message);
    }
    /* s(t) = separation of the surfaces along the line of approach, u its rate */
    double prev_s = lead, t_in = NAN, t_out = NAN, u_out = 0.0;
    int inside = 0;
    const uint64_t max_steps = (uint64_t)(20.0 * spc) + 100;
    for (uint64_t k = 0; k < max_steps; k++) {
        if (vl_world_step(w, 1) != VL_OK) die("collision", vl_world_status(w)->message);
        vl_particles p = vl_world_particles(w);
        size_t i = slot_of(&p, 0);
        double gap_s, rate;
        if (b >= 0) {
            size_t j = slot_of(&p, 1);
            double xi = p.x[i] + p.image_x[i] * s.lx_m, xj = p.x[j] + p.image_x[j] * s.lx_m;
            gap_s = (xj - xi) - ra_rb;
            rate = p.vx[j] - p.vx[i];
        } else {
            gap_s = p.z[i] - ra;
            rate = p.vz[i];
        }
        double t = vl_world_time(w);
        if (!inside && gap_s < 0.0) {
            /* the incoming free-flight line through the last outside point */
            t_in = t - dt + prev_s / v;
            inside = 1;
        } else if (inside && gap_s >= 0.0) {
            /* first point outside: from here the flight is free at `rate`
             * (the next half kick sees zero force); extrapolate back */
            u_out = rate;
            t_out = t - gap_s / rate;
            break;
        }
        prev_s = gap_s;
    }
    bench_world_close(&bw);
    collision c = { u_out / v, t_out - t_in };
    if (!isfinite(c.t_c)) die("collision", "the spheres never separated");
    return c;
}

static void part_a(void)
{
    static const int pa[] = { 1, 1, 0, 1, 0 }, pb[] = { 1, 0, 0, -1, -1 };
    static const char *names[] = { "ss", "sL", "LL", "s-plate", "L-plate" };
    vl_scene s0 = vl_scene_default();
    const double e = s0.restitution, tc = s0.contact_time_s;
    for (int ig = 0; ig < N_INTEG; ig++)
        for (size_t k = 0; k < N_SPC; k++) {
            double spc = spc_list[k];
            double se = 0.0, st = 0.0, we = 0.0, wt = 0.0, sev = 0.0, stv = 0.0;
            int count = 0;
            double t0 = bench_cpu_s();
            for (int pt = 0; pt < 5; pt++)
                for (int ph = 0; ph < PHASES; ph++) {
                    collision c = head_on(pa[pt], pb[pt], ig, spc, (ph + 0.5) / PHASES);
                    double ee = fabs(c.e - e) / e, et = fabs(c.t_c - tc) / tc;
                    se += ee; st += et; sev += c.e; stv += c.t_c;
                    if (ee > we) we = ee;
                    if (et > wt) wt = et;
                    count++;
                }
            double cpu = bench_cpu_s() - t0;
            (void)names;
            row('a', ig, spc, "restitution", sev / count, e, se / count, cpu, 0);
            row('a', ig, spc, "restitution_worst", NAN, e, we, cpu, 0);
            row('a', ig, spc, "contact_time", stv / count, tc, st / count, cpu, 0);
            row('a', ig, spc, "contact_time_worst", NAN, tc, wt, cpu, 0);
        }
}

/* --------------------------------------------------------- elastic gas */

/* kinetic + elastic energy of the overlaps [J]; plates at rest at 0 and gap */
static double gas_energy(const vl_world *w, const vl_scene *s)
{
    vl_particles p = vl_world_particles(w);
    double ke, pe;
    vl_world_energy(w, &ke, &pe);
    double el = 0.0;
    for (size_t i = 0; i < p.n; i++) {
        int si = p.species[i];
        double kw = vl_scene_contact_law(s, si, -1).k_n_N_m;
        double db = p.radius[i] - p.z[i], dtp = p.radius[i] - (s->gap_m - p.z[i]);
        if (db > 0) el += 0.5 * kw * db * db;
        if (dtp > 0) el += 0.5 * kw * dtp * dtp;
        for (size_t j = i + 1; j < p.n; j++) {
            double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], dz = p.z[j] - p.z[i];
            dx -= s->lx_m * nearbyint(dx / s->lx_m);
            dy -= s->ly_m * nearbyint(dy / s->ly_m);
            double rs = p.radius[i] + p.radius[j];
            double r2 = dx * dx + dy * dy + dz * dz;
            if (r2 >= rs * rs) continue;
            double d = rs - sqrt(r2);
            el += 0.5 * vl_scene_contact_law(s, si, p.species[j]).k_n_N_m * d * d;
        }
    }
    return ke + pe + el; /* pe = 0: no gravity */
}

static void part_b(void)
{
    for (int ig = 0; ig < N_INTEG; ig++)
        for (size_t k = 0; k < N_SPC; k++) {
            double spc = spc_list[k];
            vl_scene s = vl_scene_default();
            s.lx_m = s.ly_m = GAS_BOX_M;
            s.gamma = 0.0;
            s.gravity_m_s2 = 0.0;
            s.friction = s.friction_wall = 0.0;
            s.restitution = s.restitution_wall = 1.0;
            s.initial_speed_m_s = GAS_SPEED_M_S;
            s.steps_per_contact = spc;
            s.integrator = integrators[ig];
            bench_world bw;
            vl_status st;
            if (bench_world_open(&bw, &s, &st)) die("gas scene", st.message);
            double e0 = gas_energy(bw.w, &s), worst = 0.0;
            uint64_t steps = (uint64_t)llround(GAS_DURATION_S / vl_world_dt(bw.w));
            double cpu = 0.0;
            for (int m = 1; m <= GAS_SAMPLES; m++) {
                uint64_t target = steps * (uint64_t)m / GAS_SAMPLES;
                double t0 = bench_cpu_s();
                if (vl_world_step(bw.w, target - vl_world_steps(bw.w)) != VL_OK)
                    die("gas", vl_world_status(bw.w)->message);
                cpu += bench_cpu_s() - t0;
                double d = fabs(gas_energy(bw.w, &s) - e0) / e0;
                if (d > worst) worst = d;
            }
            double e1 = gas_energy(bw.w, &s);
            bench_world_close(&bw);
            row('b', ig, spc, "energy_drift", (e1 - e0) / e0, 0.0, fabs(e1 - e0) / e0, cpu, 0);
            row('b', ig, spc, "energy_max_dev", worst, 0.0, worst, cpu, 0);
        }
}

/* ------------------------------------------------------ fig2 observables */

typedef struct fig2_obs {
    double T_s, T_L, G;          /* means [J], [J], [1] */
    double se_Ts, se_TL, se_G;   /* standard errors from blocks */
    double cpu;                 /* [s] */
} fig2_obs;

static double block_se(const double *b, int nb)
{
    double m = 0.0, v = 0.0;
    for (int i = 0; i < nb; i++) m += b[i];
    m /= nb;
    for (int i = 0; i < nb; i++) v += (b[i] - m) * (b[i] - m);
    return sqrt(v / (nb - 1) / nb);
}

static fig2_obs fig2_run(int integ, double spc)
{
    vl_scene s = quick ? bench_scene_fig2(0.25) : bench_scene_fig2(1.0);
    s.steps_per_contact = spc;
    s.integrator = integrators[integ];
    bench_world bw;
    vl_status st;
    if (bench_world_open(&bw, &s, &st)) die("fig2 scene", st.message);
    vl_world *w = bw.w;
    const double dt = vl_world_dt(w), period = 1.0 / s.frequency_Hz;
    const uint64_t every = (uint64_t)llround(FIG2_SAMPLE_DT_S / dt);
    const int warm = quick ? 1 : FIG2_WARM_PERIODS, sampled = quick ? 2 : FIG2_SAMPLE_PERIODS;
    const uint64_t warm_steps = (uint64_t)llround(warm * period / dt);
    const uint64_t n_samples = (uint64_t)llround(sampled * period / FIG2_SAMPLE_DT_S);
    const double rL = s.species[0].radius_m, area = s.lx_m * s.ly_m;
    const double r1 = 2 * rL - GCONTACT_HALF_WIDTH_M, r2 = 2 * rL + GCONTACT_HALF_WIDTH_M;
    const double nL = (double)s.species[0].count;
    /* pairs expected in the ring for an ideal gas of nL points */
    const double ideal = 0.5 * nL * (nL - 1) * M_PI * (r2 * r2 - r1 * r1) / area;
    double t0 = bench_cpu_s();
    if (vl_world_step(w, warm_steps) != VL_OK) die("fig2", vl_world_status(w)->message);
    double bTs[FIG2_BLOCKS] = { 0 }, bTL[FIG2_BLOCKS] = { 0 }, bG[FIG2_BLOCKS] = { 0 };
    uint64_t per_block = n_samples / FIG2_BLOCKS;
    for (uint64_t m = 0; m < per_block * FIG2_BLOCKS; m++) {
        if (vl_world_step(w, every) != VL_OK) die("fig2", vl_world_status(w)->message);
        vl_particles p = vl_world_particles(w);
        double sum[2] = { 0, 0 };
        size_t cnt[2] = { 0, 0 };
        for (size_t i = 0; i < p.n; i++) {
            int k = p.species[i];
            sum[k] += 0.5 * p.mass[i] * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]);
            cnt[k]++;
        }
        uint64_t pairs = 0;
        for (size_t i = 0; i < p.n; i++) {
            if (p.species[i] != 0) continue;
            for (size_t j = i + 1; j < p.n; j++) {
                if (p.species[j] != 0) continue;
                double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
                dx -= s.lx_m * nearbyint(dx / s.lx_m);
                dy -= s.ly_m * nearbyint(dy / s.ly_m);
                double rr = dx * dx + dy * dy;
                if (rr >= r1 * r1 && rr < r2 * r2) pairs++;
            }
        }
        int blk = (int)(m / per_block);
        bTL[blk] += sum[0] / (double)cnt[0] / (double)per_block;
        bTs[blk] += sum[1] / (double)cnt[1] / (double)per_block;
        bG[blk] += (double)pairs / ideal / (double)per_block;
    }
    fig2_obs o;
    o.cpu = bench_cpu_s() - t0;
    o.T_s = o.T_L = o.G = 0.0;
    for (int i = 0; i < FIG2_BLOCKS; i++) {
        o.T_s += bTs[i] / FIG2_BLOCKS;
        o.T_L += bTL[i] / FIG2_BLOCKS;
        o.G += bG[i] / FIG2_BLOCKS;
    }
    o.se_Ts = block_se(bTs, FIG2_BLOCKS);
    o.se_TL = block_se(bTL, FIG2_BLOCKS);
    o.se_G = block_se(bG, FIG2_BLOCKS);
    bench_world_close(&bw);
    return o;
}

static void part_c(void)
{
    fprintf(stderr, "bench_accuracy: (c) reference run at dt = t_c/%g ...\n", REF_STEPS_PER_CONTACT);
    fig2_obs ref = fig2_run(VL_INTEGRATOR_VERLET, REF_STEPS_PER_CONTACT);
    row('c', 0, REF_STEPS_PER_CONTACT, "T_s", ref.T_s, ref.T_s, 0, ref.cpu, ref.se_Ts);
    row('c', 0, REF_STEPS_PER_CONTACT, "T_L", ref.T_L, ref.T_L, 0, ref.cpu, ref.se_TL);
    row('c', 0, REF_STEPS_PER_CONTACT, "G_LL_contact", ref.G, ref.G, 0, ref.cpu, ref.se_G);
    for (int ig = 0; ig < N_INTEG; ig++)
        for (size_t k = 0; k < N_SPC; k++) {
            double spc = spc_list[k];
            fig2_obs o = fig2_run(ig, spc);
            row('c', ig, spc, "T_s", o.T_s, ref.T_s, fabs(o.T_s - ref.T_s) / ref.T_s, o.cpu, o.se_Ts);
            row('c', ig, spc, "T_L", o.T_L, ref.T_L, fabs(o.T_L - ref.T_L) / ref.T_L, o.cpu, o.se_TL);
            row('c', ig, spc, "G_LL_contact", o.G, ref.G, fabs(o.G - ref.G) / ref.G, o.cpu, o.se_G);
        }
}

/* ------------------------------------------------------ oblique impact */

typedef struct rebound {
    double spin;   /* small sphere's spin about z after the impact [rad/s] */
    double vt;     /* small sphere's tangential (y) velocity after [m/s] */
} rebound;

/* Small sphere (id 1) on a resting large one (id 0): normal along -x,
 * tangential along +y, both in mid-gap so no plate is touched. */
static rebound oblique(int integ, double spc, double ratio, double phase)
{
    vl_scene s = two_body_scene(0, 1, integ, spc);
    s.friction = s.friction_wall = 0.2;
    s.tangential = VL_TANGENTIAL_HISTORY;
    bench_world bw;
    vl_status st;
    if (bench_world_open(&bw, &s, &st)) die("oblique scene", st.message);
    vl_world *w = bw.w;
    const double dt = vl_world_dt(w), vn = IMPACT_SPEED_M_S, vt = ratio * vn;
    const double rL = s.species[0].radius_m, rs = s.species[1].radius_m;
    const double zc = 0.5 * s.gap_m, xc = 0.5 * s.lx_m, yc = 0.5 * s.ly_m;
    const double lead = (5.0 - phase) * dt * vn;
    double pl[3] = { xc - 0.5 * (rL + rs), yc, zc }, z3[3] = { 0, 0, 0 };
    double ps[3] = { xc + 0.5 * (rL + rs) + lead, yc - vt * (lead / vn), zc }, vs[3] = { -vn, vt, 0 };
    vl_world_set_particle(w, 0, pl, z3, z3);
    if (vl_world_set_particle(w, 1, ps, vs, z3) != VL_OK) die("set-up", vl_world_status(w)->message);
    /* run until well past the contact: 5 lead steps + contact + margin */
    uint64_t steps = (uint64_t)llround(3.0 * spc) + 20;
    if (vl_world_step(w, steps) != VL_OK) die("oblique", vl_world_status(w)->message);
    vl_particles p = vl_world_particles(w);
    size_t i = slot_of(&p, 1);
    rebound r = { p.wz[i], p.vy[i] };
    vl_counters c = vl_world_counters(w);
    if (c.contacts != 0) die("oblique", "still in contact at the end");
    bench_world_close(&bw);
    return r;
}

static void part_d(void)
{
    static const double ratios[] = { 0.5, 2.0 };
    for (int q = 0; q < 2; q++) {
        double ratio = ratios[q];
        rebound ref = oblique(VL_INTEGRATOR_VERLET, OBLIQUE_REF_STEPS, ratio, 0.5);
        rebound half = oblique(VL_INTEGRATOR_VERLET, 0.5 * OBLIQUE_REF_STEPS, ratio, 0.5);
        char qs[48], qv[48];
        snprintf(qs, sizeof qs, "spin_vt/vn=%g", ratio);
        snprintf(qv, sizeof qv, "vt_vt/vn=%g", ratio);
        /* how converged the reference is: its change from t_c/2500 */
        printf("# d ref_check %s: %.10g (t_c/%g) vs %.10g (t_c/%g), rel diff %.2g\n", qs, ref.spin,
               OBLIQUE_REF_STEPS, half.spin, 0.5 * OBLIQUE_REF_STEPS, fabs(ref.spin - half.spin) / fabs(ref.spin));
        printf("# d ref_check %s: %.10g vs %.10g, rel diff %.2g\n", qv, ref.vt, half.vt,
               fabs(ref.vt - half.vt) / fabs(ref.vt));
        for (int ig = 0; ig < N_INTEG; ig++)
            for (size_t k = 0; k < N_SPC; k++) {
                double spc = spc_list[k];
                double es = 0.0, ev = 0.0, ms = 0.0, mv = 0.0;
                double t0 = bench_cpu_s();
                for (int ph = 0; ph < OBLIQUE_PHASES; ph++) {
                    rebound r = oblique(ig, spc, ratio, (ph + 0.5) / OBLIQUE_PHASES);
                    es += fabs(r.spin - ref.spin) / fabs(ref.spin) / OBLIQUE_PHASES;
                    ev += fabs(r.vt - ref.vt) / fabs(ref.vt) / OBLIQUE_PHASES;
                    ms += r.spin / OBLIQUE_PHASES;
                    mv += r.vt / OBLIQUE_PHASES;
                }
                double cpu = bench_cpu_s() - t0;
                row('d', ig, spc, qs, ms, ref.spin, es, cpu, 0);
                row('d', ig, spc, qv, mv, ref.vt, ev, cpu, 0);
            }
    }
}

int main(int argc, char **argv)
{
    int want[4] = { 0, 0, 0, 0 }, any = 0;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--quick")) quick = 1;
        else if (strlen(argv[i]) == 1 && argv[i][0] >= 'a' && argv[i][0] <= 'd') {
            want[argv[i][0] - 'a'] = 1;
            any = 1;
        } else {
            fprintf(stderr, "usage: bench_accuracy [a|b|c|d ...] [--quick]\n");
            return 2;
        }
    }
    if (!any) want[0] = want[1] = want[2] = want[3] = 1;
    printf("# part\tintegrator\tsteps_per_contact\tquantity\tvalue\treference\trel_error\tcpu_s\tstat_err\n");
    if (want[0]) part_a();
    if (want[1]) part_b();
    if (want[3]) part_d();
    if (want[2]) part_c();
    return 0;
}
