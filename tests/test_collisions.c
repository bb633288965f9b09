/* test_collisions.c -- head-on binary collisions against the linear
 * spring-dashpot's analytic restitution e and contact time t_c.
 *
 * For every pair type (ss, sL, LL, small-plate, large-plate), 3 impact speeds
 * and VT_PHASES contact-start phases relative to the step grid, one sphere
 * flies at the other (or at the bottom plate, at rest: Gamma = 0, gravity 0,
 * friction 0) along the contact normal. Measured:
 *   e   = separation speed after the contact / approach speed;
 *   t_c = time with overlap > 0. The overlap delta_n is known at the steps
 *         only, so the start and the end are the zero crossings of the
 *         straight line through the last step without and the first step
 *         with overlap (and vice versa at the end). Near a crossing delta is
 *         linear in t (the speed there is the impact or the rebound speed),
 *         so this interpolation is second-order accurate, while counting
 *         steps alone would be off by up to one step (2 % of t_c at t_c/50).
 * The analytic values are the scene's requested e = 0.9 and t_c = 50 us (in
 * the continuous linear model, with the attractive end force not clipped, as
 * the core does, both hold exactly for every pair type and speed).
 * Bounds (issue 2): at dt = t_c/50 the worst phase and speed must be within
 * 2e-3 of e and 2 % of t_c; the mean errors must shrink when dt is halved.
 *
 * The scene's default integrator is checked per pair type, and the
 * predicted-velocity variant once for all types. What limits the worst
 * phase: the dashpot force jumps at the start (0 -> gamma_n v_in) and at the
 * end (-gamma_n v_out -> 0) of a contact, and a step-sampled force misses or
 * adds up to a step's worth of that jump, an error spanning
 * gamma_n dt / m_eff = -2 ln e dt / t_c = 4.2e-3 in e at t_c/50. With
 * t_c/dt an integer (as here) the two ends fall at the same phase and
 * cancel when the contact time itself is right; a dashpot that sees the
 * half-step velocity shortens t_c by O(dt) and breaks that cancellation in a
 * window of phases.
 */
#include "helpers.h"

#define VT_PHASES 32                   /* contact-start phases per speed */
#define VT_SPEEDS 3
static const double impact_speed_m_s[VT_SPEEDS] = { 0.2, 0.5, 1.0 }; /* [m/s] */
#define VT_STEPS_BEFORE 5              /* whole steps of free flight before contact */
#define VT_E_TOL 2e-3                  /* worst restitution error allowed at t_c/50 [1] */
#define VT_TC_TOL 0.02                 /* worst relative contact-time error at t_c/50 [1] */
#define VT_BOX_M 0.05                  /* box side [m]: far larger than the spheres */

enum pair_type { PAIR_SS, PAIR_SL, PAIR_LL, PAIR_S_PLATE, PAIR_L_PLATE, PAIR_TYPES };
static const char *pair_name[PAIR_TYPES] = { "ss", "sL", "LL", "s-plate", "L-plate" };

typedef struct errors {
    double e_worst, e_mean;   /* |e_measured - e| [1] */
    double tc_worst, tc_mean; /* |t_c measured - t_c| / t_c [1] */
} errors;

static vl_integrator integrator_under_test = VL_INTEGRATOR_VERLET;
static const char *integrator_name = "default";

static vl_scene collision_scene(enum pair_type type, double steps_per_contact)
{
    static const int64_t n_large[PAIR_TYPES] = { 0, 1, 2, 0, 1 };
    static const int64_t n_small[PAIR_TYPES] = { 2, 1, 0, 1, 0 };
    vl_scene s = vt_scene_counts(n_large[type], n_small[type]);
    s.lx_m = s.ly_m = VT_BOX_M;
    s.gamma = 0.0;        /* plates at rest */
    s.gravity_m_s2 = 0.0;
    s.friction = s.friction_wall = 0.0;
    s.steps_per_contact = steps_per_contact;
    s.integrator = integrator_under_test;
    return s;
}

/* One collision; writes the restitution and the contact time [s]. */
static void collide(enum pair_type type, double steps_per_contact, double v, double phase,
                    double *e_out, double *tc_out)
{
    vl_scene s = collision_scene(type, steps_per_contact);
    vt_world t = vt_world_must(&s);
    vl_world *w = t.w;
    const double dt = vl_world_dt(w);
    const bool plate = type == PAIR_S_PLATE || type == PAIR_L_PLATE;
    vl_particles p = vl_world_particles(w);
    const double ra = p.radius[vt_slot(w, 0)];
    /* free-flight distance: the contact starts `phase` of a step after step VT_STEPS_BEFORE */
    const double gap0 = ((double)VT_STEPS_BEFORE + phase) * v * dt; /* [m] */
    const double y = 0.5 * s.ly_m, zmid = 0.5 * s.gap_m;
    double rb = 0.0;
    if (plate) {
        double pos[1][3] = { { 0.5 * s.lx_m, y, ra + gap0 } };
        double vel[1][3] = { { 0.0, 0.0, -v } };
        vt_place(w, 1, (const double(*)[3])pos, (const double(*)[3])vel);
    } else {
        rb = p.radius[vt_slot(w, 1)];
        double xa = 0.3 * s.lx_m;
        double pos[2][3] = { { xa, y, zmid }, { xa + ra + rb + gap0, y, zmid } };
        double vel[2][3] = { { v, 0.0, 0.0 }, { 0.0, 0.0, 0.0 } };
        vt_place(w, 2, (const double(*)[3])pos, (const double(*)[3])vel);
    }
    /* overlap at the current step [m] */
#define OVERLAP()                                                                      \
    (plate ? ra - vl_world_particles(w).z[vt_slot(w, 0)]                               \
           : ra + rb - (vl_world_particles(w).x[vt_slot(w, 1)] -                        \
                        vl_world_particles(w).x[vt_slot(w, 0)]))
    double prev = OVERLAP(), t_start = -1.0, t_end = -1.0; /* [steps] */
    const uint64_t max_steps = (uint64_t)(4.0 * steps_per_contact) + 4 * VT_STEPS_BEFORE;
    for (uint64_t n = 1; n <= max_steps && t_end < 0.0; n++) {
        assert_int_equal(vl_world_step(w, 1), VL_OK);
        double d = OVERLAP();
        if (t_start < 0.0 && d > 0.0) {
            assert_true(prev <= 0.0);
            t_start = (double)(n - 1) + (-prev) / (d - prev);
        } else if (t_start >= 0.0 && d <= 0.0) {
            t_end = (double)(n - 1) + prev / (prev - d);
        }
        prev = d;
    }
#undef OVERLAP
    if (t_start < 0.0 || t_end < 0.0)
        fail_msg("%s v=%g phase=%g: contact never %s", pair_name[type], v, phase,
                 t_start < 0.0 ? "began" : "ended");
    p = vl_world_particles(w);
    double rebound = plate ? p.vz[vt_slot(w, 0)]
                           : p.vx[vt_slot(w, 1)] - p.vx[vt_slot(w, 0)]; /* [m/s] */
    *e_out = rebound / v;
    *tc_out = (t_end - t_start) * dt;
    vt_world_free(&t);
}

static errors sweep(enum pair_type type, double steps_per_contact)
{
    vl_scene s = collision_scene(type, steps_per_contact);
    const bool plate = type == PAIR_S_PLATE || type == PAIR_L_PLATE;
    const double e_req = plate ? s.restitution_wall : s.restitution;
    const double tc_req = s.contact_time_s;
    errors r = { 0.0, 0.0, 0.0, 0.0 };
    int count = 0;
    for (int k = 0; k < VT_SPEEDS; k++)
        for (int j = 0; j < VT_PHASES; j++) {
            double phase = (j + 0.5) / VT_PHASES; /* never exactly on a step */
            double e, tc;
            collide(type, steps_per_contact, impact_speed_m_s[k], phase, &e, &tc);
            double de = fabs(e - e_req), dtc = fabs(tc - tc_req) / tc_req;
            if (de > r.e_worst) r.e_worst = de;
            if (dtc > r.tc_worst) r.tc_worst = dtc;
            r.e_mean += de;
            r.tc_mean += dtc;
            count++;
        }
    r.e_mean /= count;
    r.tc_mean /= count;
    printf("  %-8s %-8s dt = t_c/%-4g restitution |err| worst %.3e mean %.3e   "
           "contact time |err|/t_c worst %.3e mean %.3e\n",
           pair_name[type], integrator_name, steps_per_contact, r.e_worst, r.e_mean, r.tc_worst, r.tc_mean);
    return r;
}

static void check_pair(enum pair_type type)
{
    errors coarse = sweep(type, 50.0), fine = sweep(type, 100.0);
    assert_true(coarse.e_worst < VT_E_TOL);
    assert_true(coarse.tc_worst < VT_TC_TOL);
    /* a consistent integrator gets better with a smaller step */
    assert_true(fine.e_mean < coarse.e_mean);
    assert_true(fine.tc_mean < coarse.tc_mean);
}

static void test_predicted_velocity_integrator_meets_bounds_for_every_pair_type(void **state)
{
    (void)state;
    integrator_under_test = VL_INTEGRATOR_VERLET_PREDICT;
    integrator_name = "predict";
    for (int k = 0; k < PAIR_TYPES; k++) check_pair((enum pair_type)k);
    integrator_under_test = vl_scene_default().integrator;
    integrator_name = "default";
}

static void test_ss_restitution_and_contact_time_match_linear_model(void **state)
{
    (void)state;
    check_pair(PAIR_SS);
}
static void test_sL_restitution_and_contact_time_match_linear_model(void **state)
{
    (void)state;
    check_pair(PAIR_SL);
}
static void test_LL_restitution_and_contact_time_match_linear_model(void **state)
{
    (void)state;
    check_pair(PAIR_LL);
}
static void test_small_plate_restitution_and_contact_time_match_linear_model(void **state)
{
    (void)state;
    check_pair(PAIR_S_PLATE);
}
static void test_large_plate_restitution_and_contact_time_match_linear_model(void **state)
{
    (void)state;
    check_pair(PAIR_L_PLATE);
}

int main(void)
{
    integrator_under_test = vl_scene_default().integrator;
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ss_restitution_and_contact_time_match_linear_model),
        cmocka_unit_test(test_sL_restitution_and_contact_time_match_linear_model),
        cmocka_unit_test(test_LL_restitution_and_contact_time_match_linear_model),
        cmocka_unit_test(test_small_plate_restitution_and_contact_time_match_linear_model),
        cmocka_unit_test(test_large_plate_restitution_and_contact_time_match_linear_model),
        cmocka_unit_test(test_predicted_velocity_integrator_meets_bounds_for_every_pair_type),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
