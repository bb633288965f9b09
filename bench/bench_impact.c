/* bench_impact.c -- which tangential model to trust: the oblique-impact
 * benchmark of Chung & Ooi (2011), Granular Matter 13, 643-656, Test 4.
 *
 * One sphere hits a flat wall (vlayer's bottom plate at rest, gravity 0) at
 * 3.9 m/s with an incidence theta of 5..85 degrees from the normal and no
 * initial spin; after the contact we read, against theta:
 *   e_t     the tangential restitution of the centre, v_t' / v_t (the
 *           benchmark's definition);
 *   e_tc    that of the contact point, u' / u, u = v_t - omega_y R;
 *   spin    the rebound angular velocity in the benchmark's sign: negative is
 *           the sense sliding friction drives (forward rolling), -omega_y here;
 *   rebound the contact patch's rebound angle atan(u' / v_n') [deg];
 *   slip    the fraction of the contact's steps at the Coulomb cap (gross
 *           slip), from the velocity changes: both forces of a step at the
 *           cap give |dv_t| = mu |dv_n| exactly.
 * The normal law is the linear spring-dashpot at the benchmark's e; the
 * tangential one is each of vlayer's models with its knobs swept.
 *
 * Analytic limits (rigid sphere, columns *_slide, *_roll, *_visc):
 *   gross sliding (tan theta >= 7/2 mu (1+e)): the tangential impulse is
 *     mu (1+e) m v_n, so e_t = 1 - mu (1+e) cot theta and
 *     spin = -5 mu (1+e) v cos theta / (2R);
 *   rolling (rigid, no tangential compliance): e_t = 5/7,
 *     spin = -(5/7) v sin theta / R;
 *   Coulomb model with its cap never reached: du/dt = -(7/2) gamma_t u / m
 *     over the contact time, and gamma_t t_c / m = 2 (gamma_t/gamma_n) |ln e|,
 *     so u'/u = e^(7 gamma_t/gamma_n) and e_t = 1 - (2/7)(1 - e^(7 gamma_t/gamma_n)),
 *     whatever mu is.
 *
 *   bench_impact [--spc N] [--phases N] [--tc-scale X]
 * writes the table on stdout (docs/bench/impact.tsv). The results do not
 * depend on the contact time: with k_n ~ m/t_c^2 and gamma ~ m/t_c every
 * ratio above is scale-free, and t_c only sets the overlap; --tc-scale
 * multiplies t_c to check that. */
#include "bench.h"

#include <stdint.h>

/* ---- The benchmark's sphere (Chung & Ooi Test 4; docs/impact.md gives the
 * sources). Alumina: E and nu set only the contact time here. */
#define IMPACT_RADIUS_M 2.5e-3          /* R [m] */
#define IMPACT_DENSITY_KG_M3 4000.0     /* aluminium oxide [kg/m^3] */
#define IMPACT_YOUNG_PA 3.8e11          /* aluminium oxide E [Pa] */
#define IMPACT_POISSON 0.23             /* aluminium oxide nu [1] */
#define IMPACT_SPEED_M_S 3.9            /* resultant incident speed [m/s] */
#define IMPACT_MU 0.092                 /* sphere-wall friction [1] */
#define IMPACT_E 0.98                   /* normal restitution [1] */
#define PAPER_E 0.9                     /* the depletion paper's e, for the knob rows [1] */
#define LAYER_MU 0.2                    /* vlayer's default friction (docs/model.md) [1] */

/* Hertz contact duration of a sphere on a rigid flat, t = 2.94 delta_max / v
 * with delta_max = (15 m v^2 / (16 E* R^1/2))^(2/5) (Johnson, Contact
 * Mechanics, ch. 11): the linear law gets the Hertzian duration of the
 * normal impact, so the overlaps are the real ones. */
#define HERTZ_DURATION_FACTOR 2.94      /* t_c v / delta_max [1] */

/* ---- Geometry and numerics of the set-up */
#define IMPACT_BOX_M 0.040              /* box side: twice measure.gr_rmax's default [m] */
#define IMPACT_GAP_OVER_R 4.0           /* plates 2 diameters apart: the top one is never reached [1] */
#define IMPACT_SPC 200.0                /* steps per contact time (the default scene uses 50) */
#define IMPACT_PHASES 4                 /* contact-start phases on the step grid, averaged */
#define IMPACT_LEAD_STEPS 3.0           /* steps of free flight before the contact [1] */
#define IMPACT_MAX_STEPS_OVER_SPC 20.0  /* give up after this many contact times [1] */
#define IMPACT_AFTER_STEPS 3            /* steps run after the separation [1] */
#define IMPACT_CAP_TOL 1e-6             /* |dv_t| >= mu |dv_n| (1 - this): at the cap [1] */
#define MINDLIN_KT_KN (2.0 * (1.0 - IMPACT_POISSON) / (2.0 - IMPACT_POISSON))
                                        /* Mindlin's tangential/normal stiffness ratio [1] */

static void die(const char *what, const char *why)
{
    fprintf(stderr, "bench_impact: %s: %s\n", what, why);
    exit(1);
}

/* The knobs of one curve. */
typedef struct knobs {
    const char *name;   /* the curve's label in the table */
    vl_tangential model;
    double gt_gn;       /* gamma_t / gamma_n [1] */
    double kt_kn;       /* k_t / k_n [1] (history) */
    double mu;          /* [1] */
    double e;           /* [1] */
} knobs;

/* The sweep: both models at the benchmark's mu and e with the brief's knobs,
 * then the rows that show which knob sets the friction (mu, and the e that
 * sets gamma_n), then the layer's own contact laws. */
static const knobs sets[] = {
    { "coulomb_gt0.25", VL_TANGENTIAL_COULOMB, 0.25, 2.0 / 7.0, IMPACT_MU, IMPACT_E },
    { "coulomb_gt0.5", VL_TANGENTIAL_COULOMB, 0.5, 2.0 / 7.0, IMPACT_MU, IMPACT_E },
    { "coulomb_gt1", VL_TANGENTIAL_COULOMB, 1.0, 2.0 / 7.0, IMPACT_MU, IMPACT_E },
    { "history_kt2/7", VL_TANGENTIAL_HISTORY, 0.5, 2.0 / 7.0, IMPACT_MU, IMPACT_E },
    { "history_kt1", VL_TANGENTIAL_HISTORY, 0.5, 1.0, IMPACT_MU, IMPACT_E },
    { "history_ktmindlin", VL_TANGENTIAL_HISTORY, 0.5, MINDLIN_KT_KN, IMPACT_MU, IMPACT_E },
    { "history_kt2/7_gt0", VL_TANGENTIAL_HISTORY, 0.0, 2.0 / 7.0, IMPACT_MU, IMPACT_E },
    { "coulomb_gt0.5_mu0.5", VL_TANGENTIAL_COULOMB, 0.5, 2.0 / 7.0, 0.5, IMPACT_E },
    { "history_kt2/7_mu0.5", VL_TANGENTIAL_HISTORY, 0.5, 2.0 / 7.0, 0.5, IMPACT_E },
    { "coulomb_gt0.5_e0.9", VL_TANGENTIAL_COULOMB, 0.5, 2.0 / 7.0, IMPACT_MU, PAPER_E },
    { "history_kt2/7_e0.9", VL_TANGENTIAL_HISTORY, 0.5, 2.0 / 7.0, IMPACT_MU, PAPER_E },
    /* the layer's own contacts: vlayer's defaults, and lammps-parity's ratios */
    { "coulomb_vlayer_default", VL_TANGENTIAL_COULOMB, 0.5, 2.0 / 7.0, LAYER_MU, PAPER_E },
    { "history_lammps_parity", VL_TANGENTIAL_HISTORY, 0.5, 2.0 / 7.0, LAYER_MU, PAPER_E },
};

/* Hertz duration of the normal impact at the benchmark's speed [s]. */
static double impact_contact_time(void)
{
    const double m = IMPACT_DENSITY_KG_M3 * 4.0 / 3.0 * M_PI * pow(IMPACT_RADIUS_M, 3);
    const double e_star = IMPACT_YOUNG_PA / (1.0 - IMPACT_POISSON * IMPACT_POISSON); /* rigid flat */
    const double v = IMPACT_SPEED_M_S;
    const double delta_max = pow(15.0 * m * v * v / (16.0 * e_star * sqrt(IMPACT_RADIUS_M)), 0.4);
    return HERTZ_DURATION_FACTOR * delta_max / v;
}

static double tc_scale = 1.0; /* --tc-scale: multiplies the contact time [1] */

static vl_scene impact_scene(const knobs *k, double spc)
{
    vl_scene s = vl_scene_default();
    s.n_species = 1;
    s.species[0] = (vl_species){ IMPACT_RADIUS_M, IMPACT_DENSITY_KG_M3, 1, 0.0 };
    s.lx_m = s.ly_m = IMPACT_BOX_M;
    s.gap_m = IMPACT_GAP_OVER_R * IMPACT_RADIUS_M;
    s.gamma = 0.0;          /* plates at rest */
    s.gravity_m_s2 = 0.0;   /* the benchmark has none */
    s.restitution = s.restitution_wall = k->e;
    s.contact_time_s = tc_scale * impact_contact_time();
    s.steps_per_contact = spc;
    s.friction = s.friction_wall = k->mu;
    s.tangential = k->model;
    s.tangential_stiffness = k->kt_kn;
    s.tangential_damping = k->gt_gn;
    return s;
}

/* What one impact gives. */
typedef struct impact {
    double e_n, e_t, e_tc, spin, rebound_deg, slip;
} impact;

/* One impact at incidence theta [rad], the contact starting at `phase` of a
 * step. The sphere moves along +x and down; the plate is the bottom one. */
static impact impact_run(const knobs *k, double theta, double spc, double phase)
{
    vl_scene s = impact_scene(k, spc);
    bench_world bw;
    vl_status st;
    if (bench_world_open(&bw, &s, &st)) die("scene", st.message);
    vl_world *w = bw.w;
    const double R = IMPACT_RADIUS_M, dt = vl_world_dt(w);
    const double vn = IMPACT_SPEED_M_S * cos(theta), vt = IMPACT_SPEED_M_S * sin(theta);
    double zb, vzb;
    vl_world_plates(w, &zb, &vzb);
    const double lead = (IMPACT_LEAD_STEPS + phase) * dt * vn; /* gap before the contact [m] */
    double pos[3] = { 0.5 * s.lx_m, 0.5 * s.ly_m, zb + R + lead };
    double vel[3] = { vt, 0.0, -vn }, spin0[3] = { 0.0, 0.0, 0.0 };
    if (vl_world_set_particle(w, 0, pos, vel, spin0) != VL_OK)
        die("set-up", vl_world_status(w)->message);
    const uint64_t max_steps = (uint64_t)(IMPACT_MAX_STEPS_OVER_SPC * spc);
    int touched = 0;
    uint64_t in_contact = 0, capped = 0;
    vl_particles p = vl_world_particles(w);
    double vx_prev = p.vx[0], vz_prev = p.vz[0];
    for (uint64_t n = 0;; n++) {
        if (n > max_steps) die("impact", "no separation within the step limit");
        if (vl_world_step(w, 1) != VL_OK) die("impact", vl_world_status(w)->message);
        p = vl_world_particles(w);
        const double dvx = p.vx[0] - vx_prev, dvz = p.vz[0] - vz_prev;
        vx_prev = p.vx[0];
        vz_prev = p.vz[0];
        const int touching = p.z[0] - zb < R;
        if (touching || dvz != 0.0) { /* a step whose kick held a contact force */
            touched = 1;
            in_contact++;
            if (fabs(dvx) >= k->mu * fabs(dvz) * (1.0 - IMPACT_CAP_TOL)) capped++;
        }
        if (touched && !touching && p.vz[0] > 0.0) break;
    }
    if (vl_world_step(w, IMPACT_AFTER_STEPS) != VL_OK) die("impact", vl_world_status(w)->message);
    p = vl_world_particles(w);
    const double u0 = vt, u1 = p.vx[0] - p.wy[0] * R;
    impact r;
    r.e_n = p.vz[0] / vn;
    r.e_t = vt > 0.0 ? p.vx[0] / vt : NAN;
    r.e_tc = vt > 0.0 ? u1 / u0 : NAN;
    r.spin = -p.wy[0];
    r.rebound_deg = atan2(u1, p.vz[0]) * 180.0 / M_PI;
    r.slip = in_contact ? (double)capped / (double)in_contact : NAN;
    bench_world_close(&bw);
    return r;
}

int main(int argc, char **argv)
{
    double spc = IMPACT_SPC;
    int phases = IMPACT_PHASES;
    for (int i = 1; i < argc; i++) {
        if (!strcmp(argv[i], "--spc") && i + 1 < argc) spc = atof(argv[++i]);
        else if (!strcmp(argv[i], "--phases") && i + 1 < argc) phases = atoi(argv[++i]);
        else if (!strcmp(argv[i], "--tc-scale") && i + 1 < argc) tc_scale = atof(argv[++i]);
        else {
            fprintf(stderr, "usage: bench_impact [--spc STEPS_PER_CONTACT] [--phases N] [--tc-scale X]\n");
            return 2;
        }
    }
    if (!(spc >= 1.0) || phases < 1 || !(tc_scale > 0.0))
        die("arguments", "--spc >= 1, --phases >= 1 and --tc-scale > 0");
    const double R = IMPACT_RADIUS_M, v = IMPACT_SPEED_M_S;
    const double t_c = tc_scale * impact_contact_time();
    printf("# Oblique impact of a sphere on a flat wall: Chung & Ooi (2011), Granular Matter 13, 643, Test 4\n");
    printf("# R = %g m, density %g kg/m^3, v = %g m/s at incidence theta from the normal, no initial spin,\n",
           R, IMPACT_DENSITY_KG_M3, v);
    printf("# gravity 0, plate at rest; linear normal law, t_c = %.4g s (%g x the Hertz duration at normal incidence), "
           "dt = t_c/%g, %d contact-start phases averaged\n", t_c, tc_scale, spc, phases);
    printf("# e_t = v_t'/v_t (centre), e_tc = u'/u (contact point), spin [rad/s] negative = the sense sliding "
           "friction drives, rebound = atan(u'/v_n') [deg],\n");
    printf("# slip = fraction of the contact's steps at the Coulomb cap; *_spread = max - min over the phases;\n");
    printf("# *_slide: gross sliding, *_roll: rigid rolling, e_t_visc: Coulomb model with the cap never reached\n");
    printf("# set\tmodel\tgt_gn\tkt_kn\tmu\te\ttheta_deg\te_n\te_t\te_t_spread\te_tc\tspin_rad_s\tspin_spread\t"
           "rebound_deg\tslip\te_t_slide\tspin_slide\te_t_roll\tspin_roll\te_t_visc\n");
    const size_t n_sets = sizeof sets / sizeof sets[0];
    for (size_t k = 0; k < n_sets; k++) {
        const knobs *kn = &sets[k];
        for (int deg = 0; deg <= 85; deg += 5) {
            const double th = deg * M_PI / 180.0;
            impact mean = { 0, 0, 0, 0, 0, 0 };
            double et_lo = INFINITY, et_hi = -INFINITY, sp_lo = INFINITY, sp_hi = -INFINITY;
            for (int ph = 0; ph < phases; ph++) {
                impact r = impact_run(kn, th, spc, (ph + 0.5) / phases);
                mean.e_n += r.e_n / phases;
                mean.e_t += r.e_t / phases;
                mean.e_tc += r.e_tc / phases;
                mean.spin += r.spin / phases;
                mean.rebound_deg += r.rebound_deg / phases;
                mean.slip += r.slip / phases;
                et_lo = fmin(et_lo, r.e_t); et_hi = fmax(et_hi, r.e_t);
                sp_lo = fmin(sp_lo, r.spin); sp_hi = fmax(sp_hi, r.spin);
            }
            if (deg == 0) et_lo = et_hi = sp_lo = sp_hi = NAN; /* no tangential motion */
            const double f = kn->mu * (1.0 + kn->e); /* sliding impulse / (m v_n) */
            const double e_t_slide = deg > 0 ? 1.0 - f / tan(th) : NAN;
            const double spin_slide = -2.5 * f * v * cos(th) / R;
            const double e_t_roll = 5.0 / 7.0, spin_roll = -(5.0 / 7.0) * v * sin(th) / R;
            const double e_t_visc = kn->model == VL_TANGENTIAL_COULOMB
                                        ? 1.0 - (2.0 / 7.0) * (1.0 - pow(kn->e, 7.0 * kn->gt_gn))
                                        : NAN;
            printf("%s\t%s\t%.6g\t%.6g\t%.6g\t%.6g\t%d\t%.6f\t%.6f\t%.3g\t%.6f\t%.3f\t%.3g\t%.3f\t%.4f\t"
                   "%.6f\t%.3f\t%.6f\t%.3f\t%.6f\n",
                   kn->name, kn->model == VL_TANGENTIAL_HISTORY ? "history" : "coulomb", kn->gt_gn,
                   kn->kt_kn, kn->mu, kn->e, deg, mean.e_n, mean.e_t, et_hi - et_lo, mean.e_tc,
                   mean.spin, sp_hi - sp_lo, mean.rebound_deg, mean.slip, e_t_slide, spin_slide,
                   e_t_roll, spin_roll, e_t_visc);
        }
    }
    return 0;
}
