/* observe_store.c -- the observables' workspace in the world block: its
 * layout from the scene (vl__obs_layout, offsets only, no pointers, so a
 * restored block is valid at any address) and the blocked averages read
 * from it (vl__obs_blocked: the mean, its error at the blocking plateau, tau
 * and the lower-bound flag), and the MSD's lag scheme the layout sizes. The bottom of the observables: every other
 * observe file calls into it, it calls none of them. */
#include "observe.h"

#include <math.h>
#include <string.h>

/* MSD lags, on levels (multiple-tau): level 0 holds the last VL_MSD_SLOTS
 * samples and gives lags 1 .. S-1; level l >= 1 holds every F^l-th sample
 * and gives lags k F^l for k = S/F .. S-1, which continue level l-1's without
 * overlap. Lags run up to max_lag samples: logarithmically spaced, with a
 * fixed number of positions per level instead of one per lag. */
size_t vl__msd_lag_level(size_t idx, size_t *k)
{
    const size_t first = VL_MSD_SLOTS - 1, per = VL_MSD_SLOTS - VL_MSD_SLOTS / VL_MSD_FACTOR;
    if (idx < first) { *k = idx + 1; return 0; }
    idx -= first;
    *k = VL_MSD_SLOTS / VL_MSD_FACTOR + idx % per;
    return 1 + idx / per;
}

static uint64_t level_spacing(size_t level)
{
    uint64_t s = 1;
    for (size_t l = 0; l < level; l++) s *= VL_MSD_FACTOR;
    return s;
}

/* Lag idx (0-based, ascending) in samples. */
uint64_t vl__msd_lag_samples(size_t idx)
{
    size_t k;
    size_t l = vl__msd_lag_level(idx, &k);
    return (uint64_t)k * level_spacing(l);
}

void vl__msd_lags(int max_lag, size_t *lags, int *levels)
{
    size_t n = 0;
    while (vl__msd_lag_samples(n) <= (uint64_t)max_lag) n++;
    size_t k;
    *lags = n;
    *levels = n ? (int)vl__msd_lag_level(n - 1, &k) + 1 : 0;
}

#define ALIGN 64u

static size_t up(size_t v) { return (v + (ALIGN - 1)) & ~(size_t)(ALIGN - 1); }

static bool any_on(const vl_measure *m)
{
    return m->gr != VL_GR_NONE || m->temperatures || m->vdist || m->pressure || m->depletion_fit ||
           m->msd || m->segregation || m->energy || m->drag_count > 0;
}

void vl__obs_layout(const vl_scene *s, obs_layout *L)
{
    memset(L, 0, sizeof *L);
    L->q_gr = L->q_T = L->q_kurt = L->q_P = L->q_seg = L->q_cfg = -1;
    const vl_measure *m = &s->measure;
    if (!any_on(m)) return;
    L->ns = s->n_species;
    for (int k = 0; k < s->n_species; k++) L->n += (size_t)vl_scene_count(s, k);
    L->nl = (size_t)vl_scene_count(s, LARGE);
    size_t q = 0;
    if (m->gr != VL_GR_NONE) {
        L->gr_bins = (size_t)floor(m->gr_rmax_m / m->gr_bin_m + 1e-9);
        if (L->gr_bins < 1) L->gr_bins = 1;
        for (int a = 0; a < s->n_species; a++)
            for (int b = a; b < s->n_species; b++) {
                bool on = m->gr == VL_GR_ALL || (a == 0 && b == 0) ||
                          (m->gr == VL_GR_LL_LS && a == 0 && b == 1);
                if (!on) continue;
                L->pair_a[L->gr_pairs] = a;
                L->pair_b[L->gr_pairs] = b;
                L->gr_pairs++;
            }
        L->q_gr = (long)q;
        q += (size_t)L->gr_pairs * L->gr_bins;
    }
    if (m->temperatures) { L->q_T = (long)q; q += 2 * (size_t)s->n_species; }
    if (m->vdist) {
        L->q_kurt = (long)q; /* per species: <c^4>, v0^2 [m^2/s^2] */
        q += 2 * (size_t)s->n_species;
        L->vbins = (size_t)m->vdist_bins;
    }
    if (m->pressure) { L->q_P = (long)q; q += 2; }
    if (m->segregation) { L->q_seg = (long)q; q += 2; }
    if (L->nl >= 2 && q > 0) {
        if (L->q_seg >= 0) L->q_cfg = L->q_seg + 1;
        else { L->q_cfg = (long)q; q += 1; L->cfg_own = true; }
    }
    L->nq = q;
    if (m->depletion_fit && L->q_gr >= 0 && L->q_P >= 0 && s->n_species > 1) {
        /* the bins vl_obs_get_depletion hands the fit: centres in [2 r_L, 2 r_L + 2 r_s) */
        const double rl = s->species[LARGE].radius_m, rs = s->species[SMALL].radius_m;
        const double bin = m->gr_bin_m;
        L->win_k0 = (size_t)floor(2.0 * rl / bin);
        for (size_t k = L->win_k0; k < L->gr_bins && L->win_n < VL_OBS_FIT_MAX_POINTS; k++) {
            if (bin * ((double)k + 0.5) >= 2.0 * rl + 2.0 * rs) break;
            L->win_n++;
        }
        if (L->win_n + 2 <= VL_BLOCK_COV_MAX) L->cov_m = L->win_n + 2;
    }
    L->drift = m->drag_count > 0;
    L->gather = m->gr != VL_GR_NONE || m->segregation || L->cfg_own;
    if (m->msd || m->drag_count > 0) vl__msd_lags(m->msd_points, &L->lags, &L->levels);
    L->series = (size_t)m->series_points;
    size_t off = up(sizeof(obs_head));
    const size_t lq = (size_t)VL_BLOCK_LEVELS * q, ld = L->drift ? VL_BLOCK_LEVELS : 0;
    L->o_cur = off; off = up(off + q * sizeof(double));
    L->o_bmean = off; off = up(off + lq * sizeof(double));
    L->o_bm2 = off; off = up(off + lq * sizeof(double));
    L->o_bpend = off; off = up(off + lq * sizeof(double));
    L->o_cov = off;
    off = up(off + (size_t)VL_BLOCK_LEVELS * L->cov_m * (L->cov_m + 1) / 2 * sizeof(double));
    L->o_dmean = off; off = up(off + ld * sizeof(double));
    L->o_dm2 = off; off = up(off + ld * sizeof(double));
    L->o_dpend = off; off = up(off + ld * sizeof(double));
    L->o_vhist = off; off = up(off + (size_t)s->n_species * L->vbins * sizeof(double));
    /* the projected positions a sample gathers live in the engine's scratch
     * (free between steps): 2 n doubles of its 6 n */
    L->o_gstart = off; off = up(off + (VL_MAX_SPECIES + 1) * sizeof(size_t));
    L->o_parent = off; off = up(off + (m->segregation ? 2 * L->nl : 0) * sizeof(uint32_t));
    /* per level, VL_MSD_SLOTS positions (x, y) of every large sphere */
    size_t ring = L->lags ? (size_t)L->levels * VL_MSD_SLOTS * L->nl * 2 : 0;
    L->o_ring = off; off = up(off + ring * sizeof(double));
    L->o_lag = off; off = up(off + L->lags * LAG_FIELDS * sizeof(double));
    L->o_series = off; off = up(off + L->series * VL_COL_COUNT * sizeof(double));
    L->bytes = off;
}

size_t vl__obs_size(const vl_scene *s)
{
    if (!any_on(&s->measure)) return 0;
    obs_layout L;
    vl__obs_layout(s, &L);
    return L.bytes;
}

/* ------------------------------------------------------------------ pulls */

vl_blocks vl__obs_blocks(const vl_world *w, const obs_layout *L)
{
    vl_blocks b = { L->nq, VL_BLOCK_LEVELS, PTR(w, L->o_bmean, double), PTR(w, L->o_bm2, double),
                    PTR(w, L->o_bpend, double) };
    return b;
}

const vl_block_cov *vl__obs_cov(const vl_world *w, const obs_layout *L, vl_block_cov *cov,
                                size_t idx[VL_BLOCK_COV_MAX])
{
    if (!L->cov_m) return NULL;
    for (size_t a = 0; a < L->win_n; a++) idx[a] = (size_t)L->q_gr + L->win_k0 + a; /* LL */
    idx[L->win_n] = (size_t)L->q_P;
    idx[L->win_n + 1] = (size_t)L->q_P + 1;
    cov->m = L->cov_m;
    cov->idx = idx;
    cov->c = PTR(w, L->o_cov, double);
    return cov;
}

vl_obs_value vl__obs_value(const vl_world *w, double mean, const vl_block_est *e)
{
    const double dt_s = (double)w->scene.measure.sample_every * w->dt;
    vl_obs_value v = { mean, e->err, e->tau_samples * dt_s, e->tau_samples, e->lower_bound };
    return v;
}

int vl__obs_floor(const vl_world *w, const obs_layout *L)
{
    const obs_head *H = head(w);
    if (L->q_cfg < 0 || H->samples < 2) return 0;
    vl_block_est e;
    vl__block_estimate(PTR(w, L->o_bm2, double) + L->q_cfg, L->nq, VL_BLOCK_LEVELS, H->samples,
                       &e);
    return e.lower_bound ? VL_BLOCK_FLOOR_NONE : e.level;
}

vl_obs_value vl__obs_blocked_floor(const vl_world *w, const obs_layout *L, long q, int min_level)
{
    const obs_head *H = head(w);
    vl_obs_value v = { NAN, NAN, NAN, NAN, 1 };
    if (q < 0 || H->samples == 0) return v;
    vl_block_est e;
    /* the configuration itself has no floor but its own plateau */
    vl__block_estimate_floor(PTR(w, L->o_bm2, double) + q, L->nq, VL_BLOCK_LEVELS, H->samples,
                             q == L->q_cfg ? 0 : min_level, &e);
    return vl__obs_value(w, PTR(w, L->o_bmean, double)[q], &e);
}

vl_obs_value vl__obs_blocked(const vl_world *w, const obs_layout *L, long q)
{
    return vl__obs_blocked_floor(w, L, q, vl__obs_floor(w, L));
}
