/* test_plate.c -- one sphere on the vibrating plates at Gamma = 3.5 (30 Hz,
 * gravity on) for 100 drive cycles: it never leaves the gap, its energy stays
 * below the bouncing-ball bound, and it does take off (Gamma > 1).
 *
 * Energy bound: at an impact with a plate of speed u (|u| <= A w) the
 * rebound relative speed is e times the approach one, so the sphere leaves
 * with |v'| <= e |v| + (1 + e) A w; iterating, |v| <= (1 + e)/(1 - e) A w,
 * plus what gravity adds across the gap, sqrt(2 g h). The kinetic energy in
 * the lab frame must stay below 1/2 m of that speed squared. */
#include "helpers.h"

#define VT_CYCLES 100.0        /* drive periods [1] */
#define VT_CHECK_EVERY 10      /* steps between checks [steps] */

static void test_sphere_on_vibrating_plate_stays_in_gap_with_bounded_energy(void **state)
{
    (void)state;
    vl_scene s = vt_scene_counts(1, 0);
    vt_world t = vt_world_must(&s);
    vl_world *w = t.w;
    const double r = s.species[0].radius_m, m = vl_world_particles(w).mass[0];
    const double omega = 2.0 * M_PI * s.frequency_Hz;           /* [rad/s] */
    const double a_omega = s.gamma * s.gravity_m_s2 / omega;      /* plate speed amplitude [m/s] */
    const double e = s.restitution_wall;
    const double v_bound = (1.0 + e) / (1.0 - e) * a_omega + sqrt(2.0 * s.gravity_m_s2 * s.gap_m);
    const double ke_bound = 0.5 * m * v_bound * v_bound;         /* [J] */
    const double overlap_limit = s.max_overlap_fraction * r;     /* [m] */
    uint64_t steps = (uint64_t)(VT_CYCLES / s.frequency_Hz / vl_world_dt(w));
    double ke_max = 0.0, lift_max = -INFINITY, worst_in = INFINITY;
    for (uint64_t n = 0; n < steps; n += VT_CHECK_EVERY) {
        assert_int_equal(vl_world_step(w, VT_CHECK_EVERY), VL_OK);
        double zb, vzb, ke;
        vl_world_plates(w, &zb, &vzb);
        vl_world_energy(w, &ke, NULL);
        double z = vl_world_particles(w).z[0];
        double below = (z - zb) - (r - overlap_limit);             /* > 0: inside at the bottom */
        double above = (zb + s.gap_m) - z - (r - overlap_limit);  /* > 0: inside at the top */
        if (below < worst_in) worst_in = below;
        if (above < worst_in) worst_in = above;
        if (z - zb - r > lift_max) lift_max = z - zb - r;
        if (ke > ke_max) ke_max = ke;
    }
    printf("  %llu steps: max KE %.3e J (bound %.3e J), max lift-off %.3e m, closest approach "
           "to the overlap limit %.3e m\n",
           (unsigned long long)steps, ke_max, ke_bound, lift_max, worst_in);
    assert_true(vt_state_finite(w));
    assert_true(worst_in > 0.0);
    assert_true(ke_max < ke_bound);
    /* Gamma = 3.5 > 1: the plate's downward acceleration exceeds g, so it flies */
    assert_true(lift_max > 0.01 * r);
    vt_world_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sphere_on_vibrating_plate_stays_in_gap_with_bounded_energy),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
