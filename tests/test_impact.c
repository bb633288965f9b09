/* test_impact.c -- one sphere hits the resting plate obliquely (gravity 0),
 * as in the oblique-impact benchmark of Chung & Ooi (2011), Test 4
 * (bench/bench_impact.c, docs/impact.md): 2.5 mm alumina at 3.9 m/s,
 * mu = 0.092, e = 0.98, incidence theta from the normal, no initial spin.
 * Each tangential model is checked where its answer is known in closed form:
 *  - normal incidence: the rebound speed is e times the impact speed;
 *  - gross sliding: the tangential impulse is mu (1+e) m v_n, so the rebound
 *    spin is -5 mu (1+e) v cos(theta) / (2R) and e_t = 1 - mu (1+e) cot(theta);
 *  - Coulomb model below its cap: du/dt = -(7/2) gamma_t u / m with
 *    gamma_t t_c / m = 2 (gamma_t/gamma_n) |ln e|, so the contact point keeps
 *    u'/u = e^(7 gamma_t/gamma_n) and e_t = 1 - (2/7)(1 - e^(7 gamma_t/gamma_n)),
 *    the same for any mu;
 *  - history spring sticking, undamped: the contact point is an oscillator of
 *    frequency sqrt(7/2 k_t/m), which is the normal one for k_t/k_n = 2/7, so it
 *    leaves reversed, u' = -u (e_t = 3/7).
 * The spin is reported in the benchmark's sign: negative is the sense that
 * sliding friction drives (-omega_y for motion along +x). */
#include "helpers.h"

#define VT_RADIUS_M 2.5e-3        /* alumina sphere of the benchmark [m] */
#define VT_DENSITY_KG_M3 4000.0   /* [kg/m^3] */
#define VT_SPEED_M_S 3.9          /* incident speed [m/s] */
#define VT_MU 0.092               /* sphere-wall friction [1] */
#define VT_E 0.98                 /* restitution [1] */
#define VT_CONTACT_TIME_S 6.1e-6  /* about the Hertz duration; the results are scale-free in it [s] */
#define VT_BOX_M 0.040            /* twice the default measure.gr_rmax [m] */
#define VT_GAP_OVER_R 4.0         /* the top plate is never reached [1] */
#define VT_LEAD_STEPS 3.5         /* free flight before the contact, in steps [1] */
#define VT_MAX_STEPS 10000        /* a contact lasts ~50 steps: give up well after [steps] */

#define VT_EN_TOL 1e-3            /* |e_n/e - 1| allowed (worst phase is ~2e-4 at t_c/50) [1] */
#define VT_SLIDE_TOL 1e-3         /* |spin/spin_slide - 1| and |e_t/e_t_slide - 1| allowed (2e-5 measured) [1] */
#define VT_VISC_TOL 1e-3          /* |e_t - e_t_visc| allowed [1] */
#define VT_STICK_TOL 0.01         /* |u'/u + 1| allowed [1] */

typedef struct rebound {
    double e_n, e_t, e_tc, spin; /* [1], [1], [1], [rad/s] */
} rebound;

static vl_scene impact_scene(vl_tangential model, double gt_gn, double kt_kn, double mu)
{
    vl_scene s = vl_scene_default();
    s.n_species = 1;
    s.species[0] = (vl_species){ VT_RADIUS_M, VT_DENSITY_KG_M3, 1, 0.0 };
    s.lx_m = s.ly_m = VT_BOX_M;
    s.gap_m = VT_GAP_OVER_R * VT_RADIUS_M;
    s.gamma = 0.0;
    s.gravity_m_s2 = 0.0;
    s.restitution = s.restitution_wall = VT_E;
    s.contact_time_s = VT_CONTACT_TIME_S;
    s.friction = s.friction_wall = mu;
    s.tangential = model;
    s.tangential_damping = gt_gn;
    s.tangential_stiffness = kt_kn;
    return s;
}

/* One impact at theta [deg] on the bottom plate; the sphere moves along +x. */
static rebound impact(const vl_scene *s, double theta_deg)
{
    vt_world t = vt_world_must(s);
    vl_world *w = t.w;
    const double R = VT_RADIUS_M, th = theta_deg * M_PI / 180.0;
    const double vn = VT_SPEED_M_S * cos(th), vt = VT_SPEED_M_S * sin(th);
    double zb, vzb;
    vl_world_plates(w, &zb, &vzb);
    double pos[3] = { 0.5 * s->lx_m, 0.5 * s->ly_m, zb + R + VT_LEAD_STEPS * vl_world_dt(w) * vn };
    double vel[3] = { vt, 0.0, -vn }, spin[3] = { 0.0, 0.0, 0.0 };
    assert_int_equal(vl_world_set_particle(w, 0, pos, vel, spin), VL_OK);
    int touched = 0, done = 0;
    for (int n = 0; n < VT_MAX_STEPS && !done; n++) {
        assert_int_equal(vl_world_step(w, 1), VL_OK);
        vl_particles p = vl_world_particles(w);
        int touching = p.z[0] - zb < R;
        touched |= touching;
        done = touched && !touching;
    }
    assert_true(done);
    assert_int_equal(vl_world_step(w, 2), VL_OK); /* free flight: nothing changes */
    vl_particles p = vl_world_particles(w);
    rebound r;
    r.e_n = p.vz[0] / vn;
    r.e_t = vt > 0.0 ? p.vx[0] / vt : NAN;
    r.e_tc = vt > 0.0 ? (p.vx[0] - p.wy[0] * R) / vt : NAN;
    r.spin = -p.wy[0];
    assert_true(vt_state_finite(w));
    vt_world_free(&t);
    return r;
}

static void test_normal_impact_rebounds_at_e_both_models(void **state)
{
    (void)state;
    const vl_tangential models[2] = { VL_TANGENTIAL_COULOMB, VL_TANGENTIAL_HISTORY };
    for (int m = 0; m < 2; m++) {
        vl_scene s = impact_scene(models[m], 0.5, 2.0 / 7.0, VT_MU);
        rebound r = impact(&s, 0.0);
        printf("  %s: e_n = %.6f (set %.2f, rel. err %.1e), |spin| %.1e rad/s\n",
               m ? "history" : "coulomb", r.e_n, VT_E, fabs(r.e_n / VT_E - 1.0), fabs(r.spin));
        assert_true(fabs(r.e_n / VT_E - 1.0) < VT_EN_TOL);
        assert_true(r.spin == 0.0); /* no tangential motion, no torque */
    }
}

/* Gross sliding: history (the default knobs) at 45 and 75 deg, where the
 * rigid-body criterion tan(theta) >= 7/2 mu (1+e) (theta >= 32.5 deg) holds;
 * Coulomb at 85 deg with gamma_t = gamma_n, the only incidence of the test
 * where gamma_t |u| stays above mu |F_n| (tan(theta) > mu pi / (2
 * (gamma_t/gamma_n) |ln e|) = 7.2, from the peak force ~ pi m v_n / t_c). */
static void check_sliding(const vl_scene *s, double theta_deg, const char *name)
{
    rebound r = impact(s, theta_deg);
    const double th = theta_deg * M_PI / 180.0, f = VT_MU * (1.0 + VT_E);
    const double spin_slide = -2.5 * f * VT_SPEED_M_S * cos(th) / VT_RADIUS_M;
    const double e_t_slide = 1.0 - f / tan(th);
    printf("  %s, %g deg: spin %.3f rad/s (sliding %.3f, rel. err %.1e), e_t %.5f (sliding %.5f)\n",
           name, theta_deg, r.spin, spin_slide, fabs(r.spin / spin_slide - 1.0), r.e_t, e_t_slide);
    assert_true(fabs(r.spin / spin_slide - 1.0) < VT_SLIDE_TOL);
    assert_true(fabs(r.e_t / e_t_slide - 1.0) < VT_SLIDE_TOL);
}

static void test_gross_sliding_spin_is_five_mu_one_plus_e_history(void **state)
{
    (void)state;
    vl_scene s = impact_scene(VL_TANGENTIAL_HISTORY, 0.5, 2.0 / 7.0, VT_MU);
    check_sliding(&s, 45.0, "history 2/7");
    check_sliding(&s, 75.0, "history 2/7");
}

static void test_gross_sliding_spin_is_five_mu_one_plus_e_coulomb(void **state)
{
    (void)state;
    vl_scene s = impact_scene(VL_TANGENTIAL_COULOMB, 1.0, 2.0 / 7.0, VT_MU);
    check_sliding(&s, 85.0, "coulomb 1");
}

/* Below the cap the Coulomb model is a viscous one: at 10 deg its e_t is
 * e^(7 gamma_t/gamma_n)'s, for mu = 0.092 and for mu = 0.5 alike, far from
 * the benchmark's ~0.69 there. */
static void test_coulomb_below_cap_is_viscous_and_ignores_mu(void **state)
{
    (void)state;
    const double gt_gn = 0.5, mus[2] = { VT_MU, 0.5 };
    const double e_t_visc = 1.0 - (2.0 / 7.0) * (1.0 - pow(VT_E, 7.0 * gt_gn));
    for (int k = 0; k < 2; k++) {
        vl_scene s = impact_scene(VL_TANGENTIAL_COULOMB, gt_gn, 2.0 / 7.0, mus[k]);
        rebound r = impact(&s, 10.0);
        printf("  coulomb 0.5, mu %.3f, 10 deg: e_t %.6f (viscous limit %.6f), u'/u %.5f (e^3.5 = %.5f)\n",
               mus[k], r.e_t, e_t_visc, r.e_tc, pow(VT_E, 7.0 * gt_gn));
        assert_true(fabs(r.e_t - e_t_visc) < VT_VISC_TOL);
    }
}

/* Sticking spring: at 5 deg, k_t ~xi stays below mu F_n while (2/7) tan(theta)
 * < mu; without tangential damping the contact point leaves reversed. */
static void test_history_sticking_reverses_contact_point(void **state)
{
    (void)state;
    vl_scene s = impact_scene(VL_TANGENTIAL_HISTORY, 0.0, 2.0 / 7.0, VT_MU);
    rebound r = impact(&s, 5.0);
    printf("  history 2/7, no tangential damping, 5 deg: u'/u = %.5f (-1), e_t = %.5f (3/7 = %.5f)\n",
           r.e_tc, r.e_t, 3.0 / 7.0);
    assert_true(fabs(r.e_tc + 1.0) < VT_STICK_TOL);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_normal_impact_rebounds_at_e_both_models),
        cmocka_unit_test(test_gross_sliding_spin_is_five_mu_one_plus_e_history),
        cmocka_unit_test(test_gross_sliding_spin_is_five_mu_one_plus_e_coulomb),
        cmocka_unit_test(test_coulomb_below_cap_is_viscous_and_ignores_mu),
        cmocka_unit_test(test_history_sticking_reverses_contact_point),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
