/* blocking.c -- the error of a time average from its own correlations
 * (Flyvbjerg & Petersen, J. Chem. Phys. 91, 461 (1989)), kept on the fly.
 *
 * Level j holds the means of 2^j consecutive samples ("blocks"). Each level
 * keeps, per quantity, a running mean and sum of squared deviations of its
 * block means (Welford) and the first half of the block being formed above
 * it: 3 doubles per level and quantity, VL_BLOCK_LEVELS levels, whatever
 * the run length. After n samples level j has c_j = floor(n / 2^j) blocks
 * and the standard error of the mean it gives is
 *     err_j = sqrt(m2_j / (c_j (c_j - 1))).
 * For correlated samples err_j grows with j until blocks are longer than the
 * correlation time, then stays (the plateau). Pure numerics on caller memory:
 * no world, no allocation, no GSL (the accumulator is part of the state).
 * plateau.c reads the error at the plateau (vl__block_estimate, the rule in
 * docs/errors.md). */
#include "internal.h"

#include <math.h>

void vl__block_push(const vl_blocks *b, uint64_t n, double *x, const vl_block_cov *cov)
{
    const size_t nq = b->nq;
    double d_old[VL_BLOCK_COV_MAX];
    for (int j = 0; j < b->levels; j++) {
        /* blocks of level j once this one is in */
        const uint64_t c = (n + 1) >> j;
        const double inv_c = 1.0 / (double)c;
        double *mean = b->mean + (size_t)j * nq, *m2 = b->m2 + (size_t)j * nq;
        if (cov)
            for (size_t a = 0; a < cov->m; a++) d_old[a] = x[cov->idx[a]] - mean[cov->idx[a]];
        for (size_t q = 0; q < nq; q++) {
            const double d = x[q] - mean[q];
            mean[q] += d * inv_c;
            m2[q] += d * (x[q] - mean[q]);
        }
        if (cov) {
            /* the two-variable Welford step: C_ab += (x_a - old mean_a)(x_b - new mean_b) */
            double *C = cov->c + (size_t)j * cov->m * (cov->m + 1) / 2;
            size_t e = 0;
            for (size_t a = 0; a < cov->m; a++)
                for (size_t bb = a; bb < cov->m; bb++, e++)
                    C[e] += d_old[a] * (x[cov->idx[bb]] - mean[cov->idx[bb]]);
        }
        /* the first of a pair waits; the second forms a block of level j + 1
         * (the top level keeps its blocks of 2^(levels-1) samples) */
        double *pend = b->pend + (size_t)j * nq;
        if ((c & 1u) || j == b->levels - 1) {
            for (size_t q = 0; q < nq; q++) pend[q] = x[q];
            return;
        }
        for (size_t q = 0; q < nq; q++) x[q] = 0.5 * (pend[q] + x[q]);
    }
}
