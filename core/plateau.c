/* plateau.c -- the blocking analysis read at its plateau: the level of
 * blocking.c's accumulator whose error stands for the run, its correlation
 * time, and whether the run was too short for either (docs/errors.md). Apart
 * from blocking.c because it needs GSL's chi^2 quantile and only readers of
 * the averages call it: the lean build of make replay-check leaves it out. */
#include "internal.h"

#include <gsl/gsl_cdf.h>
#include <math.h>

/* err_j^2 from m2_j, NaN with fewer than two blocks */
static double level_var(double m2, uint64_t c)
{
    return c >= 2 ? fmax(m2, 0.0) / ((double)c * (double)(c - 1)) : NAN;
}

void vl__block_estimate(const double *m2, size_t stride, int levels, uint64_t n,
                        vl_block_est *e)
{
    vl__block_estimate_floor(m2, stride, levels, n, 0, e);
}

void vl__block_estimate_floor(const double *m2, size_t stride, int levels, uint64_t n, int min_level,
                              vl_block_est *e)
{
    e->err = e->tau_samples = NAN;
    e->level = -1;
    e->blocks = 0;
    e->lower_bound = true;
    if (n < 2) return;
    const double v0 = level_var(m2[0], n);
    if (!(v0 > 0.0)) { /* constant so far (an empty G(r) bin): 0 is only a lower bound */
        e->err = 0.0;
        e->tau_samples = NAN;
        e->level = 0;
        e->blocks = n;
        return;
    }
    /* the plateau rule (Lee, Needs & Drummond, Phys. Rev. B 83, 245117
     * (2011)): the lowest level whose block length B = 2^j satisfies
     * B^3 > 2 n (err_j / err_0)^4, i.e. blocks long against the correlation
     * time (the bias falls as 1/B) while still many (the error of the error
     * grows as sqrt(B / n)). At least VL_BLOCK_MIN_BLOCKS blocks there, or
     * the run is too short for its own estimate. */
    int best = -1;
    double most = 0.0; /* largest err_j^2 over levels with enough blocks */
    int most_level = 0;
    for (int j = 0; j < levels; j++) {
        const uint64_t c = n >> j;
        if (c < VL_BLOCK_MIN_BLOCKS) break;
        const double v = level_var(m2[(size_t)j * stride], c);
        if (v > most) { most = v; most_level = j; }
        const double B = ldexp(1.0, j), g = v / v0;
        if (best < 0 && B * B * B > 2.0 * (double)n * g * g) best = j;
    }
    /* a quantity that depends on a slower one (the large spheres'
     * configuration) is not decorrelated before it: its plateau lies no
     * lower than the slower one's level, and not at all while that one has
     * none (docs/errors.md) */
    if (min_level == VL_BLOCK_FLOOR_NONE) best = -1;
    else if (best >= 0 && best < min_level)
        best = (n >> min_level) >= VL_BLOCK_MIN_BLOCKS ? min_level : -1;
    /* a plateau stays: no longer block may show significantly more spread
     * (a slow component the rule's level is too short to see, a drift).
     * Under a plateau (c - 1) err_k^2 / err_j^2 is about chi^2 with c - 1
     * degrees of freedom; a level beyond its VL_BLOCK_RISE_P quantile,
     * down to two blocks, means the run is too short for this estimate. */
    if (best >= 0) {
        const double vb = level_var(m2[(size_t)best * stride], n >> best);
        for (int k = best + 1; k < levels; k++) {
            const uint64_t c = n >> k;
            if (c < 2) break;
            const double dof = (double)(c - 1);
            if (dof * level_var(m2[(size_t)k * stride], c) / vb >
                gsl_cdf_chisq_Qinv(VL_BLOCK_RISE_P, dof)) {
                best = -1;
                break;
            }
        }
    }
    const int j = best >= 0 ? best : most_level;
    const double v = best >= 0 ? level_var(m2[(size_t)j * stride], n >> j) : most;
    if (best < 0 && !(most > 0.0)) { /* fewer than VL_BLOCK_MIN_BLOCKS samples */
        e->err = sqrt(v0);
        e->tau_samples = 0.5;
        e->level = 0;
        e->blocks = n;
        return;
    }
    e->err = sqrt(v);
    /* err^2 = 2 tau_int sigma^2 / n, and err_0^2 = sigma^2 / n */
    e->tau_samples = 0.5 * v / v0;
    e->level = j;
    e->blocks = n >> j;
    e->lower_bound = best < 0;
}
