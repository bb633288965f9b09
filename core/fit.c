/* fit.c -- the numerics of the fits, on plain arrays (no world): the
 * depletion fit through the origin, a straight line with intercept, and the
 * error of a ratio. */
#include "internal.h"

#include <gsl/gsl_fit.h>
#include <math.h>

#define VL_OBS_FIT_REWEIGHT 2 /* refits with weights from the fitted curve */

double vl_obs_overlap_volume(double r, double rl, double rs)
{
    const double R = rl + rs;
    return 4.0 * M_PI / 3.0 * R * R * R * (1.0 - 0.75 * r / R + r * r * r / (16.0 * R * R * R));
}

vl_code vl__depletion_fit(const double *r, const double *G, const double *G_err, size_t n,
                          double rl, double rs, int *points, double *c1, double *c1_err,
                          double *chi2_dof)
{
    double x[VL_OBS_FIT_MAX_POINTS], y[VL_OBS_FIT_MAX_POINTS], wt[VL_OBS_FIT_MAX_POINTS];
    size_t m = 0;
    const double lo = 2.0 * rl, hi = 2.0 * rl + 2.0 * rs;
    for (size_t k = 0; k < n && m < VL_OBS_FIT_MAX_POINTS; k++) {
        if (!(r[k] > lo && r[k] < hi)) continue;
        if (!(G[k] > 0.0) || !(G_err[k] > 0.0) || !isfinite(G_err[k])) continue;
        x[m] = vl_obs_overlap_volume(r[k], rl, rs);
        y[m] = log(G[k]);
        double sy = G_err[k] / G[k]; /* error of ln G */
        wt[m] = 1.0 / (sy * sy);
        m++;
    }
    *points = (int)m;
    *c1 = *c1_err = *chi2_dof = NAN;
    if (m < 2) return VL_ERR_INPUT;
    double cov, sumsq;
    if (gsl_fit_wmul(x, 1, wt, 1, y, 1, m, c1, &cov, &sumsq) != 0) return VL_ERR_NUMERIC;
    /* the error of ln G is err/G of the true G: weights from the measured G
     * favour bins that fluctuated up and bias the slope, so refit with
     * weights from the fitted curve */
    for (int it = 0; it < VL_OBS_FIT_REWEIGHT; it++) {
        size_t j = 0;
        for (size_t k = 0; k < n && j < m; k++) {
            if (!(r[k] > lo && r[k] < hi)) continue;
            if (!(G[k] > 0.0) || !(G_err[k] > 0.0) || !isfinite(G_err[k])) continue;
            double sy = G_err[k] / exp(*c1 * x[j]);
            wt[j++] = 1.0 / (sy * sy);
        }
        if (gsl_fit_wmul(x, 1, wt, 1, y, 1, m, c1, &cov, &sumsq) != 0) return VL_ERR_NUMERIC;
    }
    *c1_err = sqrt(cov);
    *chi2_dof = sumsq / (double)(m - 1);
    return VL_OK;
}

/* num / den with the relative errors of both added in quadrature
 * (independent). */
vl_obs_value vl__fit_ratio(vl_obs_value num, double den, double den_err)
{
    vl_obs_value v = { num.mean / den, NAN };
    double rn = num.err / num.mean, rd = den_err / den;
    v.err = fabs(v.mean) * sqrt(rn * rn + rd * rd);
    return v;
}

/* Unweighted straight line y = c0 + c1 x through n points: slope and its
 * standard error from the scatter (gsl_fit_linear's formulas). */
vl_obs_value vl__fit_line(const double *xs, const double *ys, size_t n)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, nn = 0;
    for (size_t l = 0; l < n; l++) {
        const double x = xs[l], y = ys[l];
        sx += x; sy += y; sxx += x * x; sxy += x * y; syy += y * y; nn += 1.0;
    }
    vl_obs_value v = { NAN, NAN };
    if (nn < 2.0) return v;
    double mx = sx / nn, my = sy / nn;
    double dxx = sxx - nn * mx * mx, dxy = sxy - nn * mx * my, dyy = syy - nn * my * my;
    if (!(dxx > 0.0)) return v;
    v.mean = dxy / dxx;
    if (nn > 2.0) {
        double s2 = fmax(dyy - v.mean * dxy, 0.0) / (nn - 2.0);
        v.err = sqrt(s2 / dxx);
    }
    return v;
}

