/* observe_msd.c -- mean-squared displacement of the large spheres and the
 * tagged ones' drift on multiple-tau lags, and the pulls that fit D and
 * v_term to them. */
#include "observe.h"

#include <math.h>
#include <string.h>

/* --------------------------------------------------------------- the MSD */

void vl__msd_sample(vl_world *w, const obs_layout *L)
{
    obs_head *H = head(w);
    const vl_arrays *a = &w->a;
    const size_t nl = L->nl, level_doubles = VL_MSD_SLOTS * nl * 2;
    double *ring = PTR(w, L->o_ring, double);
    double *lag = PTR(w, L->o_lag, double);
    const size_t tagged = (size_t)w->scene.measure.drag_count;
    const uint64_t t = H->msd_samples++;
    /* the lags of a level, [first, end) in lag indices */
    size_t first = 0;
    const double *sample = NULL; /* this sample's positions, stored in level 0 */
    uint64_t spacing = 1;        /* samples between the positions of level lv */
    for (int lv = 0; lv < L->levels; lv++, spacing *= VL_MSD_FACTOR) {
        const size_t end = lv == 0 ? VL_MSD_SLOTS - 1
                                   : first + VL_MSD_SLOTS - VL_MSD_SLOTS / VL_MSD_FACTOR;
        if (t % spacing) break; /* and so are the levels above */
        double *base = ring + (size_t)lv * level_doubles;
        const size_t now = H->level_count[lv] ? (size_t)((H->level_head[lv] + 1) % VL_MSD_SLOTS) : 0;
        double *cur = base + now * nl * 2;
        if (sample) {
            memcpy(cur, sample, nl * 2 * sizeof(double));
        } else {
            for (size_t i = 0; i < w->n; i++) {
                if (a->species[i] != LARGE) continue;
                size_t k = a->id[i] - w->drag_id_base; /* large spheres have consecutive ids */
                cur[2 * k] = a->x[i] + (double)a->image_x[i] * w->lx;
                cur[2 * k + 1] = a->y[i] + (double)a->image_y[i] * w->ly;
            }
            sample = cur;
        }
        H->level_head[lv] = now;
        if (H->level_count[lv] < VL_MSD_SLOTS) H->level_count[lv]++;
        for (size_t q = first; q < end && q < L->lags; q++) {
            size_t back;
            vl__msd_lag_level(q, &back); /* the lag is `back` positions of this level */
            if (back >= H->level_count[lv]) break;
            const double *old = base + ((now + VL_MSD_SLOTS - back) % VL_MSD_SLOTS) * nl * 2;
            double *f = lag + q * LAG_FIELDS;
            for (size_t k = 0; k < nl; k++) {
                double dx = cur[2 * k] - old[2 * k], dy = cur[2 * k + 1] - old[2 * k + 1];
                if (k < tagged) {
                    f[LAG_CNT_T] += 1.0;
                    f[LAG_SX_T] += dx;
                    f[LAG_SXX_T] += dx * dx;
                    f[LAG_SYY_T] += dy * dy;
                } else {
                    f[LAG_CNT] += 1.0;
                    f[LAG_SXX_U] += dx * dx + dy * dy;
                }
            }
        }
        first = end;
    }
    if (L->drift && t >= 1) {
        /* the tagged spheres' mean x velocity since the last sample, blocked on
         * its own (sample t - 1 of its series): its average is v_term */
        const double *now = ring + H->level_head[0] * nl * 2;
        const double *prev = ring + ((H->level_head[0] + VL_MSD_SLOTS - 1) % VL_MSD_SLOTS) * nl * 2;
        const double dt_s = (double)w->scene.measure.sample_every * w->dt;
        double sum = 0.0;
        for (size_t k = 0; k < tagged; k++) sum += now[2 * k] - prev[2 * k];
        double u = sum / ((double)tagged * dt_s);
        vl_blocks b = { 1, VL_BLOCK_LEVELS, PTR(w, L->o_dmean, double), PTR(w, L->o_dm2, double),
                        PTR(w, L->o_dpend, double) };
        vl__block_push(&b, t - 1, &u, NULL);
    }
}

/* ------------------------------------------------------------------ pulls */

size_t vl_obs_msd_len(const vl_world *w)
{
    obs_layout L;
    if (!layout_of(w, &L) || !L.lags) return 0;
    const obs_head *H = head(w);
    if (H->msd_samples == 0) return 0;
    size_t n = 0; /* lag tau has data from sample tau on */
    while (n < L.lags && vl__msd_lag_samples(n) <= H->msd_samples - 1) n++;
    return n;
}

vl_code vl_obs_get_msd(const vl_world *w, double *tau, double *msd, double *drift, size_t n)
{
    obs_layout L;
    if (!layout_of(w, &L) || !L.lags) return VL_ERR_INPUT;
    size_t len = vl_obs_msd_len(w);
    if (n < len) return VL_ERR_INPUT;
    const double *lag = PTR(w, L.o_lag, double);
    const double dt_s = (double)w->scene.measure.sample_every * w->dt;
    for (size_t l = 0; l < len; l++) {
        const double *f = lag + l * LAG_FIELDS;
        double ct = f[LAG_CNT_T], cu = f[LAG_CNT];
        double mx = ct > 0.0 ? f[LAG_SX_T] / ct : 0.0;
        double sq = f[LAG_SXX_U] + (ct > 0.0 ? f[LAG_SXX_T] - ct * mx * mx + f[LAG_SYY_T] : 0.0);
        if (tau) tau[l] = dt_s * (double)vl__msd_lag_samples(l);
        if (msd) msd[l] = ct + cu > 0.0 ? 0.5 * sq / (ct + cu) : NAN;
        if (drift) drift[l] = mx;
    }
    return VL_OK;
}

/* Unweighted straight line y = c0 + c1 x over lags [l0, l1): slope and its
 * standard error from the scatter (gsl_fit_linear's formulas, no arrays). */
/* The points of lags [l0, l1) for a line y = c0 + c1 x: x the lag [s], y
 * the msd (which 0) or the tagged spheres' drift (which 1); lags without
 * data are left out. Returns the count. */
static size_t line_points(const double *lag, size_t l0, size_t l1, double dt_s, int which,
                          double *xs, double *ys)
{
    size_t m = 0;
    for (size_t l = l0; l < l1; l++) {
        const double *f = lag + l * LAG_FIELDS;
        double ct = f[LAG_CNT_T], cu = f[LAG_CNT], y;
        if (which == 0) {
            double mx = ct > 0.0 ? f[LAG_SX_T] / ct : 0.0;
            double sq = f[LAG_SXX_U] + (ct > 0.0 ? f[LAG_SXX_T] - ct * mx * mx + f[LAG_SYY_T] : 0.0);
            if (ct + cu <= 0.0) continue;
            y = 0.5 * sq / (ct + cu);
        } else {
            if (ct <= 0.0) continue;
            y = f[LAG_SX_T] / ct;
        }
        xs[m] = dt_s * (double)vl__msd_lag_samples(l);
        ys[m] = y;
        m++;
    }
    return m;
}

/* Slope of the line through lags [l0, l1) with its standard error. */
static vl_obs_value slope_of(const double *lag, size_t l0, size_t l1, double dt_s, int which)
{
    double xs[VL_MSD_MAX_LAGS], ys[VL_MSD_MAX_LAGS];
    size_t m = line_points(lag, l0, l1 < VL_MSD_MAX_LAGS ? l1 : VL_MSD_MAX_LAGS, dt_s, which, xs, ys);
    return vl__fit_line(xs, ys, m);
}

vl_code vl_obs_get_diffusion(const vl_world *w, vl_obs_diffusion *out)
{
    obs_layout L;
    if (!layout_of(w, &L) || !L.lags) return VL_ERR_INPUT;
    const double *lag = PTR(w, L.o_lag, double);
    const double dt_s = (double)w->scene.measure.sample_every * w->dt;
    size_t len = vl_obs_msd_len(w), l0 = 0;
    const double after = w->scene.measure.fit_after_s;
    /* from fit_after_s, or over the longer half of the lags reached */
    const double from_s = after > 0.0 ? after : len ? 0.5 * dt_s * (double)vl__msd_lag_samples(len - 1) : 0.0;
    while (l0 < len && dt_s * (double)vl__msd_lag_samples(l0) < from_s) l0++;
    memset(out, 0, sizeof *out);
    out->fit_from_s = l0 < len ? dt_s * (double)vl__msd_lag_samples(l0) : NAN;
    out->fit_to_s = len ? dt_s * (double)vl__msd_lag_samples(len - 1) : NAN;
    vl_obs_value s = slope_of(lag, l0, len, dt_s, 0);
    const vl_obs_value nan = { NAN, NAN, NAN, NAN, 1 };
    out->D_m2_s = nan;
    out->D_m2_s.mean = 0.5 * s.mean;
    out->D_m2_s.err = 0.5 * s.err; /* the lags share origins: a lower bound */
    out->F_N = w->param[VL_PARAM_DRAG_FORCE];
    out->v_term_m_s = out->k_drag_kg_s = out->T_FD_J = nan;
    const obs_head *H = head(w);
    if (L.drift && H->msd_samples >= 2) {
        vl_block_est e;
        vl__block_estimate_floor(PTR(w, L.o_dm2, double), 1, VL_BLOCK_LEVELS, H->msd_samples - 1,
                                 vl__obs_floor(w, &L), &e);
        const vl_obs_value v = vl__obs_value(w, PTR(w, L.o_dmean, double)[0], &e);
        out->v_term_m_s = v;
        out->k_drag_kg_s = v;
        out->k_drag_kg_s.mean = out->F_N / v.mean;
        out->k_drag_kg_s.err = fabs(out->k_drag_kg_s.mean * v.err / v.mean);
        /* T_FD = D F / v_term */
        vl_obs_value mob = v; /* v_term / F [m/(N s)] */
        mob.mean = v.mean / out->F_N;
        mob.err = v.err / fabs(out->F_N);
        out->T_FD_J = vl__fit_ratio(out->D_m2_s, mob);
    }
    return VL_OK;
}
