/* test_determinism.c -- same scene and seed, same bits.
 *
 * Built at -O2 and, by `make test`, also at -O0: the golden hash below must
 * come out the same in both (-ffp-contract=off, no -ffast-math, a fixed
 * summation order). When a deliberate change of the physics or of the hash
 * changes it, the test prints the observed value: copy it here on purpose.
 * Two goldens: vl_world_hash (the whole state, including contact-table
 * bookkeeping and the scene hash, so it also moves when those change their
 * form) and a hash of the trajectory alone computed here (unwrapped
 * positions, velocities and spins in id order), which moves only when the
 * physics' bits do: if only the first differs, the dynamics is unchanged.
 *
 * Scene of the hash tests: a 40 mm box of the paper's layer (rho_s = 0.080,
 * rho_L = 0.132: about 170 spheres) with friction, the history tangential
 * model and the plates vibrating at Gamma = 3.5, started with random
 * velocities so contacts happen from the first steps. */
#include "helpers.h"
#include "internal.h"

#define VT_BOX_M 0.040             /* box side [m] */
#define VT_START_SPEED_M_S 0.5     /* rms initial speed [m/s] */
#define VT_RUN_STEPS 10000
#define VT_SNAP_STEP 5000
#define VT_GOLDEN_STEPS 2000
#define VT_GOLDEN_HASH 0x794abcd180abee95ull /* vl_world_hash after VT_GOLDEN_STEPS, seed 7 */
#define VT_GOLDEN_STATE 0xbf8f7d6fd2742f5full /* trajectory_hash after VT_GOLDEN_STEPS, seed 7 */
#define VT_GOLDEN_SEED 7
#define VT_SHORTCUT_CHUNKS 10      /* shortcut test: hashes compared after each chunk */
#define VT_SHORTCUT_STEPS 1000     /* ... of this many steps */
#define VT_SHORTCUT_BIG_BOX_M 0.060 /* ... also in this box [m] (7 cells a side) */
#define VT_INVARIANT_STEPS 20000   /* free-sphere invariant: steps checked one by one */
#define VT_BOUND_STEPS 30000       /* move bound test: steps checked one by one */

/* FNV-1a over unwrapped positions, velocities and spins, in id order. */
static uint64_t trajectory_hash(const vl_world *w)
{
    const vl_scene *s = vl_world_scene(w);
    vl_particles p = vl_world_particles(w);
    uint64_t h = 0xcbf29ce484222325ull;
    for (uint32_t id = 0; id < p.n; id++) {
        size_t i = vt_slot(w, id);
        double v[9] = { p.x[i] + p.image_x[i] * s->lx_m, p.y[i] + p.image_y[i] * s->ly_m, p.z[i],
                        p.vx[i], p.vy[i], p.vz[i], p.wx[i], p.wy[i], p.wz[i] };
        const unsigned char *c = (const unsigned char *)v;
        for (size_t b = 0; b < sizeof v; b++) {
            h ^= c[b];
            h *= 0x100000001b3ull;
        }
    }
    return h;
}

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
    vt_world t = vt_world_must(&s);
    assert_int_equal(vl_world_step(t.w, VT_GOLDEN_STEPS), VL_OK);
    uint64_t h = vl_world_hash(t.w), traj = trajectory_hash(t.w);
    vt_world_free(&t);
    if (traj != VT_GOLDEN_STATE)
        printf("  golden trajectory differs: observed 0x%016llxull after %d steps (seed %d), "
               "expected 0x%016llxull: the physics' bits changed. If that is deliberate, set "
               "VT_GOLDEN_STATE to the observed value.\n",
               (unsigned long long)traj, VT_GOLDEN_STEPS, VT_GOLDEN_SEED,
               (unsigned long long)VT_GOLDEN_STATE);
    if (h != VT_GOLDEN_HASH)
        printf("  golden hash differs: observed 0x%016llxull after %d steps (seed %d), expected "
               "0x%016llxull. If the change of the physics is deliberate, set VT_GOLDEN_HASH "
               "to the observed value.\n",
               (unsigned long long)h, VT_GOLDEN_STEPS, VT_GOLDEN_SEED,
               (unsigned long long)VT_GOLDEN_HASH);
    assert_true(traj == VT_GOLDEN_STATE);
    assert_true(h == VT_GOLDEN_HASH);
}

/* The step's shortcuts for spheres that touch nothing (kick and drift of
 * unmarked blocks without their force, torque or spin; plate blocks skipped
 * on z alone) give the bits of the full computation: a world with them
 * turned off follows the same trajectory, with spin and without, serial and
 * on two threads, with every integrator, also after velocities and spins of
 * -0 are set; and the rebuild's periodic shifts taken from the partners'
 * cells give the list found partner by partner. */
static void run_with_and_without_shortcuts(vl_scene s)
{
    vt_world on = vt_world_must(&s), off = vt_world_must(&s);
    off.w->shortcuts_off = true;
    const double minus0[3] = { -0.0, -0.0, -0.0 };
    for (int k = 0; k < VT_SHORTCUT_CHUNKS; k++) {
        if (k == VT_SHORTCUT_CHUNKS / 2) /* every sphere at rest, spinless, in zeros of -0 */
            for (uint32_t id = 0; id < vl_world_particles(on.w).n; id++) {
                assert_int_equal(vl_world_set_particle(on.w, id, NULL, minus0, minus0), VL_OK);
                assert_int_equal(vl_world_set_particle(off.w, id, NULL, minus0, minus0), VL_OK);
            }
        assert_int_equal(vl_world_step(on.w, VT_SHORTCUT_STEPS), VL_OK);
        assert_int_equal(vl_world_step(off.w, VT_SHORTCUT_STEPS), VL_OK);
        assert_true(trajectory_hash(on.w) == trajectory_hash(off.w));
    }
    assert_true(vl_world_hash(on.w) == vl_world_hash(off.w));
    vt_world_free(&on);
    vt_world_free(&off);
}

static void test_shortcuts_for_free_spheres_keep_the_bits(void **state)
{
    (void)state;
    const vl_scene base = det_scene(11);
    for (int integrator = 0; integrator < 4; integrator++) {
        vl_scene s = base;
        s.integrator = (vl_integrator)integrator;
        run_with_and_without_shortcuts(s);
        s.threads = 2;
        run_with_and_without_shortcuts(s);
        s.threads = 1;
        s.friction = s.friction_wall = 0.0; /* no spin arrays */
        run_with_and_without_shortcuts(s);
    }
    /* a box of 7 cells a side: the rebuild takes a partner's periodic shift
       from its cell (the 40 mm box has 4, where it is found per partner) */
    vl_scene big = base;
    big.lx_m = big.ly_m = VT_SHORTCUT_BIG_BOX_M;
    run_with_and_without_shortcuts(big);
}

/* The drift skips the displacement test of a block whose every move since
 * the rebuild was within the move bound, for the bound's steps after it: it
 * must rebuild on the same steps as the test everywhere (the tests'
 * shortcuts_off), and the skipping and the blocks found moving over the bound
 * must both have happened, or the test says nothing. Step by step, serial and
 * on two threads. */
static void run_move_bound(vl_scene s)
{
    vt_world on = vt_world_must(&s), off = vt_world_must(&s);
    off.w->shortcuts_off = true;
    uint64_t bounded_steps = 0, over_blocks = 0;
    for (int k = 0; k < VT_BOUND_STEPS; k++) {
        const vl_world *w = on.w;
        if (w->move_bound > 0.0 && w->step - w->rebuild_step < w->bound_steps) bounded_steps++;
        assert_int_equal(vl_world_step(on.w, 1), VL_OK);
        assert_int_equal(vl_world_step(off.w, 1), VL_OK);
        assert_int_equal(vl_world_counters(on.w).rebuilds, vl_world_counters(off.w).rebuilds);
        if (w->step - w->rebuild_step == 0 || k + 1 == VT_BOUND_STEPS) /* a rebuild clears them */
            continue;
        for (size_t b = 0; b < w->n / VL_PLATE_BLOCK; b++) over_blocks += w->a.move_over[b];
    }
    assert_true(trajectory_hash(on.w) == trajectory_hash(off.w));
    assert_true(vl_world_hash(on.w) == vl_world_hash(off.w));
    printf("  move bound (%d thread%s): %llu of %d steps skipped tests, %llu block-steps over the bound, "
           "%llu rebuilds, the same as testing everywhere\n", s.threads, s.threads > 1 ? "s" : "",
           (unsigned long long)bounded_steps, VT_BOUND_STEPS, (unsigned long long)over_blocks,
           (unsigned long long)vl_world_counters(on.w).rebuilds);
    assert_true(bounded_steps > VT_BOUND_STEPS / 2);
    assert_true(over_blocks > 0);
    vt_world_free(&on);
    vt_world_free(&off);
}

static void test_move_bound_rebuilds_on_the_same_steps(void **state)
{
    (void)state;
    vl_scene s = det_scene(12);
    run_move_bound(s);
    s.threads = 2;
    run_move_bound(s);
}

/* What the free-sphere kick relies on, after every step: a sphere with
 * neither mark holds gravity alone and, with predictions, its predicted
 * velocity and spin are its velocity and spin (vz aside: the closing half
 * kick has moved it). Rebuilds reorder the spheres (and must carry the
 * marks): with the default skin there are hundreds in the run. */
static void test_unmarked_spheres_hold_gravity_and_their_predictions(void **state)
{
    (void)state;
    vl_scene s = det_scene(12);
    s.integrator = VL_INTEGRATOR_VERLET_PREDICT_EDGE;
    vt_world t = vt_world_must(&s);
    const vl_world *w = t.w;
    const vl_arrays *a = &w->a;
    size_t checked = 0, bad = 0;
    for (int k = 0; k < VT_INVARIANT_STEPS; k++) {
        assert_int_equal(vl_world_step(t.w, 1), VL_OK);
        for (size_t i = 0; i < w->n; i++) {
            if (a->contact_mark[i]) continue;
            checked++;
            bool ok = a->fx[i] == 0.0 && a->fy[i] == 0.0 && a->fz[i] == -a->mass[i] * w->gravity &&
                      a->tx[i] == 0.0 && a->ty[i] == 0.0 && a->tz[i] == 0.0 &&
                      a->px[i] == a->vx[i] && a->py[i] == a->vy[i] && a->pwx[i] == a->wx[i] &&
                      a->pwy[i] == a->wy[i] && a->pwz[i] == a->wz[i];
            if (!ok && bad++ == 0)
                printf("  step %llu, slot %zu: unmarked but not free\n",
                       (unsigned long long)w->step, i);
        }
    }
    printf("  %zu unmarked sphere-steps checked over %llu rebuilds, %zu not free\n", checked,
           (unsigned long long)w->counters.rebuilds, bad);
    assert_true(bad == 0);
    vt_world_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_same_seed_same_hash_other_seed_other_hash),
        cmocka_unit_test(test_hash_independent_of_thread_count),
        cmocka_unit_test(test_snapshot_restore_continue_matches_uninterrupted_run),
        cmocka_unit_test(test_golden_hash_of_small_scene),
        cmocka_unit_test(test_shortcuts_for_free_spheres_keep_the_bits),
        cmocka_unit_test(test_move_bound_rebuilds_on_the_same_steps),
        cmocka_unit_test(test_unmarked_spheres_hold_gravity_and_their_predictions),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
