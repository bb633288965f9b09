/* test_health.c -- the step stops with a status that names the step, the
 * particle and the quantity, and never leaves a NaN in the state it reports;
 * bad scenes and impossible placements are refused with a message. */
#include "helpers.h"

/* No finite number hides in the status either. */
static void assert_status_finite(const vl_status *st)
{
    assert_true(isfinite(st->value));
    assert_true(isfinite(st->limit));
}

/* The default layer (about 1,300 spheres, Gamma = 3.5) at dt = t_c / 1.5: the
 * contacts are unresolved (w dt = 2.1 > 2, where Verlet is unstable), so
 * overlaps and speeds blow up within a few impacts. */
#define VT_BAD_STEPS_PER_CONTACT 1.5
#define VT_BAD_MAX_STEPS 2000000

static void test_dt_far_too_large_stops_numeric_naming_step_and_particle_without_nan(void **state)
{
    (void)state;
    vl_scene s = vl_scene_default();
    s.steps_per_contact = VT_BAD_STEPS_PER_CONTACT;
    s.initial_speed_m_s = 0.5;
    vt_world t = vt_world_must(&s);
    vl_code c = VL_OK;
    uint64_t done = 0;
    const uint64_t chunk = 1000;
    while (c == VL_OK && done < VT_BAD_MAX_STEPS) {
        c = vl_world_step(t.w, chunk);
        done += chunk;
        assert_true(vt_state_finite(t.w)); /* never a NaN, also before the stop */
    }
    const vl_status *st = vl_world_status(t.w);
    printf("  stopped: code %d (%s), step %llu, particle %lld, other %lld, %s = %g (limit %g)\n"
           "  message: %s\n",
           (int)c, vl_code_name(c), (unsigned long long)st->step, (long long)st->particle,
           (long long)st->other, st->quantity, st->value, st->limit, st->message);
    assert_int_equal(c, VL_ERR_NUMERIC);
    assert_int_equal(st->code, VL_ERR_NUMERIC);
    assert_true(st->step > 0 && st->step <= vl_world_steps(t.w) + 1);
    assert_true(st->particle >= 0 && st->particle < (int64_t)vl_world_particles(t.w).n);
    assert_true(st->quantity[0] != '\0');
    assert_status_finite(st);
    assert_true(st->value > st->limit);
    char want[64];
    snprintf(want, sizeof want, "step %llu", (unsigned long long)st->step);
    assert_non_null(strstr(st->message, want));
    snprintf(want, sizeof want, "%lld", (long long)st->particle);
    assert_non_null(strstr(st->message, want));
    /* stopped for good: a further step changes nothing and reports the same */
    uint64_t h = vl_world_hash(t.w);
    assert_int_equal(vl_world_step(t.w, 10), VL_ERR_NUMERIC);
    assert_true(vl_world_hash(t.w) == h);
    vt_world_free(&t);
}

/* Two small spheres head-on at 20 m/s: the linear contact would overlap by
 * v t_c / pi = 0.32 mm, far above the 10 % of r_s = 0.12 mm limit, while one
 * step moves them only 20 um (below the per-step limit). */
#define VT_FAST_M_S 20.0

static void test_overlap_above_limit_stops_numeric_naming_both_spheres(void **state)
{
    (void)state;
    vl_scene s = vt_scene_counts(0, 2);
    s.lx_m = s.ly_m = 0.05;
    s.gamma = 0.0;
    s.gravity_m_s2 = 0.0;
    vt_world t = vt_world_must(&s);
    double r = s.species[1].radius_m, z = 0.5 * s.gap_m, y = 0.025;
    double pos[2][3] = { { 0.02, y, z }, { 0.02 + 2.0 * r + 1e-4, y, z } };
    double vel[2][3] = { { VT_FAST_M_S, 0.0, 0.0 }, { -VT_FAST_M_S, 0.0, 0.0 } };
    vt_place(t.w, 2, (const double(*)[3])pos, (const double(*)[3])vel);
    vl_code c = vl_world_step(t.w, 1000);
    const vl_status *st = vl_world_status(t.w);
    printf("  %s\n", st->message);
    assert_int_equal(c, VL_ERR_NUMERIC);
    assert_string_equal(st->quantity, "overlap");
    assert_true((st->particle == 0 && st->other == 1) || (st->particle == 1 && st->other == 0));
    assert_true(st->value > st->limit);
    assert_true(fabs(st->limit - s.max_overlap_fraction * r) < 1e-15);
    assert_status_finite(st);
    assert_true(vt_state_finite(t.w));
    vt_world_free(&t);
}

static void test_sphere_outside_the_plates_stops_escape(void **state)
{
    (void)state;
    const double where[2] = { -1e-3, 0.0 }; /* below the bottom plate; above the top (set below) */
    for (int k = 0; k < 2; k++) {
        vl_scene s = vt_scene_counts(1, 0);
        s.gamma = 0.0;
        vt_world t = vt_world_must(&s);
        double z = k == 0 ? where[0] : s.gap_m + 1e-3;
        double pos[3] = { 0.02, 0.02, z };
        vl_code c = vl_world_set_particle(t.w, 0, pos, NULL, NULL);
        if (c == VL_OK) c = vl_world_step(t.w, 1);
        const vl_status *st = vl_world_status(t.w);
        printf("  %s\n", st->message);
        assert_int_equal(c, VL_ERR_ESCAPE);
        assert_int_equal(st->particle, 0);
        assert_non_null(strstr(st->quantity, k == 0 ? "bottom" : "top"));
        assert_status_finite(st);
        assert_int_equal(vl_world_step(t.w, 1), VL_ERR_ESCAPE);
        vt_world_free(&t);
    }
}

static void test_impossible_placement_fails_with_message(void **state)
{
    (void)state;
    vl_scene s = vl_scene_default();
    s.lx_m = s.ly_m = 0.04;
    s.species[0].volume_fraction = 0.60; /* valid field, but random addition jams near 0.38 */
    s.species[1].volume_fraction = 0.0;
    vl_status st;
    memset(&st, 0, sizeof st);
    vt_world t = vt_world_new(&s, &st);
    printf("  %s\n", st.message);
    assert_null(t.w);
    assert_int_equal(st.code, VL_ERR_PLACEMENT);
    assert_non_null(strstr(st.message, "placement"));
    assert_non_null(strstr(st.message, "species 0"));
}

static void test_bad_scene_field_message_names_field_value_and_range(void **state)
{
    (void)state;
    char msg[VL_MSG_LEN];
    vl_scene s = vl_scene_default();
    s.restitution = 1.5;
    assert_int_equal(vl_scene_check(&s, msg, sizeof msg), VL_ERR_INPUT);
    printf("  %s\n", msg);
    assert_non_null(strstr(msg, "contact.restitution"));
    assert_non_null(strstr(msg, "1.5"));
    assert_non_null(strstr(msg, "(0, 1]"));

    s = vl_scene_default();
    s.gap_m = 5e-3; /* less than a large diameter */
    assert_int_equal(vl_scene_check(&s, msg, sizeof msg), VL_ERR_INPUT);
    printf("  %s\n", msg);
    assert_non_null(strstr(msg, "box.gap"));

    s = vl_scene_default();
    s.contact_time_s = NAN;
    assert_int_equal(vl_scene_check(&s, msg, sizeof msg), VL_ERR_INPUT);
    printf("  %s\n", msg);
    assert_non_null(strstr(msg, "contact.contact_time"));

    /* init refuses it too, with the same message, and sizes it as 0 */
    s = vl_scene_default();
    s.friction = -0.1;
    assert_int_equal(vl_world_size(&s), 0);
    vl_status st;
    vt_world t = vt_world_new(&s, &st);
    assert_null(t.w);
    assert_int_equal(st.code, VL_ERR_INPUT);
    assert_non_null(strstr(st.message, "contact.friction"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_dt_far_too_large_stops_numeric_naming_step_and_particle_without_nan),
        cmocka_unit_test(test_overlap_above_limit_stops_numeric_naming_both_spheres),
        cmocka_unit_test(test_sphere_outside_the_plates_stops_escape),
        cmocka_unit_test(test_impossible_placement_fails_with_message),
        cmocka_unit_test(test_bad_scene_field_message_names_field_value_and_range),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
