/* test_set_particle.c -- vl_world_set_particle runs no second force pass at
 * the step: with the history model such a pass advanced every tangential
 * spring a second time (and ran the edge correction's plate at step
 * 2^64 - 1 at step 0). A sphere set to its own state leaves every other
 * pair's spring and every other sphere's force as they were, bit for bit,
 * and the run goes on healthy. */
#include "helpers.h"
#include "internal.h"

#define VT_BOX_M 0.040          /* box side [m] ... */
#define VT_SMALL_FRACTION 0.25  /* ... of dense small spheres: about 500, tens of contacts */
#define VT_START_SPEED_M_S 0.5  /* rms initial speed [m/s] */
#define VT_CHUNK_STEPS 200      /* steps between looks for touching pairs ... */
#define VT_MAX_STEPS 20000      /* ... up to this many */
#define VT_MIN_SPRINGS 10       /* touching springs of other pairs the check must see */
#define VT_AFTER_STEPS 2000     /* steps run on after the set */

static void test_set_particle_leaves_other_springs_and_forces(void **state)
{
    (void)state;
    vl_scene s = vl_scene_default();
    s.lx_m = s.ly_m = VT_BOX_M;
    s.tangential = VL_TANGENTIAL_HISTORY;
    s.initial_speed_m_s = VT_START_SPEED_M_S;
    s.species[1].volume_fraction = VT_SMALL_FRACTION;
    s.seed = 11;
    vt_world t = vt_world_must(&s);
    vl_world *w = t.w;
    const vl_arrays *a = &w->a;
    for (;;) {
        assert_int_equal(vl_world_step(w, VT_CHUNK_STEPS), VL_OK);
        size_t touching = 0;
        for (size_t q = 0; q < w->n_pairs; q++) touching += (a->pair_flags[q] & VL_PAIR_TOUCH) != 0;
        if (touching >= 2 * VT_MIN_SPRINGS) break;
        assert_true(vl_world_steps(w) < VT_MAX_STEPS);
    }
    const size_t np = w->n_pairs, n = w->n;
    /* the sphere with the most touching pairs */
    size_t best = 0, best_count = 0;
    for (size_t i = 0; i < n; i++) {
        size_t c = 0;
        for (size_t q = 0; q < np; q++)
            c += (a->pair_i[q] == i || a->pair_j[q] == i) && (a->pair_flags[q] & VL_PAIR_TOUCH);
        if (c > best_count) { best = i; best_count = c; }
    }
    double *xi = malloc(3 * np * sizeof(double)), *f = malloc(3 * n * sizeof(double));
    assert_non_null(xi);
    assert_non_null(f);
    memcpy(xi, a->pair_xi, 3 * np * sizeof(double));
    for (size_t i = 0; i < n; i++) { f[3 * i] = a->fx[i]; f[3 * i + 1] = a->fy[i]; f[3 * i + 2] = a->fz[i]; }
    const uint64_t step = vl_world_steps(w);
    const double p[3] = { a->x[best], a->y[best], a->z[best] },
                 v[3] = { a->vx[best], a->vy[best], a->vz[best] },
                 om[3] = { a->wx[best], a->wy[best], a->wz[best] };
    assert_int_equal(vl_world_set_particle(w, a->id[best], p, v, om), VL_OK);
    size_t springs = 0, moved = 0, forces_moved = 0;
    for (size_t q = 0; q < np; q++) {
        if (a->pair_i[q] == best || a->pair_j[q] == best) continue;
        springs += xi[3 * q] != 0.0 || xi[3 * q + 1] != 0.0 || xi[3 * q + 2] != 0.0;
        moved += memcmp(&xi[3 * q], &a->pair_xi[3 * q], 3 * sizeof(double)) != 0;
    }
    for (size_t i = 0; i < n; i++)
        if (i != best)
            forces_moved += f[3 * i] != a->fx[i] || f[3 * i + 1] != a->fy[i] || f[3 * i + 2] != a->fz[i];
    printf("  set sphere %u (%zu touching pairs) at step %llu: the springs of %zu other pairs "
           "(%zu touching) and %zu of %zu other forces changed\n",
           a->id[best], best_count, (unsigned long long)step, moved, springs, forces_moved, n - 1);
    assert_true(springs >= VT_MIN_SPRINGS);
    assert_true(best_count > 0);
    assert_int_equal(moved, 0);
    assert_int_equal(forces_moved, 0);
    assert_true(vl_world_steps(w) == step);
    /* its own springs start afresh, and its force is gravity alone */
    for (size_t q = 0; q < np; q++)
        if (a->pair_i[q] == best || a->pair_j[q] == best)
            assert_true(a->pair_xi[3 * q] == 0.0 && !(a->pair_flags[q] & VL_PAIR_TOUCH));
    assert_true(a->fx[best] == 0.0 && a->fz[best] == -a->mass[best] * s.gravity_m_s2);
    assert_int_equal(vl_world_step(w, VT_AFTER_STEPS), VL_OK);
    assert_true(vt_state_finite(w));
    free(xi);
    free(f);
    vt_world_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_set_particle_leaves_other_springs_and_forces),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
