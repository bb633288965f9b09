/* test_elementary.c -- the core's own sin, cos and log (core/elementary.c)
 * against libm, over the ranges the state uses: sin and cos of the drive's
 * phase (|x| <= pi) and of the normal deviates (0 <= x < 2 pi), log of the
 * deviates' uniforms (2^-53 <= u <= 1) and of restitutions (0 < e <= 1).
 * Each range densely at random and at its edges (zero, subnormals, the
 * neighbours of multiples of pi/2 and of pi/4, of sqrt(2)/2 and 1), and the
 * whole reduction range up to VL_MATH_TRIG_MAX. The bound is 1 ulp from
 * glibc's value (glibc's are themselves within about half an ulp of the
 * truth); the largest distance seen is printed. The drive's phase reduction
 * (vl_math_turns) is checked against 113-bit arithmetic. */
#include "helpers.h"
#include "elementary.h"

#include <float.h>

#define VT_RANDOM 400000        /* random arguments per range */
#define VT_EDGE_NEIGHBOURS 8    /* ulps either side of each edge point */
#define VT_PIO2_MULTIPLES 2000  /* multiples k pi/2, |k| <= this, as edges */
#define VT_MAX_ULPS 1           /* the bound against libm */
#define VT_TURNS_SAMPLES 200000
/* vl_math_turns: the error bound [turns]: the roundings of the three
 * additions and of k * lo, each at most half an ulp of 1/2 */
#define VT_TURNS_MAX_ERR (4.0 * DBL_EPSILON)

/* splitmix64: the test's own reproducible stream */
static uint64_t vt_rng = 0x243f6a8885a308d3ull;
static uint64_t next_u64(void)
{
    uint64_t z = (vt_rng += 0x9e3779b97f4a7c15ull);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
}
static double uniform(double lo, double hi)
{
    return lo + (hi - lo) * ((double)(next_u64() >> 11) * 0x1.0p-53);
}

/* Position of x on the line of doubles: neighbours differ by one. */
static int64_t ordinal(double x)
{
    int64_t i;
    memcpy(&i, &x, sizeof i);
    return i < 0 ? INT64_MIN - i : i;
}
static double step_ulps(double x, int64_t k)
{
    int64_t o = ordinal(x) + k;
    int64_t i = o < 0 ? INT64_MIN - o : o;
    double y;
    memcpy(&y, &i, sizeof y);
    return y;
}
static uint64_t ulps_apart(double a, double b)
{
    if (isnan(a) || isnan(b)) return isnan(a) && isnan(b) ? 0 : UINT64_MAX;
    int64_t d = ordinal(a) - ordinal(b);
    return d < 0 ? (uint64_t)-d : (uint64_t)d;
}

typedef struct vt_tally {
    const char *name;
    uint64_t n, differ, worst;
    double worst_x;
} vt_tally;

static void tally(vt_tally *t, double x, double ours, double ref)
{
    uint64_t u = ulps_apart(ours, ref);
    t->n++;
    if (u) t->differ++;
    if (u > t->worst) {
        t->worst = u;
        t->worst_x = x;
    }
}

static void report(const vt_tally *t)
{
    printf("  %-28s %8llu arguments, %7llu differ from libm by 1 ulp, worst %llu ulp (at %.17g)\n",
           t->name, (unsigned long long)t->n, (unsigned long long)t->differ,
           (unsigned long long)t->worst, t->worst_x);
}

static void trig_at(vt_tally *ts, vt_tally *tc, double x)
{
    tally(ts, x, vl_math_sin(x), sin(x));
    tally(tc, x, vl_math_cos(x), cos(x));
}

static void trig_range(const char *name_s, const char *name_c, double lo, double hi)
{
    vt_tally ts = { name_s, 0, 0, 0, 0.0 }, tc = { name_c, 0, 0, 0, 0.0 };
    for (int i = 0; i < VT_RANDOM; i++) trig_at(&ts, &tc, uniform(lo, hi));
    /* edges: the ends, zero, the neighbours of k pi/4 inside the range */
    const double edges[] = { lo, hi, 0.0, -0.0, DBL_TRUE_MIN, -DBL_TRUE_MIN, DBL_MIN, 0x1p-27,
                             -0x1p-27, 0x1p-26 };
    for (size_t e = 0; e < sizeof edges / sizeof edges[0]; e++)
        for (int k = -VT_EDGE_NEIGHBOURS; k <= VT_EDGE_NEIGHBOURS; k++) {
            double x = step_ulps(edges[e], k);
            if (x >= lo && x <= hi) trig_at(&ts, &tc, x);
        }
    for (int q = -8 * VT_PIO2_MULTIPLES; q <= 8 * VT_PIO2_MULTIPLES; q++) {
        const double c = (double)q * (M_PI / 4.0);
        if (c < lo || c > hi) continue;
        for (int k = -VT_EDGE_NEIGHBOURS; k <= VT_EDGE_NEIGHBOURS; k++) {
            double x = step_ulps(c, k);
            if (x >= lo && x <= hi) trig_at(&ts, &tc, x);
        }
    }
    report(&ts);
    report(&tc);
    assert_true(ts.worst <= VT_MAX_ULPS);
    assert_true(tc.worst <= VT_MAX_ULPS);
    assert_true(ts.n >= VT_RANDOM && tc.n >= VT_RANDOM);
}

static void test_sin_cos_within_1ulp_on_the_drive_phase(void **state)
{
    (void)state;
    trig_range("sin, |x| <= pi", "cos, |x| <= pi", -M_PI, M_PI);
}

static void test_sin_cos_within_1ulp_on_the_deviates_angle(void **state)
{
    (void)state;
    trig_range("sin, 0 <= x < 2 pi", "cos, 0 <= x < 2 pi", 0.0, 2.0 * M_PI);
}

/* The whole range of the exact reduction, log-uniform in |x|, and the
 * hardest cases of the reduction: the neighbours of large multiples of pi/2
 * (the reduced argument cancels most of x's bits). */
static void test_sin_cos_within_1ulp_over_the_reduction_range(void **state)
{
    (void)state;
    vt_tally ts = { "sin, |x| <= 2^20 pi/2", 0, 0, 0, 0.0 },
             tc = { "cos, |x| <= 2^20 pi/2", 0, 0, 0, 0.0 };
    const double lmax = log2(VL_MATH_TRIG_MAX);
    for (int i = 0; i < VT_RANDOM; i++) {
        double x = exp2(uniform(-30.0, lmax));
        if (x > VL_MATH_TRIG_MAX) x = VL_MATH_TRIG_MAX;
        trig_at(&ts, &tc, next_u64() & 1 ? x : -x);
    }
    for (int i = 0; i < VT_PIO2_MULTIPLES; i++) {
        const double k = (double)(next_u64() % (1u << 20));
        const double c = k * M_PI_2;
        for (int j = -VT_EDGE_NEIGHBOURS; j <= VT_EDGE_NEIGHBOURS; j++) {
            double x = step_ulps(c, j);
            if (x <= VL_MATH_TRIG_MAX) trig_at(&ts, &tc, x);
        }
    }
    trig_at(&ts, &tc, VL_MATH_TRIG_MAX);
    report(&ts);
    report(&tc);
    assert_true(ts.worst <= VT_MAX_ULPS);
    assert_true(tc.worst <= VT_MAX_ULPS);
    /* beyond it, and for Inf and NaN: NaN, never a wrong number */
    const double bad[] = { step_ulps(VL_MATH_TRIG_MAX, 1), -1e7, INFINITY, -INFINITY, NAN };
    for (size_t b = 0; b < sizeof bad / sizeof bad[0]; b++) {
        assert_true(isnan(vl_math_sin(bad[b])));
        assert_true(isnan(vl_math_cos(bad[b])));
    }
}

static void log_at(vt_tally *t, double x) { tally(t, x, vl_math_log(x), log(x)); }

static void test_log_within_1ulp_on_uniforms_and_restitutions(void **state)
{
    (void)state;
    vt_tally tu = { "log, 2^-53 <= u <= 1", 0, 0, 0, 0.0 },
             tw = { "log, 2^-1074 <= x <= max", 0, 0, 0, 0.0 };
    /* the deviates' u = 1 - j 2^-53, densely near 1, and log-uniform down
     * to 2^-53 (where u's of few bits sit) */
    for (int i = 0; i < VT_RANDOM; i++) {
        log_at(&tu, 1.0 - (double)(next_u64() >> 11) * 0x1.0p-53);
        log_at(&tu, exp2(uniform(-53.0, 0.0)));
    }
    const double edges[] = { 1.0, 0x1p-53, 0.5, M_SQRT1_2, 0.9, 0.8, 0.95 };
    for (size_t e = 0; e < sizeof edges / sizeof edges[0]; e++)
        for (int k = -VT_EDGE_NEIGHBOURS; k <= VT_EDGE_NEIGHBOURS; k++) {
            double x = step_ulps(edges[e], k);
            if (x > 0.0 && x <= 1.0) log_at(&tu, x);
        }
    /* every binade, subnormals included: the reduction of the exponent */
    for (int i = 0; i < VT_RANDOM; i++) log_at(&tw, exp2(uniform(-1074.0, 1023.99)));
    const double wide[] = { DBL_TRUE_MIN, DBL_MIN, 2.0, M_SQRT2, 10.0, DBL_MAX, 0x1p-1060 };
    for (size_t e = 0; e < sizeof wide / sizeof wide[0]; e++)
        for (int k = -VT_EDGE_NEIGHBOURS; k <= VT_EDGE_NEIGHBOURS; k++) {
            double x = step_ulps(wide[e], k);
            if (x > 0.0 && isfinite(x)) log_at(&tw, x);
        }
    report(&tu);
    report(&tw);
    assert_true(tu.worst <= VT_MAX_ULPS);
    assert_true(tw.worst <= VT_MAX_ULPS);
    assert_true(vl_math_log(1.0) == 0.0);
    assert_true(vl_math_log(0.0) == -INFINITY && vl_math_log(-0.0) == -INFINITY);
    assert_true(isnan(vl_math_log(-1.0)) && isnan(vl_math_log(NAN)));
    assert_true(vl_math_log(INFINITY) == INFINITY);
}

/* The phase in turns after k steps of hi + lo turns each, against 113-bit
 * arithmetic; and whole turns leave no trace (k steps of exactly 1/4). */
static void test_turns_reduce_exactly_at_any_step(void **state)
{
    (void)state;
    double worst = 0.0;
    for (int i = 0; i < VT_TURNS_SAMPLES; i++) {
        /* turns per step of a drive: nu dt from 1e-9 to 0.1 */
        double nu = uniform(1.0, 1000.0), dt = exp2(uniform(-30.0, -10.0)) / nu * 1e3;
        double hi, lo;
        vl_math_two_prod(nu, dt, &hi, &lo);
        int64_t k = (int64_t)(next_u64() >> (11 + next_u64() % 40));
        if (next_u64() & 1) k = -k;
        double t0 = uniform(-0.5, 0.5);
        double got = vl_math_turns(t0, hi, lo, k);
        __float128 exact = (__float128)t0 + (__float128)k * ((__float128)nu * (__float128)dt);
        __float128 whole = (__float128)(int64_t)exact; /* |exact| < 2^62 */
        __float128 frac = exact - whole;
        if (frac > 0.5Q) frac -= 1.0Q;
        if (frac < -0.5Q) frac += 1.0Q;
        double err = fabs((double)((__float128)got - frac));
        if (err > 0.5) err = fabs(1.0 - err); /* +1/2 and -1/2 are the same phase */
        if (err > worst) worst = err;
        assert_true(got >= -0.5 && got <= 0.5);
    }
    printf("  vl_math_turns: worst error %.3g turns (%.2f x 2^-53) in %d samples, |k| < 2^53\n",
           worst, worst / 0x1p-53, VT_TURNS_SAMPLES);
    assert_true(worst <= VT_TURNS_MAX_ERR);
    for (int64_t k = 0; k < 1000000; k += 9973)
        assert_true(vl_math_turns(0.125, 0.25, 0.0, 4 * k) == 0.125);
    /* rint ties to even, exactly, and two_prod is exact */
    assert_true(vl_math_rint(2.5) == 2.0 && vl_math_rint(-3.5) == -4.0 &&
                vl_math_rint(0x1p52 + 1.0) == 0x1p52 + 1.0 && vl_math_rint(0.49999999999999994) == 0.0);
    for (int i = 0; i < 1000; i++) {
        double a = uniform(-1e6, 1e6), b = uniform(-1e-3, 1e-3), hi, lo;
        vl_math_two_prod(a, b, &hi, &lo);
        assert_true((__float128)hi + (__float128)lo == (__float128)a * (__float128)b);
    }
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_sin_cos_within_1ulp_on_the_drive_phase),
        cmocka_unit_test(test_sin_cos_within_1ulp_on_the_deviates_angle),
        cmocka_unit_test(test_sin_cos_within_1ulp_over_the_reduction_range),
        cmocka_unit_test(test_log_within_1ulp_on_uniforms_and_restitutions),
        cmocka_unit_test(test_turns_reduce_exactly_at_any_step),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
