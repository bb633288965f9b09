/* test_blocking.c -- the blocking analysis on synthetic series whose answer
 * is exact: AR(1) x_t = phi x_{t-1} + sqrt(1 - phi^2) e_t, unit variance,
 * correlation phi^|t|, so the variance of the mean of n samples is
 *     (1/n^2) [n + 2 sum_{t=1}^{n-1} (n - t) phi^t]
 * and tau_int = (1/2)(1 + phi)/(1 - phi) samples for long series. No world. */
#include "helpers.h"
#include "internal.h"

#define AR_SAMPLES 65536   /* per series */
#define AR_SERIES 400      /* independent series for the coverage */
#define AR_PHI 0.95        /* tau_int = 19.5 samples */
#define AR_SEED 12345
#define ERR_TOLERANCE 0.15 /* reported error (rms over the series) vs exact */
#define COVER_LO 0.62      /* 1-sigma coverage over AR_SERIES series: 68.3 % +- 2.3 % (1 sigma) */
#define COVER_HI 0.74
#define TAU_TOLERANCE 0.15 /* mean reported tau vs exact */
#define SLOW_TAU 3277.0    /* a slow component's correlation time [samples]: 1/20 of a series */
#define SLOW_AMPLITUDE 0.05 /* its standard deviation, against the fast part's 1 */
#define SLOW_TOLERANCE 0.25 /* "silently small": unflagged and this much below the exact error */
#define SLOW_MIN_FLAGGED 30 /* of 50 such series (39 with this seed; 0 without the check) */

typedef struct ar_acc {
    double mean[VL_BLOCK_LEVELS], m2[VL_BLOCK_LEVELS], pend[VL_BLOCK_LEVELS];
} ar_acc;

static double exact_var_of_mean(double phi, uint64_t n)
{
    double s = (double)n, p = 1.0;
    for (uint64_t t = 1; t < n; t++) {
        p *= phi;
        s += 2.0 * (double)(n - t) * p;
    }
    return s / ((double)n * (double)n);
}

/* One stationary AR(1) series through the accumulator: its mean, estimate. */
static double ar_series(uint64_t rng[4], double phi, uint64_t n, vl_block_est *e)
{
    ar_acc acc;
    memset(&acc, 0, sizeof acc);
    vl_blocks b = { 1, VL_BLOCK_LEVELS, acc.mean, acc.m2, acc.pend };
    const double kick = sqrt(1.0 - phi * phi);
    double x = vl__rng_normal(rng), sum = 0.0;
    for (uint64_t t = 0; t < n; t++) {
        double v = x;
        sum += x;
        vl__block_push(&b, t, &v, NULL);
        x = phi * x + kick * vl__rng_normal(rng);
    }
    vl__block_estimate(acc.m2, 1, VL_BLOCK_LEVELS, n, e);
    /* the running mean is the plain mean */
    assert_true(fabs(acc.mean[0] - sum / (double)n) < 1e-12);
    return acc.mean[0];
}

static void test_ar1_error_within_15_percent_and_1sigma_covers_68_percent(void **state)
{
    (void)state;
    uint64_t rng[4];
    vl__rng_seed(rng, AR_SEED);
    const double exact = sqrt(exact_var_of_mean(AR_PHI, AR_SAMPLES));
    const double tau_exact = 0.5 * (1.0 + AR_PHI) / (1.0 - AR_PHI);
    double sum_e2 = 0.0, sum_tau = 0.0;
    int covered = 0, flagged = 0;
    for (int s = 0; s < AR_SERIES; s++) {
        vl_block_est e;
        double m = ar_series(rng, AR_PHI, AR_SAMPLES, &e);
        sum_e2 += e.err * e.err;
        sum_tau += e.tau_samples;
        covered += fabs(m) <= e.err;
        flagged += e.lower_bound;
    }
    const double rms = sqrt(sum_e2 / AR_SERIES), cover = (double)covered / AR_SERIES;
    const double tau = sum_tau / AR_SERIES;
    printf("  AR(1) phi %.2f, %d samples: exact err %.5f, reported rms %.5f (%+.1f %%), "
           "tau %.2f samples (exact %.2f), coverage %.3f, %d flagged\n",
           AR_PHI, AR_SAMPLES, exact, rms, 100.0 * (rms / exact - 1.0), tau, tau_exact, cover,
           flagged);
    assert_true(fabs(rms / exact - 1.0) < ERR_TOLERANCE);
    assert_true(cover >= COVER_LO && cover <= COVER_HI);
    assert_true(fabs(tau / tau_exact - 1.0) < TAU_TOLERANCE);
    /* the plateau check's false alarms: at most VL_BLOCK_RISE_P per level tested */
    assert_true(flagged <= AR_SERIES / 100);
}

/* One long series: its own error within 15 % of the exact one. */
static void test_ar1_single_long_series_error_within_15_percent(void **state)
{
    (void)state;
    uint64_t rng[4];
    vl__rng_seed(rng, AR_SEED + 1);
    const uint64_t n = 1u << 22;
    vl_block_est e;
    ar_series(rng, AR_PHI, n, &e);
    const double exact = sqrt(exact_var_of_mean(AR_PHI, n));
    printf("  one series of %llu: err %.6f, exact %.6f, level %d, %llu blocks\n",
           (unsigned long long)n, e.err, exact, e.level, (unsigned long long)e.blocks);
    assert_false(e.lower_bound);
    assert_true(fabs(e.err / exact - 1.0) < ERR_TOLERANCE);
}

/* A series far shorter than its correlation time: flagged, and the error
 * it gives is below the exact one (a lower bound, as flagged). */
static void test_too_short_series_is_flagged_lower_bound(void **state)
{
    (void)state;
    uint64_t rng[4];
    vl__rng_seed(rng, AR_SEED + 2);
    const double phi = 0.999; /* tau_int ~ 1000 samples */
    const uint64_t n = 2000;
    int flagged = 0, below = 0;
    const double exact = sqrt(exact_var_of_mean(phi, n));
    for (int s = 0; s < 50; s++) {
        vl_block_est e;
        ar_series(rng, phi, n, &e);
        flagged += e.lower_bound;
        below += e.err < exact;
    }
    printf("  phi %.3f, %llu samples: %d of 50 flagged, %d below the exact error\n", phi,
           (unsigned long long)n, flagged, below);
    assert_int_equal(flagged, 50);
    assert_true(below >= 45);
}

/* A fast AR(1) plus a small slow one (a slowly changing state) that holds
 * most of the error of the mean: the rule's level, chosen from the fast
 * part, is too short to see it, and without the plateau check every series
 * reports the fast part's error alone. The check flags most of them; a
 * series whose slow part happened to vary little stays unflagged and small
 * (one run cannot tell), which the printed count shows. */
static void test_slow_component_is_measured_or_flagged(void **state)
{
    (void)state;
    uint64_t rng[4];
    vl__rng_seed(rng, AR_SEED + 5);
    const double fast = 0.5, slow = 1.0 - 1.0 / SLOW_TAU;
    const double exact = sqrt(exact_var_of_mean(fast, AR_SAMPLES) +
                              SLOW_AMPLITUDE * SLOW_AMPLITUDE *
                                  exact_var_of_mean(slow, AR_SAMPLES));
    int flagged = 0, small = 0;
    for (int s = 0; s < 50; s++) {
        ar_acc acc;
        memset(&acc, 0, sizeof acc);
        vl_blocks b = { 1, VL_BLOCK_LEVELS, acc.mean, acc.m2, acc.pend };
        double x = vl__rng_normal(rng), y = SLOW_AMPLITUDE * vl__rng_normal(rng);
        const double kx = sqrt(1.0 - fast * fast), ky = SLOW_AMPLITUDE * sqrt(1.0 - slow * slow);
        for (uint64_t t = 0; t < AR_SAMPLES; t++) {
            double v = x + y;
            vl__block_push(&b, t, &v, NULL);
            x = fast * x + kx * vl__rng_normal(rng);
            y = slow * y + ky * vl__rng_normal(rng);
        }
        vl_block_est e;
        vl__block_estimate(acc.m2, 1, VL_BLOCK_LEVELS, AR_SAMPLES, &e);
        flagged += e.lower_bound;
        small += !e.lower_bound && e.err < (1.0 - SLOW_TOLERANCE) * exact;
    }
    printf("  fast AR(1) + slow component: exact err %.4g, %d of 50 flagged, %d silently small\n",
           exact, flagged, small);
    assert_true(flagged >= SLOW_MIN_FLAGGED);
}

/* The series of test_slow_component_is_measured_or_flagged, x = fast +
 * slow, together with a slow variable c that follows the slow part alone
 * (the large spheres' configuration beside T_L): *e is x's own estimate,
 * *ef x's estimate with its plateau held at c's level (the floor). */
static void mixed_series(uint64_t rng[4], uint64_t n, vl_block_est *e, vl_block_est *ef)
{
    const double fast = 0.5, slow = 1.0 - 1.0 / SLOW_TAU;
    ar_acc ax, ac;
    memset(&ax, 0, sizeof ax);
    memset(&ac, 0, sizeof ac);
    vl_blocks bx = { 1, VL_BLOCK_LEVELS, ax.mean, ax.m2, ax.pend };
    vl_blocks bc = { 1, VL_BLOCK_LEVELS, ac.mean, ac.m2, ac.pend };
    double x = vl__rng_normal(rng), y = vl__rng_normal(rng);
    const double kx = sqrt(1.0 - fast * fast), ky = sqrt(1.0 - slow * slow);
    for (uint64_t t = 0; t < n; t++) {
        double v = x + SLOW_AMPLITUDE * y, c = y;
        vl__block_push(&bx, t, &v, NULL);
        vl__block_push(&bc, t, &c, NULL);
        x = fast * x + kx * vl__rng_normal(rng);
        y = slow * y + ky * vl__rng_normal(rng);
    }
    vl_block_est ec;
    vl__block_estimate(ac.m2, 1, VL_BLOCK_LEVELS, n, &ec);
    vl__block_estimate(ax.m2, 1, VL_BLOCK_LEVELS, n, e);
    vl__block_estimate_floor(ax.m2, 1, VL_BLOCK_LEVELS, n,
                             ec.lower_bound ? VL_BLOCK_FLOOR_NONE : ec.level, ef);
}

/* The floor: a short run whose slow variable has no plateau flags x too,
 * so none is silently small (11 of 50 are without it); a run long for the
 * slow part (n / tau = 320) reads x at the slow variable's plateau and its
 * error is as right as x's own (rms within 15 % of the exact one), with
 * hardly any flagged. */
static void test_floor_of_the_slow_variable(void **state)
{
    (void)state;
    uint64_t rng[4];
    vl__rng_seed(rng, AR_SEED + 6);
    const double fast = 0.5, slow = 1.0 - 1.0 / SLOW_TAU;
    int small = 0, small_own = 0;
    const double exact = sqrt(exact_var_of_mean(fast, AR_SAMPLES) +
                              SLOW_AMPLITUDE * SLOW_AMPLITUDE *
                                  exact_var_of_mean(slow, AR_SAMPLES));
    for (int s = 0; s < 50; s++) {
        vl_block_est e, ef;
        mixed_series(rng, AR_SAMPLES, &e, &ef);
        small_own += !e.lower_bound && e.err < (1.0 - SLOW_TOLERANCE) * exact;
        small += !ef.lower_bound && ef.err < (1.0 - SLOW_TOLERANCE) * exact;
    }
    const uint64_t n = (uint64_t)1 << 20;
    const int series = 40;
    const double exact_long = sqrt(exact_var_of_mean(fast, n) + SLOW_AMPLITUDE * SLOW_AMPLITUDE *
                                                                    exact_var_of_mean(slow, n));
    double e2 = 0.0, e2_own = 0.0;
    int flagged = 0;
    for (int s = 0; s < series; s++) {
        vl_block_est e, ef;
        mixed_series(rng, n, &e, &ef);
        e2_own += e.err * e.err;
        e2 += ef.err * ef.err;
        flagged += ef.lower_bound;
    }
    const double rms = sqrt(e2 / series), rms_own = sqrt(e2_own / series);
    printf("  floor: %d of 50 short series silently small (%d without); %d samples: rms err "
           "%.4g with the floor, %.4g without, exact %.4g, %d of %d flagged\n",
           small, small_own, (int)n, rms, rms_own, exact_long, flagged, series);
    assert_int_equal(small, 0);
    assert_true(fabs(rms / exact_long - 1.0) < ERR_TOLERANCE);
    assert_true(flagged <= series / 10);
}

/* Uncorrelated samples: tau_int = 1/2 sample, and the error is the plain
 * standard error. */
static void test_white_noise_tau_is_half_a_sample(void **state)
{
    (void)state;
    uint64_t rng[4];
    vl__rng_seed(rng, AR_SEED + 3);
    double tau = 0.0;
    for (int s = 0; s < 100; s++) {
        vl_block_est e;
        ar_series(rng, 0.0, 4096, &e);
        assert_false(e.lower_bound);
        tau += e.tau_samples;
    }
    tau /= 100.0;
    printf("  white noise: mean tau %.3f samples\n", tau);
    assert_true(fabs(tau - 0.5) < 0.05);
}

/* The covariance of two quantities gives the error of their difference:
 * of x and x + y (y an AR(1) independent of x) it is the error of y's mean
 * alone, however large x's; 25 %: one series' error of the error. */
static void test_covariance_gives_error_of_a_combination(void **state)
{
    (void)state;
    enum { NQ = 2 };
    static double mean[VL_BLOCK_LEVELS * NQ], m2[VL_BLOCK_LEVELS * NQ],
        pend[VL_BLOCK_LEVELS * NQ], c[VL_BLOCK_LEVELS * 3];
    memset(mean, 0, sizeof mean), memset(m2, 0, sizeof m2), memset(c, 0, sizeof c);
    vl_blocks b = { NQ, VL_BLOCK_LEVELS, mean, m2, pend };
    const size_t idx[NQ] = { 0, 1 };
    vl_block_cov cov = { NQ, idx, c };
    uint64_t rng[4];
    vl__rng_seed(rng, AR_SEED + 4);
    const uint64_t n = 1u << 16;
    double x = 0.0, y = 0.0;
    for (uint64_t t = 0; t < n; t++) {
        x = 0.99 * x + vl__rng_normal(rng); /* strongly correlated, cancels */
        y = 0.9 * y + 0.1 * vl__rng_normal(rng);
        double v[NQ] = { x, x + y };
        vl__block_push(&b, t, v, &cov);
    }
    /* var(q1 - q0) = C11 + C00 - 2 C01 per level */
    double d[VL_BLOCK_LEVELS];
    for (int j = 0; j < VL_BLOCK_LEVELS; j++) {
        const double *C = c + 3 * j;
        d[j] = C[0] + C[2] - 2.0 * C[1];
    }
    vl_block_est e;
    vl__block_estimate(d, 1, VL_BLOCK_LEVELS, n, &e);
    const double exact = 0.1 * sqrt(exact_var_of_mean(0.9, n) / (1.0 - 0.81));
    printf("  difference of two correlated quantities: err %.3g, exact %.3g\n", e.err, exact);
    assert_false(e.lower_bound);
    assert_true(fabs(e.err / exact - 1.0) < 0.25);
}

/* A series that never varied has error 0, and says that 0 is only a lower
 * bound (an empty G(r) bin is not known to be exactly empty). */
static void test_constant_series_is_zero_flagged(void **state)
{
    (void)state;
    ar_acc acc;
    memset(&acc, 0, sizeof acc);
    vl_blocks b = { 1, VL_BLOCK_LEVELS, acc.mean, acc.m2, acc.pend };
    for (uint64_t t = 0; t < 1000; t++) {
        double v = 0.0;
        vl__block_push(&b, t, &v, NULL);
    }
    vl_block_est e;
    vl__block_estimate(acc.m2, 1, VL_BLOCK_LEVELS, 1000, &e);
    assert_true(e.err == 0.0);
    assert_true(e.lower_bound);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_ar1_error_within_15_percent_and_1sigma_covers_68_percent),
        cmocka_unit_test(test_ar1_single_long_series_error_within_15_percent),
        cmocka_unit_test(test_too_short_series_is_flagged_lower_bound),
        cmocka_unit_test(test_slow_component_is_measured_or_flagged),
        cmocka_unit_test(test_floor_of_the_slow_variable),
        cmocka_unit_test(test_white_noise_tau_is_half_a_sample),
        cmocka_unit_test(test_covariance_gives_error_of_a_combination),
        cmocka_unit_test(test_constant_series_is_zero_flagged),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
