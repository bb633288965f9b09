/* observe_pairs.c -- the pair observables of a sample: projected centres
 * gathered into a grid, the pair search, G(r), the large spheres' clusters,
 * and the pulls that read them (G(r), the depletion fit, segregation). */
#include "observe.h"

#include <math.h>
#include <string.h>

/* ------------------------------------------------------------------ G(r) */

/* Pairs within a cutoff of projected points, in the box (minimum image): a
 * set a against a set b, or (same) a set with itself, each pair once. With
 * a grid (cells at least the cutoff wide, three or more a side, points
 * sorted by cell within their species) only neighbouring cells are
 * compared; without, every pair. Either way a pair's dx, dy and r^2 have the
 * same bits (the minimum image of xj - xi is minus that of xi - xj), so
 * counts and clusters do not depend on the path. */
typedef struct obs_points {
    const double *x, *y;
    size_t n;
    const uint32_t *cell_start; /* [ncx ncy + 1] into x, y, or NULL: no grid */
} obs_points;

typedef void (*pair_visit)(void *ctx, size_t i, size_t j, double r2);

static inline double min_image(double d, double l, double h)
{
    if (d > h) return d - l;
    if (d < -h) return d + l;
    return d;
}

/* Points [ib, ie) of a against [jb, je) of b. */
static void visit_range(const obs_points *a, size_t ib, size_t ie, const obs_points *b, size_t jb,
                        size_t je, bool same_cell, double lx, double ly, double rc2, pair_visit fn,
                        void *ctx)
{
    const double hx = 0.5 * lx, hy = 0.5 * ly;
    for (size_t i = ib; i < ie; i++) {
        const double xi = a->x[i], yi = a->y[i];
        for (size_t j = same_cell ? i + 1 : jb; j < je; j++) {
            const double dx = min_image(b->x[j] - xi, lx, hx), dy = min_image(b->y[j] - yi, ly, hy);
            const double r2 = dx * dx + dy * dy;
            if (r2 < rc2) fn(ctx, i, j, r2);
        }
    }
}

static void visit_pairs(const obs_points *a, const obs_points *b, bool same, const obs_grid *g,
                        double lx, double ly, double rc2, pair_visit fn, void *ctx)
{
    if (!a->cell_start || !b->cell_start) {
        visit_range(a, 0, a->n, b, 0, b->n, same, lx, ly, rc2, fn, ctx);
        return;
    }
    /* the cell itself, then half the stencil (a set with itself: these 5),
       then the other half (two sets: all 9) */
    static const int stencil[9][2] = { { 0, 0 },  { 1, 0 },  { -1, 1 }, { 0, 1 }, { 1, 1 },
                                       { -1, 0 }, { 1, -1 }, { 0, -1 }, { -1, -1 } };
    const int cells = same ? 5 : 9;
    for (int cy = 0; cy < g->ncy; cy++)
        for (int cx = 0; cx < g->ncx; cx++) {
            const int c = cy * g->ncx + cx;
            const size_t ib = a->cell_start[c], ie = a->cell_start[c + 1];
            if (ib == ie) continue;
            for (int k = 0; k < cells; k++) {
                const int nx = (cx + stencil[k][0] + g->ncx) % g->ncx,
                          ny = (cy + stencil[k][1] + g->ncy) % g->ncy;
                const int d = ny * g->ncx + nx;
                visit_range(a, ib, ie, b, b->cell_start[d], b->cell_start[d + 1],
                            same && k == 0, lx, ly, rc2, fn, ctx);
            }
        }
}

double vl__gr_norm(size_t na, size_t nb, bool same, double lx, double ly, double bin, size_t k)
{
    double pairs = same ? 0.5 * (double)na * ((double)na - 1.0) : (double)na * (double)nb;
    double r0 = bin * (double)k, r1 = bin * (double)(k + 1);
    double ring = M_PI * (r1 * r1 - r0 * r0); /* [m^2] */
    return pairs * ring / (lx * ly);           /* expected count for an ideal gas */
}

/* The grid's cells are this much wider than the cutoff: a centre within
 * rounding of a cell edge may be put in the cell beside it */
#define GRID_WIDTH_SLACK 1e-9

static double seg_cutoff(const vl_world *w);

/* The cutoff the sample's pair searches need [m]. */
static double pair_cutoff(const vl_world *w, const obs_layout *L)
{
    const vl_measure *m = &w->scene.measure;
    double rc = 0.0;
    if (L->q_gr >= 0) rc = m->gr_bin_m * (double)L->gr_bins;
    if ((L->q_seg >= 0 || L->cfg_own) && seg_cutoff(w) > rc) rc = seg_cutoff(w);
    return rc;
}

/* Projected centres wrapped into the box, grouped by species (start[k]..start[k+1]),
 * into the engine's scratch (gx: n doubles, gy: n more), and, where the box
 * holds three or more cells of the cutoff a side, sorted by cell within each
 * species: *g gets the grid and cells[k] species k's cell offsets (scratch
 * beyond gx, gy: 2 n doubles of staging, n cell numbers, the offsets in the
 * rest), else cells[k] = NULL. The tests' shortcuts_off takes no grid. */
void vl__pairs_gather(vl_world *w, const obs_layout *L, obs_grid *g,
                      const uint32_t *cells[VL_MAX_SPECIES])
{
    const vl_arrays *a = &w->a;
    const size_t n = L->n;
    double *gx = w->a.scratch, *gy = w->a.scratch + n;
    size_t *start = PTR(w, L->o_gstart, size_t);
    size_t fill[VL_MAX_SPECIES + 1];
    memset(start, 0, (VL_MAX_SPECIES + 1) * sizeof(size_t));
    for (size_t i = 0; i < w->n; i++) start[a->species[i] + 1]++;
    for (int k = 0; k < L->ns; k++) start[k + 1] += start[k];
    for (int k = 0; k < VL_MAX_SPECIES; k++) cells[k] = NULL;

    const double rc = pair_cutoff(w, L) * (1.0 + GRID_WIDTH_SLACK);
    long ncx = rc > 0.0 ? (long)floor(w->lx / rc) : 0, ncy = rc > 0.0 ? (long)floor(w->ly / rc) : 0;
    /* the offsets of every species fit in the scratch left: ns (cells + 1) <= 3 n */
    const double most = 3.0 * (double)n / (double)L->ns - 1.0;
    if ((double)ncx * (double)ncy > most) {
        const double f = sqrt(most / ((double)ncx * (double)ncy));
        ncx = (long)floor((double)ncx * f);
        ncy = (long)floor((double)ncy * f);
    }
    const bool grid = !w->shortcuts_off && ncx >= 3 && ncy >= 3;
    /* without a grid the centres go straight to gx, gy */
    double *sx = grid ? w->a.scratch + 2 * n : gx, *sy = grid ? w->a.scratch + 3 * n : gy;
    for (int k = 0; k <= L->ns; k++) fill[k] = start[k];
    /* storage order within a species: pair counts and clusters are integers,
     * so the results do not depend on it */
    for (size_t i = 0; i < w->n; i++) {
        size_t d = fill[a->species[i]]++;
        double x = a->x[i] - w->lx * floor(a->x[i] / w->lx);
        double y = a->y[i] - w->ly * floor(a->y[i] / w->ly);
        if (x >= w->lx) x -= w->lx;
        if (y >= w->ly) y -= w->ly;
        sx[d] = x;
        sy[d] = y;
    }
    if (!grid) return;
    g->ncx = (int)ncx;
    g->ncy = (int)ncy;
    const size_t nc = (size_t)(ncx * ncy);
    uint32_t *cell_of = (uint32_t *)(void *)(w->a.scratch + 4 * n);
    uint32_t *offsets = cell_of + n;
    const double inv_wx = (double)ncx / w->lx, inv_wy = (double)ncy / w->ly;
    for (size_t i = 0; i < n; i++) {
        long cx = (long)(sx[i] * inv_wx), cy = (long)(sy[i] * inv_wy);
        if (cx >= ncx) cx = ncx - 1;
        if (cy >= ncy) cy = ncy - 1;
        cell_of[i] = (uint32_t)(cy * ncx + cx);
    }
    /* counting sort by cell, species by species */
    for (int k = 0; k < L->ns; k++) {
        uint32_t *cs = offsets + (size_t)k * (nc + 1);
        memset(cs, 0, (nc + 1) * sizeof(uint32_t));
        for (size_t i = start[k]; i < start[k + 1]; i++) cs[cell_of[i] + 1]++;
        for (size_t c = 0; c < nc; c++) cs[c + 1] += cs[c];
        for (size_t i = start[k]; i < start[k + 1]; i++) {
            size_t d = start[k] + cs[cell_of[i]]++;
            gx[d] = sx[i];
            gy[d] = sy[i];
        }
        /* the increments left each offset at the next cell's: shift back */
        memmove(cs + 1, cs, nc * sizeof(uint32_t));
        cs[0] = 0;
        cells[k] = cs;
    }
}

/* The points of species k as gathered. */
static obs_points points_of(const vl_world *w, const obs_layout *L, const uint32_t *cells[], int k)
{
    const size_t *start = PTR(w, L->o_gstart, size_t);
    obs_points p = { w->a.scratch + start[k], w->a.scratch + L->n + start[k],
                     start[k + 1] - start[k], cells[k] };
    return p;
}

typedef struct gr_visit {
    double *hist;
    double inv_bin;
    size_t nbins;
} gr_visit;

static void gr_add(void *ctx, size_t i, size_t j, double r2)
{
    (void)i, (void)j;
    gr_visit *v = ctx;
    size_t k = (size_t)(sqrt(r2) * v->inv_bin);
    if (k < v->nbins) v->hist[k] += 1.0;
}

void vl__gr_sample(vl_world *w, const obs_layout *L, const obs_grid *g, const uint32_t *cells[],
                   double *cur)
{
    const vl_measure *m = &w->scene.measure;
    const double rmax = m->gr_bin_m * (double)L->gr_bins;
    for (int p = 0; p < L->gr_pairs; p++) {
        int a = L->pair_a[p], b = L->pair_b[p];
        obs_points pa = points_of(w, L, cells, a), pb = points_of(w, L, cells, b);
        gr_visit v = { cur + L->q_gr + (long)((size_t)p * L->gr_bins), 1.0 / m->gr_bin_m,
                       L->gr_bins };
        visit_pairs(&pa, &pb, a == b, g, w->lx, w->ly, rmax * rmax, gr_add, &v);
    }
}

/* ------------------------------------------------------------ segregation */

static uint32_t root(uint32_t *parent, uint32_t i)
{
    while (parent[i] != i) {
        parent[i] = parent[parent[i]]; /* path halving */
        i = parent[i];
    }
    return i;
}

static double seg_cutoff(const vl_world *w)
{
    double rs = w->n_species > 1 ? w->species_radius[SMALL] : 0.0;
    return 2.0 * w->species_radius[LARGE] + 2.0 * rs;
}

typedef struct seg_visit {
    uint32_t *parent;
    uint64_t links;
} seg_visit;

static void seg_link(void *ctx, size_t i, size_t j, double r2)
{
    (void)r2;
    seg_visit *v = ctx;
    v->links++;
    uint32_t ri = root(v->parent, (uint32_t)i), rj = root(v->parent, (uint32_t)j);
    if (ri != rj) v->parent[ri < rj ? rj : ri] = ri < rj ? ri : rj;
}

void vl__seg_sample(vl_world *w, const obs_layout *L, const obs_grid *g, const uint32_t *cells[],
                    double *fraction, double *neighbours)
{
    uint32_t *parent = PTR(w, L->o_parent, uint32_t);
    const obs_points large = points_of(w, L, cells, LARGE);
    const size_t nl = large.n;
    const double rc = seg_cutoff(w);
    for (size_t i = 0; i < nl; i++) parent[i] = (uint32_t)i;
    seg_visit v = { parent, 0 };
    visit_pairs(&large, &large, true, g, w->lx, w->ly, rc * rc, seg_link, &v);
    const uint64_t links = v.links;
    uint32_t *size = parent + nl; /* members per root */
    memset(size, 0, nl * sizeof(uint32_t));
    size_t best = 0;
    for (size_t i = 0; i < nl; i++) {
        uint32_t r = root(parent, (uint32_t)i);
        if (++size[r] > best) best = size[r];
    }
    *fraction = nl ? (double)best / (double)nl : NAN;
    *neighbours = nl ? 2.0 * (double)links / (double)nl : NAN;
    /* the forest depends on the order the links came in (the clusters do
       not): cleared, the workspace hashes the same on every path */
    memset(parent, 0, 2 * nl * sizeof(uint32_t));
}

static void seg_count(void *ctx, size_t i, size_t j, double r2)
{
    (void)i, (void)j, (void)r2;
    ++*(uint64_t *)ctx;
}

double vl__seg_neighbours(vl_world *w, const obs_layout *L, const obs_grid *g,
                          const uint32_t *cells[])
{
    const obs_points large = points_of(w, L, cells, LARGE);
    const double rc = seg_cutoff(w);
    uint64_t links = 0;
    visit_pairs(&large, &large, true, g, w->lx, w->ly, rc * rc, seg_count, &links);
    return large.n ? 2.0 * (double)links / (double)large.n : NAN;
}

/* ------------------------------------------------------------------ pulls */

size_t vl_obs_gr_bins(const vl_world *w)
{
    obs_layout L;
    return layout_of(w, &L) ? L.gr_bins : 0;
}

static int gr_pair_index(const obs_layout *L, int a, int b)
{
    if (a > b) { int t = a; a = b; b = t; }
    for (int p = 0; p < L->gr_pairs; p++)
        if (L->pair_a[p] == a && L->pair_b[p] == b) return p;
    return -1;
}

vl_code vl_obs_get_gr(const vl_world *w, int a, int b, double *r, double *G, double *G_err, size_t n)
{
    obs_layout L;
    if (!layout_of(w, &L) || L.q_gr < 0) return VL_ERR_INPUT;
    int p = gr_pair_index(&L, a, b);
    if (p < 0 || n < L.gr_bins) return VL_ERR_INPUT;
    const double bin = w->scene.measure.gr_bin_m;
    size_t na = (size_t)vl_scene_count(&w->scene, a < b ? a : b);
    size_t nb = (size_t)vl_scene_count(&w->scene, a < b ? b : a);
    const int floor_level = vl__obs_floor(w, &L);
    for (size_t k = 0; k < L.gr_bins; k++) {
        double norm = vl__gr_norm(na, nb, a == b, w->lx, w->ly, bin, k);
        vl_obs_value v =
            vl__obs_blocked_floor(w, &L, L.q_gr + (long)((size_t)p * L.gr_bins + k), floor_level);
        if (r) r[k] = bin * ((double)k + 0.5);
        if (G) G[k] = norm > 0.0 ? v.mean / norm : NAN;
        if (G_err) G_err[k] = norm > 0.0 ? v.err / norm : NAN;
    }
    return VL_OK;
}

vl_code vl_obs_get_gr_bin(const vl_world *w, int a, int b, size_t k, vl_obs_value *G)
{
    obs_layout L;
    if (!layout_of(w, &L) || L.q_gr < 0) return VL_ERR_INPUT;
    int p = gr_pair_index(&L, a, b);
    if (p < 0 || k >= L.gr_bins) return VL_ERR_INPUT;
    size_t na = (size_t)vl_scene_count(&w->scene, a < b ? a : b);
    size_t nb = (size_t)vl_scene_count(&w->scene, a < b ? b : a);
    double norm = vl__gr_norm(na, nb, a == b, w->lx, w->ly, w->scene.measure.gr_bin_m, k);
    *G = vl__obs_blocked(w, &L, L.q_gr + (long)((size_t)p * L.gr_bins + k));
    G->mean = norm > 0.0 ? G->mean / norm : NAN;
    G->err = norm > 0.0 ? G->err / norm : NAN;
    return VL_OK;
}

/* The error of a linear function sum_a coef[a] mean_a of the window's
 * quantities (vl__obs_cov's order: the bins, P, P_small), from their cross
 * sums level by level. */
static vl_obs_value linear_error(const vl_world *w, const obs_layout *L, const double *coef,
                                 double mean, int floor_level)
{
    const double *C = PTR(w, L->o_cov, double);
    const size_t m = L->cov_m, per = m * (m + 1) / 2;
    double m2[VL_BLOCK_LEVELS];
    for (int j = 0; j < VL_BLOCK_LEVELS; j++) {
        const double *Cj = C + (size_t)j * per;
        double sum = 0.0;
        size_t e = 0;
        for (size_t a = 0; a < m; a++)
            for (size_t b = a; b < m; b++, e++)
                sum += (a == b ? 1.0 : 2.0) * coef[a] * coef[b] * Cj[e];
        m2[j] = sum;
    }
    vl_block_est est;
    vl__block_estimate_floor(m2, 1, VL_BLOCK_LEVELS, head(w)->samples, floor_level, &est);
    return vl__obs_value(w, mean, &est);
}

vl_code vl_obs_get_depletion(const vl_world *w, vl_obs_fit *out)
{
    obs_layout L;
    if (!layout_of(w, &L) || !w->scene.measure.depletion_fit || L.q_gr < 0 || L.q_P < 0)
        return VL_ERR_INPUT;
    double r[VL_OBS_FIT_MAX_POINTS], G[VL_OBS_FIT_MAX_POINTS], E[VL_OBS_FIT_MAX_POINTS];
    double h[VL_OBS_FIT_MAX_POINTS], dc1[VL_OBS_FIT_MAX_POINTS];
    const double rl = w->species_radius[LARGE], rs = w->species_radius[SMALL];
    const double bin = w->scene.measure.gr_bin_m;
    size_t na = (size_t)vl_scene_count(&w->scene, LARGE);
    /* only the window's bins: copy them out of the blocked vector */
    const size_t m = L.win_n;
    const int floor_level = vl__obs_floor(w, &L);
    for (size_t a = 0; a < m; a++) {
        const size_t k = L.win_k0 + a;
        double norm = vl__gr_norm(na, na, true, w->lx, w->ly, bin, k);
        vl_obs_value v = vl__obs_blocked_floor(w, &L, L.q_gr + (long)k, floor_level); /* LL */
        r[a] = bin * ((double)k + 0.5);
        h[a] = v.mean; /* pairs per sample */
        G[a] = v.mean / norm;
        E[a] = v.err / norm;
    }
    memset(out, 0, sizeof *out);
    vl_code c = vl__depletion_fit(r, G, E, m, rl, rs, &out->points, &out->P_over_T_m3,
                                  &out->P_over_T_fit_err_m3, &out->chi2_dof, dc1);
    vl_obs_pressure P;
    vl_obs_get_pressure(w, &P);
    const double c1 = out->P_over_T_m3;
    if (c == VL_OK && L.cov_m) {
        /* delta method on the time averages: d c1 = sum dc1_k d h_k / h_k, and
         * T = P_s / c1 gives dT = dP_s / c1 - P_s dc1 / c1^2 */
        double coef[VL_BLOCK_COV_MAX] = { 0 }, ct[VL_BLOCK_COV_MAX], ctt[VL_BLOCK_COV_MAX];
        for (size_t a = 0; a < m; a++) coef[a] = h[a] > 0.0 ? dc1[a] / h[a] : 0.0;
        coef[m] = coef[m + 1] = 0.0;
        vl_obs_value f = linear_error(w, &L, coef, c1, floor_level);
        out->P_over_T_err_m3 = f.err;
        out->P_over_T_tau_s = f.tau_s;
        out->P_over_T_lower_bound = f.lower_bound;
        for (size_t a = 0; a < m + 2; a++) {
            ct[a] = -P.P_small_Pa.mean / (c1 * c1) * coef[a];
            ctt[a] = -P.P_Pa.mean / (c1 * c1) * coef[a];
        }
        ct[m + 1] = 1.0 / c1;
        ctt[m] = 1.0 / c1;
        out->T_dep_J = linear_error(w, &L, ct, P.P_small_Pa.mean / c1, floor_level);
        out->T_dep_total_J = linear_error(w, &L, ctt, P.P_Pa.mean / c1, floor_level);
        /* a lower bound on P/T's error leaves T_dep's one too */
        out->T_dep_J.lower_bound |= f.lower_bound;
        out->T_dep_total_J.lower_bound |= f.lower_bound;
        if (L.ns < 2) out->T_dep_J = P.P_small_Pa;
        return VL_OK;
    }
    /* no cross sums kept, or no fit yet: the fit's own error, a lower bound */
    out->P_over_T_err_m3 = out->P_over_T_fit_err_m3;
    out->P_over_T_tau_s = NAN;
    out->P_over_T_lower_bound = 1;
    const vl_obs_value pt = { c1, out->P_over_T_fit_err_m3, NAN, NAN, 1 };
    out->T_dep_J = vl__fit_ratio(P.P_small_Pa, pt);
    out->T_dep_total_J = vl__fit_ratio(P.P_Pa, pt);
    return c == VL_ERR_INPUT ? VL_OK : c; /* too few points yet: NaN, not an error */
}

vl_code vl_obs_get_segregation(const vl_world *w, vl_obs_segregation *out)
{
    obs_layout L;
    if (!layout_of(w, &L) || L.q_seg < 0) return VL_ERR_INPUT;
    const obs_head *H = head(w);
    out->fraction = H->samples ? H->seg_fraction : NAN;
    out->neighbours = H->samples ? H->seg_neighbours : NAN;
    out->fraction_avg = vl__obs_blocked(w, &L, L.q_seg);
    out->neighbours_avg = vl__obs_blocked(w, &L, L.q_seg + 1);
    return VL_OK;
}

vl_code vl_obs_get_configuration(const vl_world *w, vl_obs_value *n_LL)
{
    obs_layout L;
    if (!layout_of(w, &L) || L.q_cfg < 0) return VL_ERR_INPUT;
    *n_LL = vl__obs_blocked(w, &L, L.q_cfg);
    return VL_OK;
}
