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
                          double *chi2_dof, double *dc1_dlnG)
{
    if (dc1_dlnG)
        for (size_t k = 0; k < n; k++) dc1_dlnG[k] = 0.0;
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
    if (dc1_dlnG) {
        /* c1 = sum w x ln G / sum w x^2 at the final weights: cov = 1 / sum w x^2 */
        size_t j = 0;
        for (size_t k = 0; k < n && j < m; k++) {
            if (!(r[k] > lo && r[k] < hi)) continue;
            if (!(G[k] > 0.0) || !(G_err[k] > 0.0) || !isfinite(G_err[k])) continue;
            dc1_dlnG[k] = wt[j] * x[j] * cov;
            j++;
        }
    }
    return VL_OK;
}

/* num / den with the relative errors of both added in quadrature
 * (independent); the longer correlation time, either flag. */
vl_obs_value vl__fit_ratio(vl_obs_value num, vl_obs_value den)
{
    vl_obs_value v = { num.mean / den.mean, NAN, fmax(num.tau_s, den.tau_s),
                       fmax(num.tau_samples, den.tau_samples), num.lower_bound || den.lower_bound };
    double rn = num.err / num.mean, rd = den.err / den.mean;
    v.err = fabs(v.mean) * sqrt(rn * rn + rd * rd);
    return v;
}

/* Unweighted straight line y = c0 + c1 x through n points (gsl_fit_linear):
 * the slope and its standard error from the scatter about the line. The
 * points are taken as independent: tau and the flag are the caller's. */
vl_obs_value vl__fit_line(const double *xs, const double *ys, size_t n)
{
    vl_obs_value v = { NAN, NAN, NAN, NAN, 1 };
    double c0, c1, cov00, cov01, cov11, sumsq;
    if (n < 2 || gsl_fit_linear(xs, 1, ys, 1, n, &c0, &c1, &cov00, &cov01, &cov11, &sumsq) != 0)
        return v;
    if (!isfinite(c1)) return v;
    v.mean = c1;
    if (n > 2) v.err = sqrt(cov11);
    return v;
}
