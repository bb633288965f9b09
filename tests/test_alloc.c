/* test_alloc.c -- the step allocates nothing.
 *
 * This binary defines malloc, calloc, realloc, free, aligned_alloc and
 * posix_memalign itself: they count the calls while `counting` is on and
 * forward to glibc's __libc_* entry points. Under AddressSanitizer (make
 * sanitize), whose allocator must not be bypassed, the counting is done by
 * its malloc and free hooks instead. A self-check first proves that a
 * deliberate malloc/free inside the counted window is seen, so the zero
 * below cannot come from a counter that is never reached.
 *
 * Scene: the fig2 layer of docs/presets.md (r_L = 4 mm, L = 160 mm, 116 large,
 * 2595 small) with friction, the history (Cundall-Strack) tangential model
 * and the health checks on, 10,000 steps at Gamma = 3.5, started with random
 * velocities (rms VT_START_SPEED) so that sphere-sphere and sphere-plate
 * contacts, their springs and the rebuilds that carry them all happen inside
 * the counted window. */
#include "helpers.h"

#include <stdatomic.h>

#define VT_START_SPEED_M_S 0.5 /* rms initial speed [m/s] */
#define VT_CHUNK 100            /* steps between reading the contact counter */

static atomic_long n_alloc, n_free; /* calls seen while counting */
static atomic_int counting;

#if defined(__SANITIZE_ADDRESS__)
#define VT_HOOKS 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define VT_HOOKS 1
#endif
#endif

#ifdef VT_HOOKS
/* from sanitizer/allocator_interface.h (not shipped with every compiler) */
int __sanitizer_install_malloc_and_free_hooks(void (*malloc_hook)(const volatile void *, size_t),
                                              void (*free_hook)(const volatile void *));
static void on_malloc(const volatile void *p, size_t n)
{
    (void)p; (void)n;
    if (atomic_load(&counting)) atomic_fetch_add(&n_alloc, 1);
}
static void on_free(const volatile void *p)
{
    (void)p;
    if (atomic_load(&counting)) atomic_fetch_add(&n_free, 1);
}
static void install_counter(void) { __sanitizer_install_malloc_and_free_hooks(on_malloc, on_free); }
#else
extern void *__libc_malloc(size_t);
extern void *__libc_calloc(size_t, size_t);
extern void *__libc_realloc(void *, size_t);
extern void __libc_free(void *);
extern void *__libc_memalign(size_t, size_t);

static inline void count_alloc(void)
{
    if (atomic_load(&counting)) atomic_fetch_add(&n_alloc, 1);
}
void *malloc(size_t n) { count_alloc(); return __libc_malloc(n); }
void *calloc(size_t k, size_t n) { count_alloc(); return __libc_calloc(k, n); }
void *realloc(void *p, size_t n) { count_alloc(); return __libc_realloc(p, n); }
void free(void *p)
{
    if (p && atomic_load(&counting)) atomic_fetch_add(&n_free, 1);
    __libc_free(p);
}
void *aligned_alloc(size_t align, size_t n) { count_alloc(); return __libc_memalign(align, n); }
int posix_memalign(void **out, size_t align, size_t n)
{
    count_alloc();
    *out = __libc_memalign(align, n);
    return *out ? 0 : 12; /* ENOMEM */
}
static void install_counter(void) {}
#endif

static void count_on(void)
{
    atomic_store(&n_alloc, 0);
    atomic_store(&n_free, 0);
    atomic_store(&counting, 1);
}
static void count_off(void) { atomic_store(&counting, 0); }

/* Called through volatile pointers so the compiler cannot drop the pair. */
static void *(*volatile vt_malloc)(size_t) = malloc;
static void *(*volatile vt_calloc)(size_t, size_t) = calloc;
static void *(*volatile vt_realloc)(void *, size_t) = realloc;
static void (*volatile vt_free)(void *) = free;

static void test_counter_sees_a_deliberate_malloc_calloc_realloc_free(void **state)
{
    (void)state;
    install_counter();
    count_on();
    void *p = vt_malloc(64);
    void *q = vt_calloc(4, 16);
    p = vt_realloc(p, 4096);
    vt_free(p);
    vt_free(q);
    count_off();
    long a = atomic_load(&n_alloc), f = atomic_load(&n_free);
    printf("  self-check: %ld allocations and %ld frees seen (3 and 2 made)\n", a, f);
    assert_true(a >= 3);
    assert_true(f >= 2);
}

static void fig2_history_steps_make_no_allocation(int threads)
{
    install_counter();
    vl_scene s = vt_scene_counts(116, 2595);
    s.lx_m = s.ly_m = 0.160;
    s.threads = threads;
    s.tangential = VL_TANGENTIAL_HISTORY;
    s.initial_speed_m_s = VT_START_SPEED_M_S;
    assert_true(s.friction > 0.0 && s.friction_wall > 0.0);
    assert_true(s.max_overlap_fraction > 0.0 && s.max_overlap_fraction < 1.0); /* health on */
    vt_world t = vt_world_must(&s);
    /* one step outside the window: lazy first-use work (none expected) is not the steady state */
    assert_int_equal(vl_world_step(t.w, 1), VL_OK);
    const uint64_t steps = 10000;
    vl_code c = VL_OK;
    uint64_t contact_steps = 0; /* sum over chunk ends of the contacts then */
    count_on();
    for (uint64_t n = 0; n < steps && c == VL_OK; n += VT_CHUNK) {
        c = vl_world_step(t.w, VT_CHUNK);
        contact_steps += vl_world_counters(t.w).contacts;
    }
    uint64_t hash = vl_world_hash(t.w);
    count_off();
    long a = atomic_load(&n_alloc), f = atomic_load(&n_free);
    vl_counters k = vl_world_counters(t.w);
    printf("  %llu steps of %zu spheres on %d thread(s): %ld allocations, %ld frees; %llu rebuilds, "
           "%.1f sphere contacts on average, hash %016llx\n",
           (unsigned long long)steps, vl_world_particles(t.w).n, threads, a, f,
           (unsigned long long)k.rebuilds, (double)contact_steps * VT_CHUNK / steps,
           (unsigned long long)hash);
    assert_int_equal(c, VL_OK);
    assert_int_equal(vl_world_steps(t.w), steps + 1);
    /* the run did the work whose allocations we look for */
    assert_true(k.rebuilds > 1);
    assert_true(contact_steps * VT_CHUNK > steps); /* more than one contact at a time on average */
    assert_int_equal(a, 0);
    assert_int_equal(f, 0);
    vt_world_free(&t);
}

static void test_fig2_history_10000_steps_make_no_allocation(void **state)
{
    (void)state;
    fig2_history_steps_make_no_allocation(1);
}

/* The threaded step too: its thread pool is made at init, not in the step. */
static void test_fig2_history_10000_steps_on_two_threads_make_no_allocation(void **state)
{
    (void)state;
    fig2_history_steps_make_no_allocation(2);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_counter_sees_a_deliberate_malloc_calloc_realloc_free),
        cmocka_unit_test(test_fig2_history_10000_steps_make_no_allocation),
        cmocka_unit_test(test_fig2_history_10000_steps_on_two_threads_make_no_allocation),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
