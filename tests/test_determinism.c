/* test_determinism.c -- same scene and seed, same bits.
 *
 * Built at -O2 and, by `make test`, also at -O0: the golden hash below must
 * come out the same in both (-ffp-contract=off, no -ffast-math, a fixed
 * summation order). When a deliberate change of the physics or of the hash
 * changes it, the test prints the observed value: copy it here on purpose.
 *
 * Scene of the hash tests: a 40 mm box of the paper's layer (rho_s = 0.080,
 * rho_L = 0.132: about 170 spheres) with friction, the history tangential
 * model and the plates vibrating at Gamma = 3.5, started with random
 * velocities so contacts happen from the first steps. */
#include "helpers.h"

#define VT_BOX_M 0.040             /* box side [m] */
#define VT_START_SPEED_M_S 0.5     /* rms initial speed [m/s] */
#define VT_RUN_STEPS 10000
#define VT_SNAP_STEP 5000
#define VT_GOLDEN_STEPS 2000
#define VT_GOLDEN_HASH 0x96cd2ef4b017a02bull /* vl_world_hash after VT_GOLDEN_STEPS, seed 7 */
#define VT_GOLDEN_SEED 7

static vl_scene det_scene(uint64_t seed)
{
    vl_scene s = vl_scene_default();
    s.lx_m = s.ly_m = VT_BOX_M;
    s.tangential = VL_TANGENTIAL_HISTORY;
    s.initial_speed_m_s = VT_START_SPEED_M_S;
    s.seed = seed;
    return s;
}

static uint64_t run_hash(const vl_scene *s, uint64_t steps)
{
    vt_world t = vt_world_must(s);
    assert_int_equal(vl_world_step(t.w, steps), VL_OK);
    uint64_t h = vl_world_hash(t.w);
    vt_world_free(&t);
    return h;
}

static void test_same_seed_same_hash_other_seed_other_hash(void **state)
{
    (void)state;
    vl_scene a = det_scene(1), b = det_scene(2);
    uint64_t h1 = run_hash(&a, VT_RUN_STEPS), h1b = run_hash(&a, VT_RUN_STEPS);
    uint64_t h2 = run_hash(&b, VT_RUN_STEPS);
    printf("  seed 1: %016llx and %016llx, seed 2: %016llx\n", (unsigned long long)h1,
           (unsigned long long)h1b, (unsigned long long)h2);
    assert_true(h1 == h1b);
    assert_true(h1 != h2);
}

static void test_hash_independent_of_thread_count(void **state)
{
    (void)state;
    vl_scene a = det_scene(1), b = det_scene(1);
    b.threads = 2;
    assert_true(run_hash(&a, VT_RUN_STEPS / 4) == run_hash(&b, VT_RUN_STEPS / 4));
}

static void test_snapshot_restore_continue_matches_uninterrupted_run(void **state)
{
    (void)state;
    vl_scene s = det_scene(3);
    const uint64_t reference = run_hash(&s, VT_RUN_STEPS);

    vt_world t = vt_world_must(&s);
    assert_int_equal(vl_world_step(t.w, VT_SNAP_STEP), VL_OK);
    size_t len = vl_world_snapshot_size(t.w);
    void *snap = malloc(len);
    assert_non_null(snap);
    assert_int_equal(vl_world_snapshot(t.w, snap, len), VL_OK);
    uint64_t at_snap = vl_world_hash(t.w);

    /* the same world continues, then goes back to the snapshot and continues again */
    assert_int_equal(vl_world_step(t.w, VT_RUN_STEPS - VT_SNAP_STEP), VL_OK);
    uint64_t straight = vl_world_hash(t.w);
    vl_status st;
    assert_int_equal(vl_world_restore(t.w, snap, len, &st), VL_OK);
    assert_true(vl_world_hash(t.w) == at_snap);
    assert_int_equal(vl_world_steps(t.w), VT_SNAP_STEP);
    assert_int_equal(vl_world_step(t.w, VT_RUN_STEPS - VT_SNAP_STEP), VL_OK);
    uint64_t again = vl_world_hash(t.w);

    /* a second world of the same scene (restore demands it) in its own block */
    vt_world u = vt_world_must(&s);
    assert_int_equal(vl_world_step(u.w, 17), VL_OK); /* it has a history of its own */
    assert_int_equal(vl_world_restore(u.w, snap, len, &st), VL_OK);
    assert_true(vl_world_hash(u.w) == at_snap);
    assert_int_equal(vl_world_step(u.w, VT_RUN_STEPS - VT_SNAP_STEP), VL_OK);
    uint64_t second = vl_world_hash(u.w);
    printf("  reference %016llx, continued %016llx, restored %016llx, second world %016llx\n",
           (unsigned long long)reference, (unsigned long long)straight,
           (unsigned long long)again, (unsigned long long)second);
    assert_true(straight == reference);
    assert_true(again == reference);
    assert_true(second == reference);

    /* a snapshot of another scene is refused with a message */
    vl_scene diff = det_scene(4);
    vt_world d = vt_world_must(&diff);
    assert_int_equal(vl_world_restore(d.w, snap, len, &st), VL_ERR_SNAPSHOT);
    assert_true(strstr(st.message, "scene") != NULL);
    vt_world_free(&d);
    vt_world_free(&u);
    vt_world_free(&t);
    free(snap);
}

static void test_golden_hash_of_small_scene(void **state)
{
    (void)state;
    vl_scene s = det_scene(VT_GOLDEN_SEED);
    uint64_t h = run_hash(&s, VT_GOLDEN_STEPS);
    if (h != VT_GOLDEN_HASH)
        printf("  golden hash differs: observed 0x%016llxull after %d steps (seed %d), expected "
               "0x%016llxull. If the change of the physics is deliberate, set VT_GOLDEN_HASH "
               "to the observed value.\n",
               (unsigned long long)h, VT_GOLDEN_STEPS, VT_GOLDEN_SEED,
               (unsigned long long)VT_GOLDEN_HASH);
    assert_true(h == VT_GOLDEN_HASH);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_seed_same_hash_other_seed_other_hash),
        cmocka_unit_test(test_hash_independent_of_thread_count),
        cmocka_unit_test(test_snapshot_restore_continue_matches_uninterrupted_run),
        cmocka_unit_test(test_golden_hash_of_small_scene),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
