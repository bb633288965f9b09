/* test_equilibrium.c -- the whole G -> fit -> T_dep pipeline where the answer
 * is known: an elastic, frictionless mixture of large and small spheres, no
 * drive, no gravity, plates at rest, thermalised from random velocities.
 *  - equipartition: T_s = T_L within the error;
 *  - at rho_s = 0.04 the depletion fit of ln G_LL gives the Asakura-Oosawa
 *    P/T: the small spheres' pressure over their temperature.
 * Contacts are softer than the default (t_c = 100 us) so that the run is
 * short. The initial velocities are rescaled per species to one temperature
 * (from equal speeds, exchange with the heavy large spheres takes ~0.5 s).
 *
 * What was measured (11.5 s runs of this box, 25 large and 730 small):
 *  - projection is not the issue: G_LL is of projected distances while V_ov
 *    is of 3-D ones, but the centres of large spheres differ in height by at
 *    most gap - 2 r_L = 1.2 mm; the projected G predicted by averaging
 *    exp(c V_ov(sqrt(r^2 + dz^2))) over the measured heights (also with the
 *    overlap lens cut by the plates) fits with a c 1.5-1.8 % above the plain
 *    fit, and a 3-D G normalised for the slab gives c within 1-7 %;
 *  - the pressure: AO's P is the small spheres' pressure where their centres
 *    can be; the in-plane virial P_small averages over the whole box, V =
 *    lx ly gap, of which the plates keep the centres out of 2 r_s of the gap
 *    and the large spheres out of their exclusion spheres: P_small V / V_free
 *    (V_free ~ 0.65 V here) is that pressure. For an ideal gas it is exactly
 *    N_s T / V_free;
 *  - the statistics: 25 large spheres keep their velocities for ~1 s (m_L /
 *    k_drag), so blocks of 50 ms understate the error 4-5x: fits of 1.15 s
 *    windows scatter by ~1.1 in P/T over P_small/T (0.7 against P_small V /
 *    V_free), while each reported ~0.3; runs of 11.5 s with 10 seeds gave
 *    0.40 to 1.91, mean 1.13 +- 0.17 (0.73 +- 0.11 against P_small V /
 *    V_free); the old `make validate` value, 0.752 +- 0.109, was one of them.
 *    In the 4x larger box (99 large spheres) the scatter halves and 11.5 s
 *    runs gave 1.53 and 1.81 +- 0.19 over P_small/T (0.99 and 1.17 against
 *    P_small V / V_free): 25 large spheres may be too few (G's level at
 *    large r in a small canonical box).
 * So the error here is the scatter of independent windows, each longer than
 * that memory; `make test` runs 4 in the small box (a check of sign and
 * scale, honest error ~0.35), VL_VALIDATE=1 (make validate) 32 in the large
 * box, the same cost as 128 in the small one, enough that the 20 % is a
 * 3-sigma test.
 * A tracer test: a constant force F and 2F on tagged large spheres in the
 * same bath give terminal velocities in the ratio 2 (linear response). */
#include "helpers.h"
#include "internal.h"

#define EQ_BOX_M 0.12            /* box side [m]: 25 large spheres */
#define EQ_BOX_LONG_M 0.24       /* make validate's depletion check: 99 large spheres */
#define EQ_RHO_L 0.05            /* large volume fraction */
#define EQ_RHO_S 0.04            /* small volume fraction: dilute, AO should hold */
#define EQ_CONTACT_TIME_S 1e-4   /* [s] */
#define EQ_STEPS_PER_CONTACT 20  /* dt = 5 us */
#define EQ_SPEED_M_S 0.5         /* rms initial speed [m/s] */
#define EQ_WARMUP_S 0.15         /* G_LL relaxes from the random placement [s] */
#define EQ_RUN_S 2.3             /* drag test, short version, including warmup [s] */
#define EQ_VALIDATE_FACTOR 5.0   /* make validate: this many times longer */
#define EQ_WINDOW_S 1.15         /* one independent depletion fit [s] */
#define EQ_WINDOWS_SHORT 4       /* make test */
#define EQ_WINDOWS_LONG 32       /* make validate, in the larger box: error ~0.07 */
#define EQ_FIT_TOL 0.20          /* |fitted P/T / (P/T)_AO - 1| allowed (validate) */
#define EQ_FIT_ERR_LONG 0.067    /* honest error the validate run must reach: 20 % = 3 sigma */

static bool long_run(void) { const char *v = getenv("VL_VALIDATE"); return v && v[0] == '1'; }

static vl_scene bath_scene(void)
{
    vl_scene s = vl_scene_default();
    s.lx_m = s.ly_m = EQ_BOX_M;
    s.species[0].volume_fraction = EQ_RHO_L;
    s.species[1].volume_fraction = EQ_RHO_S;
    s.gamma = 0.0;
    s.gravity_m_s2 = 0.0;
    s.restitution = s.restitution_wall = 1.0;
    s.friction = s.friction_wall = 0.0;
    s.contact_time_s = EQ_CONTACT_TIME_S;
    s.steps_per_contact = EQ_STEPS_PER_CONTACT;
    s.initial_speed_m_s = EQ_SPEED_M_S;
    s.warmup_s = EQ_WARMUP_S;
    s.measure.sample_every = 100;   /* 1 ms */
    return s;
}

/* Scales each species' velocities to the mean kinetic energy per sphere. */
static void equipartition(vl_world *w)
{
    double e = 0.0, ek[VL_MAX_SPECIES] = { 0 }, nk[VL_MAX_SPECIES] = { 0 };
    for (size_t i = 0; i < w->n; i++) {
        double k = 0.5 * w->a.mass[i] * (w->a.vx[i] * w->a.vx[i] + w->a.vy[i] * w->a.vy[i] +
                                         w->a.vz[i] * w->a.vz[i]);
        e += k;
        ek[w->a.species[i]] += k;
        nk[w->a.species[i]] += 1.0;
    }
    for (size_t i = 0; i < w->n; i++) {
        int k = w->a.species[i];
        double f = sqrt(e / (double)w->n / (ek[k] / nk[k]));
        w->a.vx[i] *= f;
        w->a.vy[i] *= f;
        w->a.vz[i] *= f;
    }
}

/* Volume of the sphere of radius R about height z0 between heights lo and
 * hi (both within the sphere's reach or not): the sphere less two caps. */
static double sphere_in_slab(double z0, double R, double lo, double hi)
{
    double v = 4.0 / 3.0 * M_PI * R * R * R;
    double hb = fmin(fmax(lo - (z0 - R), 0.0), 2.0 * R); /* cap below lo [m] */
    double ht = fmin(fmax((z0 + R) - hi, 0.0), 2.0 * R); /* cap above hi [m] */
    v -= M_PI * hb * hb * (3.0 * R - hb) / 3.0;
    v -= M_PI * ht * ht * (3.0 * R - ht) / 3.0;
    return v;
}

/* The volume the small centres can reach: the slab r_s < z < gap - r_s less
 * the large spheres' exclusion spheres (radius r_L + r_s) inside it; their
 * mutual overlaps (a few pairs, ~40 mm^3 each) are neglected. */
static double free_volume(const vl_world *w)
{
    const double rl = w->species_radius[0], rs = w->species_radius[1];
    double v = w->lx * w->ly * (w->gap - 2.0 * rs);
    for (size_t i = 0; i < w->n; i++)
        if (w->a.species[i] == 0) v -= sphere_in_slab(w->a.z[i], rl + rs, rs, w->gap - rs);
    return v;
}

typedef struct eq_stats { double s1, s2, n; } eq_stats; /* sums for mean and scatter */
static void eq_add(eq_stats *q, double v) { q->s1 += v; q->s2 += v * v; q->n += 1.0; }
static double eq_mean(const eq_stats *q) { return q->s1 / q->n; }
static double eq_err(const eq_stats *q) /* standard error of the mean */
{
    double m = eq_mean(q);
    return sqrt(fmax(q->s2 / q->n - m * m, 0.0) / (q->n - 1.0));
}

static void test_equilibrium_mixture_has_equipartition_and_AO_depletion(void **state)
{
    (void)state;
    vl_scene s = bath_scene();
    if (long_run()) s.lx_m = s.ly_m = EQ_BOX_LONG_M;
    s.measure.gr = VL_GR_LL;
    s.measure.gr_bin_m = 0.2e-3;
    s.measure.gr_rmax_m = 16e-3;
    s.measure.temperatures = 1;
    s.measure.pressure = 1;
    s.measure.depletion_fit = 1;
    vt_world t = vt_world_must(&s);
    equipartition(t.w);
    const double dt = vl_world_dt(t.w), V = t.w->lx * t.w->ly * t.w->gap;
    if (vl_world_step(t.w, (uint64_t)(EQ_WARMUP_S / dt)) != VL_OK)
        fail_msg("%s", vl_world_status(t.w)->message);
    const int windows = long_run() ? EQ_WINDOWS_LONG : EQ_WINDOWS_SHORT;
    eq_stats rT = { 0 }, rAO = { 0 }, rBox = { 0 }, vfree = { 0 }, chi2 = { 0 };
    for (int k = 0; k < windows; k++) {
        vl_obs_reset(t.w);
        if (vl_world_step(t.w, (uint64_t)(EQ_WINDOW_S / dt)) != VL_OK)
            fail_msg("%s", vl_world_status(t.w)->message);
        vl_obs_temperature TL, Ts;
        vl_obs_pressure P;
        vl_obs_fit fit;
        assert_int_equal(vl_obs_get_temperature(t.w, 0, &TL), VL_OK);
        assert_int_equal(vl_obs_get_temperature(t.w, 1, &Ts), VL_OK);
        assert_int_equal(vl_obs_get_pressure(t.w, &P), VL_OK);
        assert_int_equal(vl_obs_get_depletion(t.w, &fit), VL_OK);
        assert_true(fit.points > 5);
        double Vf = free_volume(t.w);
        double PoT_box = P.P_small_Pa.mean / Ts.T_J.mean; /* [1/m^3] */
        eq_add(&rT, Ts.T_J.mean / TL.T_J.mean);
        eq_add(&rBox, fit.P_over_T_m3 / PoT_box);
        eq_add(&rAO, fit.P_over_T_m3 / (PoT_box * V / Vf));
        eq_add(&vfree, Vf / V);
        eq_add(&chi2, fit.chi2_dof);
    }
    printf("  N_L %lld, N_s %lld, %d windows of %.2f s: T_s/T_L = %.4f +- %.4f\n",
           (long long)vl_scene_count(&s, 0), (long long)vl_scene_count(&s, 1), windows,
           EQ_WINDOW_S, eq_mean(&rT), eq_err(&rT));
    printf("  fitted P/T over P_small/T (box virial, the paper's T_s/T_dep) = %.3f +- %.3f;\n"
           "  over P_small V/V_free / T (V_free/V = %.3f) = %.3f +- %.3f; mean chi2/dof %.2f\n",
           eq_mean(&rBox), eq_err(&rBox), eq_mean(&vfree), eq_mean(&rAO), eq_err(&rAO),
           eq_mean(&chi2));
    assert_true(fabs(eq_mean(&rT) - 1.0) < 3.0 * eq_err(&rT) + 1e-3);
    assert_true(eq_err(&rT) < 0.05); /* the check has teeth */
    /* depletion: attraction of the AO size; the short run's honest error is
     * ~0.35, so there this checks sign and scale */
    assert_true(eq_mean(&rAO) > 0.0);
    assert_true(fabs(eq_mean(&rAO) - 1.0) < 3.0 * eq_err(&rAO));
    if (long_run()) {
        assert_true(eq_err(&rAO) < EQ_FIT_ERR_LONG);
        assert_true(fabs(eq_mean(&rAO) - 1.0) < EQ_FIT_TOL);
    } else {
        assert_true(eq_err(&rAO) < 1.0);
    }
    vt_world_free(&t);
}

/* Terminal drift of tagged large spheres under F and 2F: v_term(2F) / v_term(F) = 2. */
static double drift_velocity(double force_N, double *err)
{
    vl_scene s = bath_scene();
    s.measure.drag_count = 8;
    s.measure.drag_force_N = force_N;
    s.measure.msd_points = 200;     /* lags up to 0.2 s: several drag relaxation times */
    vt_world t = vt_world_must(&s);
    equipartition(t.w);
    double run = EQ_RUN_S * (long_run() ? EQ_VALIDATE_FACTOR : 1.0);
    if (vl_world_step(t.w, (uint64_t)(run / vl_world_dt(t.w))) != VL_OK)
        fail_msg("%s", vl_world_status(t.w)->message);
    vl_obs_diffusion D;
    assert_int_equal(vl_obs_get_diffusion(t.w, &D), VL_OK);
    printf("  F = %.3g N: v_term = %.4g +- %.2g m/s, D = %.3g m^2/s, k_drag = %.3g kg/s, "
           "T_FD = %.3g J\n", force_N, D.v_term_m_s.mean, D.v_term_m_s.err, D.D_m2_s.mean,
           D.k_drag_kg_s.mean, D.T_FD_J.mean);
    vt_world_free(&t);
    *err = D.v_term_m_s.err;
    return D.v_term_m_s.mean;
}

/* Long only: in the short run the drift's error is ~30 %. */
static void test_tracer_terminal_velocity_is_proportional_to_force(void **state)
{
    (void)state;
    if (!long_run()) skip();
    const double F = 4e-4; /* [N]: measured v_term 0.2 m/s, half the small spheres' thermal speed */
    double e1, e2;
    double v1 = drift_velocity(F, &e1), v2 = drift_velocity(2.0 * F, &e2);
    double ratio = v2 / v1, ratio_err = ratio * hypot(e1 / v1, e2 / v2);
    printf("  v_term(2F) / v_term(F) = %.3f +- %.3f\n", ratio, ratio_err);
    assert_true(v1 > 0.0 && v2 > 0.0);
    assert_true(fabs(ratio - 2.0) < 3.0 * ratio_err);
    assert_true(ratio_err < 0.5);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_equilibrium_mixture_has_equipartition_and_AO_depletion),
        cmocka_unit_test(test_tracer_terminal_velocity_is_proportional_to_force),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
