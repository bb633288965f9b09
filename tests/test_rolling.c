/* test_rolling.c -- a sphere launched sliding without spin on a plate at rest
 * ends rolling at 5/7 of its launch speed.
 *
 * Rigid-body result: sliding friction mu m g decelerates the centre and spins
 * the sphere up (I = 2/5 m r^2) until the contact point is at rest, v r = w r,
 * at v = v0 - mu g t and w r = (5/2) mu g t, i.e. v = 5/7 v0 after
 * t_roll = 2 v0 / (7 mu g). No momentum is lost to the normal contact (the
 * sphere rests on the plate at its static overlap), so 5/7 is exact for both
 * tangential models once the contact sticks. */
#include "helpers.h"

#define VT_LAUNCH_SPEED_M_S 0.2  /* v0 [m/s] */
#define VT_ROLL_TOL 0.01         /* |v_final / v0 - 5/7| / (5/7) allowed [1] */
#define VT_RUN_OVER_TROLL 2.0    /* run this many sliding times [1] */
#define VT_ROLL_CHECK 1e-3       /* |v - w r| / v0 allowed at the end (rolling, not sliding) [1] */

static void launch_and_check(vl_tangential model)
{
    vl_scene s = vt_scene_counts(1, 0);
    s.gamma = 0.0; /* plates at rest, gravity on */
    s.tangential = model;
    vl_contact_law law = vl_scene_contact_law(&s, 0, -1);
    vt_world t = vt_world_must(&s);
    vl_world *w = t.w;
    const double r = s.species[0].radius_m;
    const double g = s.gravity_m_s2, mu = s.friction_wall;
    /* start at the static overlap m g / k_n, so that it does not bounce */
    const double delta_static = law.m_eff_kg * g / law.k_n_N_m; /* [m] */
    double pos[1][3] = { { 0.5 * s.lx_m, 0.5 * s.ly_m, r - delta_static } };
    double vel[1][3] = { { VT_LAUNCH_SPEED_M_S, 0.0, 0.0 } };
    vt_place(w, 1, (const double(*)[3])pos, (const double(*)[3])vel);
    const double t_roll = 2.0 * VT_LAUNCH_SPEED_M_S / (7.0 * mu * g); /* [s] */
    uint64_t steps = (uint64_t)(VT_RUN_OVER_TROLL * t_roll / vl_world_dt(w));
    assert_int_equal(vl_world_step(w, steps), VL_OK);
    vl_particles p = vl_world_particles(w);
    size_t i = vt_slot(w, 0);
    double ratio = p.vx[i] / VT_LAUNCH_SPEED_M_S;
    double slip = (p.vx[i] - p.wy[i] * r) / VT_LAUNCH_SPEED_M_S; /* contact-point speed / v0 */
    printf("  %s: v/v0 = %.6f (5/7 = %.6f, rel. err %.2e), slip/v0 = %.2e, vy = %.1e, z - r = %.2e m\n",
           model == VL_TANGENTIAL_HISTORY ? "history" : "coulomb", ratio, 5.0 / 7.0,
           fabs(ratio / (5.0 / 7.0) - 1.0), slip, p.vy[i], p.z[i] - r);
    assert_true(fabs(ratio / (5.0 / 7.0) - 1.0) < VT_ROLL_TOL);
    assert_true(fabs(slip) < VT_ROLL_CHECK);
    assert_true(fabs(p.vy[i]) < 1e-12); /* launched along x: nothing pushes it sideways */
    vt_world_free(&t);
}

static void test_sliding_sphere_ends_rolling_at_five_sevenths_coulomb(void **state)
{
    (void)state;
    launch_and_check(VL_TANGENTIAL_COULOMB);
}

static void test_sliding_sphere_ends_rolling_at_five_sevenths_history(void **state)
{
    (void)state;
    launch_and_check(VL_TANGENTIAL_HISTORY);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sliding_sphere_ends_rolling_at_five_sevenths_coulomb),
        cmocka_unit_test(test_sliding_sphere_ends_rolling_at_five_sevenths_history),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
