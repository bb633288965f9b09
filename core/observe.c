/* observe.c -- observables accumulated while stepping (DESIGN section 5):
 * the workspace layout, the sample's dispatch, the plain averages (T, the
 * velocity distribution, P) and the time series. The pair observables live
 * in observe_pairs.c, the MSD in observe_msd.c, the energy balance in
 * observe_energy.c, the fits' numerics in fit.c.
 *
 * Everything lives in the world block (w->a.obs, laid out from the scene by
 * vl__obs_layout), so a snapshot carries the averages and nothing is allocated
 * after init. The workspace holds no pointers: offsets are recomputed from the
 * scene, so a restored block is valid at any address.
 *
 * Blocked averages: every scalar observable (each G(r) bin, T, P, kurtosis,
 * segregation) is one entry q of a vector. Per sample its value is added to
 * cur[q], and at the end of the sample the vector goes into the blocking
 * analysis (blocking.c), which keeps the mean and, level by level, the
 * spread of means of 2^j samples; the error is read from those at the
 * plateau. The depletion fit's window bins, P and P_small also keep their
 * cross sums, for the fit's error. */
#include "observe.h"

#include <math.h>
#include <string.h>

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
    L->q_gr = L->q_T = L->q_kurt = L->q_P = L->q_seg = -1;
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
    L->gather = m->gr != VL_GR_NONE || m->segregation;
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

void vl_obs_reset(vl_world *w)
{
    obs_layout L;
    vl__obs_layout(&w->scene, &L);
    if (L.bytes == 0) return;
    memset(w->a.obs, 0, L.bytes);
    head(w)->series_stride = 1;
}

void vl__obs_init(vl_world *w) { vl_obs_reset(w); }

uint64_t vl__obs_hash(const vl_world *w, uint64_t h)
{
    size_t bytes = vl__obs_size(&w->scene);
    return bytes ? vl_hash_bytes(h, w->a.obs, bytes) : h;
}

uint64_t vl_obs_samples(const vl_world *w)
{
    return vl__obs_size(&w->scene) ? head(w)->samples : 0;
}

/* ---------------------------------------------------------------- series */

static double *series_col(const vl_world *w, const obs_layout *L, int col)
{
    return PTR(w, L->o_series, double) + (size_t)col * L->series;
}

static bool series_due(vl_world *w, const obs_layout *L)
{
    obs_head *H = head(w);
    if (H->series_len == L->series) { /* full: keep every other row */
        for (int c = 0; c < VL_COL_COUNT; c++) {
            double *s = series_col(w, L, c);
            for (size_t r = 0; 2 * r < L->series; r++) s[r] = s[2 * r];
        }
        H->series_len = (L->series + 1) / 2;
        H->series_stride *= 2;
    }
    bool due = H->series_seen == H->series_len * H->series_stride;
    H->series_seen++;
    return due;
}

/* ---------------------------------------------------------------- sample */

void vl__obs_sample(vl_world *w)
{
    obs_layout L;
    vl__obs_layout(&w->scene, &L);
    if (L.bytes == 0) return;
    obs_head *H = head(w);
    const vl_measure *m = &w->scene.measure;
    const vl_arrays *a = &w->a;
    double *cur = PTR(w, L.o_cur, double);
    double row[VL_COL_COUNT];
    for (int c = 0; c < VL_COL_COUNT; c++) row[c] = NAN;
    row[VL_COL_TIME] = (double)w->step * w->dt;
    const int ns = L.ns;

    obs_grid grid = { 0, 0 };
    const uint32_t *cells[VL_MAX_SPECIES];
    if (L.gather) vl__pairs_gather(w, &L, &grid, cells);
    if (L.q_gr >= 0) vl__gr_sample(w, &L, &grid, cells, cur);

    /* per-species kinetic sums: m (vx^2 + vy^2), m vz^2, counts */
    double kxy[VL_MAX_SPECIES] = { 0 }, kz[VL_MAX_SPECIES] = { 0 }, cnt[VL_MAX_SPECIES] = { 0 };
    double vxy2[VL_MAX_SPECIES] = { 0 }; /* sum vx^2 + vy^2 [m^2/s^2] */
    if (L.q_T >= 0 || L.q_P >= 0 || L.vbins) {
        for (size_t i = 0; i < w->n; i++) {
            int k = a->species[i];
            double v2 = a->vx[i] * a->vx[i] + a->vy[i] * a->vy[i];
            kxy[k] += a->mass[i] * v2;
            kz[k] += a->mass[i] * a->vz[i] * a->vz[i];
            vxy2[k] += v2;
            cnt[k] += 1.0;
        }
    }
    if (L.q_T >= 0)
        for (int k = 0; k < ns; k++) {
            double T = cnt[k] > 0 ? 0.5 * kxy[k] / cnt[k] : NAN;
            double Tz = cnt[k] > 0 ? kz[k] / cnt[k] : NAN;
            cur[L.q_T + 2 * k] += T;
            cur[L.q_T + 2 * k + 1] += Tz;
            if (k < 2) {
                row[VL_COL_T_LARGE + k] = T;
                row[VL_COL_TZ_LARGE + k] = Tz;
            }
        }
    if (L.vbins) {
        double *hist = PTR(w, L.o_vhist, double);
        double c4[VL_MAX_SPECIES] = { 0 }, inv_v0[VL_MAX_SPECIES];
        const double range = m->vdist_range, inv_w = (double)L.vbins / (2.0 * range);
        for (int k = 0; k < ns; k++) {
            double v0 = cnt[k] > 0 ? sqrt(0.5 * vxy2[k] / cnt[k]) : 0.0;
            inv_v0[k] = v0 > 0.0 ? 1.0 / v0 : 0.0;
        }
        for (size_t i = 0; i < w->n; i++) {
            int k = a->species[i];
            if (inv_v0[k] == 0.0) continue;
            double cc[2] = { a->vx[i] * inv_v0[k], a->vy[i] * inv_v0[k] };
            for (int d = 0; d < 2; d++) {
                double c = cc[d];
                c4[k] += c * c * c * c;
                H->vdist_total[k] += 1.0;
                double u = (c + range) * inv_w;
                if (u >= 0.0 && u < (double)L.vbins) hist[(size_t)k * L.vbins + (size_t)u] += 1.0;
                else H->vdist_out[k] += 1.0;
            }
        }
        for (int k = 0; k < ns; k++) {
            cur[L.q_kurt + 2 * k] += cnt[k] > 0 ? c4[k] / (2.0 * cnt[k]) : 0.0;
            cur[L.q_kurt + 2 * k + 1] += cnt[k] > 0 ? 0.5 * vxy2[k] / cnt[k] : 0.0;
        }
    }
    if (L.q_P >= 0) {
        const double inv2v = 1.0 / (2.0 * w->lx * w->ly * w->gap);
        double sum = 0.0;
        for (int k = 0; k < ns; k++) sum += kxy[k];
        for (int i = 0; i < ns; i++)
            for (int j = 0; j < ns; j++) sum += w->virial[i][j];
        double P = sum * inv2v;
        double Ps = ns > 1 ? (kxy[SMALL] + w->virial[SMALL][SMALL]) * inv2v : NAN;
        cur[L.q_P] += P;
        cur[L.q_P + 1] += ns > 1 ? Ps : 0.0;
        row[VL_COL_P] = P;
        row[VL_COL_P_SMALL] = Ps;
    }
    if (L.q_seg >= 0) {
        double f, nb;
        vl__seg_sample(w, &L, &grid, cells, &f, &nb);
        H->seg_fraction = f;
        H->seg_neighbours = nb;
        cur[L.q_seg] += f;
        cur[L.q_seg + 1] += nb;
        row[VL_COL_SEG_FRACTION] = f;
        row[VL_COL_SEG_NEIGHBOURS] = nb;
    }
    if (L.lags) vl__msd_sample(w, &L);
    if (m->energy) vl__energy_sample(w, row);

    if (L.nq) {
        vl_blocks b = vl__obs_blocks(w, &L);
        vl_block_cov cov;
        size_t idx[VL_BLOCK_COV_MAX];
        vl__block_push(&b, H->samples, cur, vl__obs_cov(w, &L, &cov, idx));
        memset(cur, 0, L.nq * sizeof(double));
    }
    H->samples++;
    if (series_due(w, &L)) {
        size_t r = (size_t)H->series_len++;
        for (int c = 0; c < VL_COL_COUNT; c++) series_col(w, &L, c)[r] = row[c];
    }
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

vl_obs_value vl__obs_blocked(const vl_world *w, const obs_layout *L, long q)
{
    const obs_head *H = head(w);
    vl_obs_value v = { NAN, NAN, NAN, NAN, 1 };
    if (q < 0 || H->samples == 0) return v;
    vl_block_est e;
    vl__block_estimate(PTR(w, L->o_bm2, double) + q, L->nq, VL_BLOCK_LEVELS, H->samples, &e);
    return vl__obs_value(w, PTR(w, L->o_bmean, double)[q], &e);
}

vl_code vl_obs_get_temperature(const vl_world *w, int k, vl_obs_temperature *out)
{
    obs_layout L;
    if (!layout_of(w, &L) || L.q_T < 0 || k < 0 || k >= L.ns) return VL_ERR_INPUT;
    out->T_J = vl__obs_blocked(w, &L, L.q_T + 2 * k);
    out->Tz_J = vl__obs_blocked(w, &L, L.q_T + 2 * k + 1);
    return VL_OK;
}

vl_code vl_obs_get_vdist(const vl_world *w, int k, double *c, double *P, double *P_err, double *gauss,
                     size_t n, vl_obs_vdist_info *info)
{
    obs_layout L;
    if (!layout_of(w, &L) || !L.vbins || k < 0 || k >= L.ns) return VL_ERR_INPUT;
    if ((c || P || P_err || gauss) && n < L.vbins) return VL_ERR_INPUT;
    const obs_head *H = head(w);
    const double range = w->scene.measure.vdist_range, width = 2.0 * range / (double)L.vbins;
    const double *hist = PTR(w, L.o_vhist, double) + (size_t)k * L.vbins;
    const double total = H->vdist_total[k];
    for (size_t b = 0; b < L.vbins; b++) {
        double cb = -range + width * ((double)b + 0.5);
        double norm = total > 0.0 ? 1.0 / (total * width) : NAN;
        if (c) c[b] = cb;
        if (P) P[b] = hist[b] * norm;
        if (P_err) P_err[b] = sqrt(hist[b]) * norm;
        if (gauss) gauss[b] = exp(-0.5 * cb * cb) / sqrt(2.0 * M_PI);
    }
    if (info) {
        info->bins = L.vbins;
        info->kurtosis = vl__obs_blocked(w, &L, L.q_kurt + 2 * k);
        info->outside = total > 0.0 ? H->vdist_out[k] / total : NAN;
        info->v0_m_s = sqrt(vl__obs_blocked(w, &L, L.q_kurt + 2 * k + 1).mean);
    }
    return VL_OK;
}

vl_code vl_obs_get_pressure(const vl_world *w, vl_obs_pressure *out)
{
    obs_layout L;
    if (!layout_of(w, &L) || L.q_P < 0) return VL_ERR_INPUT;
    out->P_Pa = vl__obs_blocked(w, &L, L.q_P);
    out->P_small_Pa = vl__obs_blocked(w, &L, L.q_P + 1);
    if (L.ns < 2) {
        const vl_obs_value nan = { NAN, NAN, NAN, NAN, 1 };
        out->P_small_Pa = nan;
    }
    return VL_OK;
}

static const char *col_names[VL_COL_COUNT] = {
    "t_s", "T_large_J", "T_small_J", "Tz_large_J", "Tz_small_J", "P_Pa", "P_small_Pa",
    "seg_fraction", "seg_neighbours", "E_kinetic_J", "E_potential_J", "E_elastic_J",
    "W_plates_J", "dissipated_J", "residual_J"
};

const char *vl_obs_col_name(vl_obs_col c) { return c < VL_COL_COUNT ? col_names[c] : "?"; }

size_t vl_obs_series_len(const vl_world *w)
{
    return vl__obs_size(&w->scene) ? (size_t)head(w)->series_len : 0;
}

size_t vl_obs_get_series(const vl_world *w, vl_obs_col c, double *out, size_t n)
{
    obs_layout L;
    if (!layout_of(w, &L) || c >= VL_COL_COUNT) return 0;
    size_t len = (size_t)head(w)->series_len;
    if (n > len) n = len;
    memcpy(out, series_col(w, &L, (int)c), n * sizeof(double));
    return n;
}
