/* observe.c -- observables accumulated while stepping (docs/model.md): the
 * sample's dispatch (with the plain averages' sampling: T, the velocity
 * distribution, P), reset, hash and the time series. The top of the
 * observables: the workspace layout and the blocked averages are in
 * observe_store.c, the plain averages' getters in observe_thermo.c, the
 * pair observables in observe_pairs.c, the MSD in observe_msd.c, the
 * energy balance in observe_energy.c, the fits' numerics in fit.c.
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
    if (L.cfg_own) cur[L.q_cfg] += vl__seg_neighbours(w, &L, &grid, cells);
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
