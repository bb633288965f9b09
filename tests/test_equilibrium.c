/* test_equilibrium.c -- the whole G -> fit -> T_dep pipeline where the answer
 * is known: an elastic, frictionless mixture of large and small spheres, no
 * drive, no gravity, plates at rest, thermalised from random velocities.
 *  - equipartition: T_s = T_L within the combined error;
 *  - at rho_s = 0.04 the depletion fit of ln G_LL gives P/T equal to the
 *    measured P_small / T within 20 % (Asakura-Oosawa in equilibrium).
 * Contacts are softer than the default (t_c = 100 us) so that the run is
 * short. The initial velocities are rescaled per species to one temperature
 * (from equal speeds, exchange with the heavy large spheres takes ~0.5 s).
 * `make test` runs the short version, where the fit's statistical error is
 * ~25 %: there the fit must agree within 3 of its errors; VL_VALIDATE=1
 * (make validate) runs five times longer and asserts the 20 %.
 * A tracer test: a constant force F and 2F on tagged large spheres in the
 * same bath give terminal velocities in the ratio 2 (linear response). */
#include "helpers.h"
#include "internal.h"

#define EQ_BOX_M 0.12            /* box side [m] */
#define EQ_RHO_L 0.05            /* large volume fraction */
#define EQ_RHO_S 0.04            /* small volume fraction: dilute, AO should hold */
#define EQ_CONTACT_TIME_S 1e-4   /* [s] */
#define EQ_STEPS_PER_CONTACT 20  /* dt = 5 us */
#define EQ_SPEED_M_S 0.5         /* rms initial speed [m/s] */
#define EQ_WARMUP_S 0.15         /* G_LL relaxes from the random placement [s] */
#define EQ_RUN_S 2.3             /* short version, including warmup [s] */
#define EQ_VALIDATE_FACTOR 5.0   /* make validate: this many times longer */
#define EQ_FIT_TOL 0.20          /* |fitted P/T / (P_small/T) - 1| allowed (validate) */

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
    s.measure.block_samples = 100;  /* 0.1 s blocks: longer than a large sphere needs to cross the fit window */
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

static void test_equilibrium_mixture_equipartition_and_depletion_fit(void **state)
{
    (void)state;
    vl_scene s = bath_scene();
    s.measure.gr = VL_GR_LL;
    s.measure.gr_bin_m = 0.2e-3;
    s.measure.gr_rmax_m = 16e-3;
    s.measure.temperatures = 1;
    s.measure.pressure = 1;
    s.measure.depletion_fit = 1;
    vt_world t = vt_world_must(&s);
    equipartition(t.w);
    double run = EQ_RUN_S * (long_run() ? EQ_VALIDATE_FACTOR : 1.0);
    if (vl_world_step(t.w, (uint64_t)(run / vl_world_dt(t.w))) != VL_OK)
        fail_msg("%s", vl_world_status(t.w)->message);
    vl_obs_temperature TL, Ts;
    vl_obs_pressure P;
    vl_obs_fit fit;
    assert_int_equal(vl_obs_get_temperature(t.w, 0, &TL), VL_OK);
    assert_int_equal(vl_obs_get_temperature(t.w, 1, &Ts), VL_OK);
    assert_int_equal(vl_obs_get_pressure(t.w, &P), VL_OK);
    assert_int_equal(vl_obs_get_depletion(t.w, &fit), VL_OK);
    double ratio_T = Ts.T_J.mean / TL.T_J.mean;
    double ratio_T_err = ratio_T * hypot(Ts.T_J.err / Ts.T_J.mean, TL.T_J.err / TL.T_J.mean);
    double PoT = P.P_small_Pa.mean / Ts.T_J.mean;
    double fit_ratio = fit.P_over_T_m3 / PoT;
    printf("  N_L %lld, N_s %lld, %.1f s: T_s/T_L = %.4f +- %.4f (T_L %.4g J, Tz_L %.4g J)\n",
           (long long)vl_scene_count(&s, 0), (long long)vl_scene_count(&s, 1), run, ratio_T,
           ratio_T_err, TL.T_J.mean, TL.Tz_J.mean);
    printf("  P_small/T = %.4g 1/m^3, fitted P/T = %.4g +- %.3g (%d bins, chi2/dof %.2f): "
           "ratio %.3f +- %.3f; T_dep/T_s = %.3f\n", PoT, fit.P_over_T_m3, fit.P_over_T_err_m3,
           fit.points, fit.chi2_dof, fit_ratio, fit.P_over_T_err_m3 / PoT,
           fit.T_dep_J.mean / Ts.T_J.mean);
    assert_true(fabs(ratio_T - 1.0) < 3.0 * ratio_T_err + 1e-3);
    assert_true(ratio_T_err < 0.05); /* the check has teeth */
    assert_true(fit.points > 5);
    double fit_ratio_err = fit.P_over_T_err_m3 / PoT;
    assert_true(fit_ratio_err < 0.5);
    assert_true(fabs(fit_ratio - 1.0) < 3.0 * fit_ratio_err);
    if (long_run()) assert_true(fabs(fit_ratio - 1.0) < EQ_FIT_TOL);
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
        cmocka_unit_test(test_equilibrium_mixture_equipartition_and_depletion_fit),
        cmocka_unit_test(test_tracer_terminal_velocity_is_proportional_to_force),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
