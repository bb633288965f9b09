/* observe.c -- observables accumulated while stepping (docs/model.md, Observables).
 *
 * Everything lives in the world block (w->a.obs, laid out from the scene by
 * obs_layout), so a snapshot carries the averages and nothing is allocated
 * after init. The workspace holds no pointers: offsets are recomputed from the
 * scene, so a restored block is valid at any address.
 *
 * Blocked averages: every scalar observable (each G(r) bin, T, P, kurtosis,
 * segregation) is one entry q of a vector. Per sample its value is added to
 * cur[q]; after block_samples samples the block mean cur/B is folded into
 * s1[q] and s2[q]. The mean over all samples is (B s1 + cur)/samples, the
 * error the spread of the block means. */
#include "internal.h"

#include <math.h>
#include <string.h>

#define LARGE 0
#define SMALL 1
#define ALIGN 64u
enum { EN_PAIRS = 0, EN_PLATE_REL, EN_DRIVE, EN_DRAG, ENERGY_CLASSES };

typedef struct obs_head {
    uint64_t samples;         /* since init or reset */
    uint64_t block_fill;      /* samples in the current block */
    uint64_t blocks;          /* completed blocks */
    uint64_t series_len;      /* rows kept */
    uint64_t series_stride;   /* samples between kept rows */
    uint64_t series_seen;     /* samples offered to the series */
    uint64_t msd_samples;     /* samples offered to the MSD */
    uint64_t level_count[VL_MSD_MAX_LEVELS]; /* positions stored per level */
    uint64_t level_head[VL_MSD_MAX_LEVELS];  /* slot of the newest position per level */
    int energy_base;          /* 1 once the energy baseline is taken */
    double e0_mech_J;         /* kinetic + potential at the baseline [J] */
    double e0_elastic_J;      /* elastic at the baseline [J] */
    double w0_pairs_J, w0_plate_rel_J, w0_drive_J, w0_drag_J; /* work integrals then [J] */
    /* the last step's dt/2 F.v per class (pairs, plates rel., drive, drag) and
     * dt^2/8 sum |F|^2/m + |T|^2/I: the trapezoid's end corrections [J] */
    double half_J[ENERGY_CLASSES], q_J;
    double half0_J[ENERGY_CLASSES], q0_J; /* the same at the baseline [J] */
    double vdist_out[VL_MAX_SPECIES];   /* values beyond the histogram range */
    double vdist_total[VL_MAX_SPECIES]; /* values offered */
    double seg_fraction, seg_neighbours; /* last sample [1] */
} obs_head;

/* The workspace layout, recomputed from the scene (cheap). */
typedef struct obs_layout {
    size_t bytes;
    int ns;                       /* species */
    size_t n, nl;                 /* spheres, large spheres */
    int gr_pairs;                 /* G(r) pair types measured */
    size_t gr_bins;
    int pair_a[VL_MAX_SPECIES * (VL_MAX_SPECIES + 1) / 2];
    int pair_b[VL_MAX_SPECIES * (VL_MAX_SPECIES + 1) / 2];
    /* quantity indices into the blocked vector, -1 when off */
    long q_gr, q_T, q_kurt, q_P, q_seg;
    size_t nq;
    size_t vbins;                 /* velocity histogram bins per species, 0 when off */
    size_t lags;                  /* MSD lags, 0 when off (see lag_samples) */
    int levels;                   /* MSD levels of VL_MSD_SLOTS positions each */
    size_t series;                /* series capacity */
    bool gather;                  /* projected positions gathered per sample */
    /* byte offsets */
    size_t o_cur, o_s1, o_s2, o_vhist, o_gstart, o_parent, o_ring, o_lag, o_series;
} obs_layout;

enum { LAG_CNT = 0, LAG_SXX_U, LAG_CNT_T, LAG_SX_T, LAG_SXX_T, LAG_SYY_T, LAG_FIELDS };

static size_t up(size_t v) { return (v + (ALIGN - 1)) & ~(size_t)(ALIGN - 1); }

static bool any_on(const vl_measure *m)
{
    return m->gr != VL_GR_NONE || m->temperatures || m->vdist || m->pressure || m->depletion_fit ||
           m->msd || m->segregation || m->energy || m->drag_count > 0;
}

/* MSD lags, on levels (multiple-tau): level 0 holds the last VL_MSD_SLOTS
 * samples and gives lags 1 .. S-1; level l >= 1 holds every F^l-th sample
 * and gives lags k F^l for k = S/F .. S-1, which continue level l-1's without
 * overlap. Lags run up to max_lag samples: logarithmically spaced, with a
 * fixed number of positions per level instead of one per lag. */
static size_t lag_level(size_t idx, size_t *k)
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
static uint64_t lag_samples(size_t idx)
{
    size_t k;
    size_t l = lag_level(idx, &k);
    return (uint64_t)k * level_spacing(l);
}

static void msd_lags(int max_lag, size_t *lags, int *levels)
{
    size_t n = 0;
    while (lag_samples(n) <= (uint64_t)max_lag) n++;
    size_t k;
    *lags = n;
    *levels = n ? (int)lag_level(n - 1, &k) + 1 : 0;
}

static void lay_out(const vl_scene *s, obs_layout *L)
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
    L->gather = m->gr != VL_GR_NONE || m->segregation;
    if (m->msd || m->drag_count > 0) msd_lags(m->msd_points, &L->lags, &L->levels);
    L->series = (size_t)m->series_points;
    size_t off = up(sizeof(obs_head));
    L->o_cur = off; off = up(off + q * sizeof(double));
    L->o_s1 = off; off = up(off + q * sizeof(double));
    L->o_s2 = off; off = up(off + q * sizeof(double));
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

#define PTR(w, off, type) ((type *)(void *)((w)->a.obs + (off)))
static obs_head *head(const vl_world *w) { return (obs_head *)(void *)w->a.obs; }

size_t vl__obs_size(const vl_scene *s)
{
    if (!any_on(&s->measure)) return 0;
    obs_layout L;
    lay_out(s, &L);
    return L.bytes;
}

void vl_obs_reset(vl_world *w)
{
    obs_layout L;
    lay_out(&w->scene, &L);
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

typedef struct obs_grid {
    int ncx, ncy;
} obs_grid;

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
    if (L->q_seg >= 0 && seg_cutoff(w) > rc) rc = seg_cutoff(w);
    return rc;
}

/* Projected centres wrapped into the box, grouped by species (start[k]..start[k+1]),
 * into the engine's scratch (gx: n doubles, gy: n more), and, where the box
 * holds three or more cells of the cutoff a side, sorted by cell within each
 * species: *g gets the grid and cells[k] species k's cell offsets (scratch
 * beyond gx, gy: 2 n doubles of staging, n cell numbers, the offsets in the
 * rest), else cells[k] = NULL. The tests' shortcuts_off takes no grid. */
static void gather(vl_world *w, const obs_layout *L, obs_grid *g,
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

static void sample_gr(vl_world *w, const obs_layout *L, const obs_grid *g,
                      const uint32_t *cells[], double *cur)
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

static void sample_segregation(vl_world *w, const obs_layout *L, const obs_grid *g,
                               const uint32_t *cells[], double *fraction, double *neighbours)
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

/* --------------------------------------------------------------- the MSD */

static void sample_msd(vl_world *w, const obs_layout *L)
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
            lag_level(q, &back); /* the lag is `back` positions of this level */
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
    lay_out(&w->scene, &L);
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
    if (L.gather) gather(w, &L, &grid, cells);
    if (L.q_gr >= 0) sample_gr(w, &L, &grid, cells, cur);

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
        sample_segregation(w, &L, &grid, cells, &f, &nb);
        H->seg_fraction = f;
        H->seg_neighbours = nb;
        cur[L.q_seg] += f;
        cur[L.q_seg + 1] += nb;
        row[VL_COL_SEG_FRACTION] = f;
        row[VL_COL_SEG_NEIGHBOURS] = nb;
    }
    if (L.lags) sample_msd(w, &L);
    if (m->energy) {
        double ke, pe;
        vl_world_energy(w, &ke, &pe);
        if (!H->energy_base) {
            H->energy_base = 1;
            H->e0_mech_J = ke + pe;
            H->e0_elastic_J = w->elastic_J;
            H->w0_pairs_J = w->work_pairs_J;
            H->w0_plate_rel_J = w->work_plate_rel_J;
            H->w0_drive_J = w->work_drive_J;
            H->w0_drag_J = w->work_drag_J;
            memcpy(H->half0_J, H->half_J, sizeof H->half_J);
            H->q0_J = H->q_J;
        }
        vl_obs_energy e;
        vl_obs_get_energy(w, &e);
        row[VL_COL_E_KINETIC] = e.kinetic_J;
        row[VL_COL_E_POTENTIAL] = e.potential_J;
        row[VL_COL_E_ELASTIC] = e.elastic_J;
        row[VL_COL_W_PLATES] = e.work_plates_J;
        row[VL_COL_DISSIPATED] = e.dissipated_J;
        row[VL_COL_RESIDUAL] = e.residual_J;
    }

    H->samples++;
    if (L.nq && ++H->block_fill == (uint64_t)m->block_samples) {
        double *s1 = PTR(w, L.o_s1, double), *s2 = PTR(w, L.o_s2, double);
        const double inv_b = 1.0 / (double)m->block_samples;
        for (size_t q = 0; q < L.nq; q++) {
            double mean = cur[q] * inv_b;
            s1[q] += mean;
            s2[q] += mean * mean;
            cur[q] = 0.0;
        }
        H->block_fill = 0;
        H->blocks++;
    }
    if (series_due(w, &L)) {
        size_t r = (size_t)H->series_len++;
        for (int c = 0; c < VL_COL_COUNT; c++) series_col(w, &L, c)[r] = row[c];
    }
}

/* ---------------------------------------------------------------- energy */

double *vl__obs_body(vl_world *w)
{
    /* in the engine's scratch (6 n doubles): the steps that accumulate run
     * the serial kernel, which leaves it free between body_plates and
     * vl__obs_power */
    if (!w->scene.measure.energy || w->a.obs == NULL) return NULL;
    return w->a.scratch;
}

/* Velocity Verlet's exact bookkeeping: KE(N) - KE(0) is the trapezoid sum
 * over steps of dt F_n . v_n with the full-step v_n = v_{n-1/2} + dt/2 F_n/m,
 * minus dt^2/8 sum |F|^2/m at the ends (and the same for spins). So each
 * class's step work is dt F_n . v_n; v_n is formed here, before the closing
 * kick, exactly as that kick forms it. Pair forces per sphere are the total
 * minus the stored body part: summed over spheres, F_i . v_i is the contact
 * power F . (v_j - v_i) of every pair (tangential forces and torques included).
 * Gravity is not summed: its work is minus the change of the potential,
 * up to g dt^2/4 times the change of the total vertical force. */
void vl__obs_power(vl_world *w)
{
    double *body = vl__obs_body(w);
    if (!body) return;
    const vl_arrays *a = &w->a;
    const double h = 0.5 * w->dt, g = w->gravity;
    const double drag = w->param[VL_PARAM_DRAG_FORCE];
    const int64_t ndrag = drag != 0.0 ? w->scene.measure.drag_count : 0;
    const bool spin = a->tx != NULL;
    double zb, vzb;
    vl__plate(w, w->step, &zb, &vzb);
    double p[ENERGY_CLASSES] = { 0.0 }; /* [W] */
    double q = 0.0;                     /* sum |F|^2/m + |T|^2/I [N^2/kg] */
    /* A sphere the force pass did not mark (no plate, no contact, no drag:
     * contact_mark, cleared by vl__forces_reset) carries gravity alone: its
     * plate, contact and drag terms are exactly zero and its |F|^2/m is its
     * species' (m g)^2/m, written as the loop below forms it, so skipping it
     * keeps every sum bit for bit. */
    double q_free[VL_MAX_SPECIES];
    for (int k = 0; k < w->n_species; k++) {
        const double fz = -w->species_mass[k] * g, inv_m = 1.0 / w->species_mass[k];
        q_free[k] = (0.0 * 0.0 + 0.0 * 0.0 + fz * fz) * inv_m;
    }
    const uint8_t *mark = a->contact_mark;
    for (size_t i = 0; i < w->n; i++) {
        if (!(mark[i] & VL_MARK_FORCES)) {
            q += q_free[a->species[i]];
            continue;
        }
        const bool dragged =
            ndrag > 0 && a->species[i] == 0 && (int64_t)(a->id[i] - w->drag_id_base) < ndrag;
        const double *bo = body + 6 * i;
        const double s = h * a->inv_mass[i];
        const double vx = a->vx[i] + s * a->fx[i], vy = a->vy[i] + s * a->fy[i],
                     vz = a->vz[i] + s * a->fz[i]; /* v_n [m/s] */
        const double fd = dragged ? drag : 0.0; /* drag on this sphere [N] */
        /* plate force: the body force less gravity and drag [N] */
        const double px = bo[0] - fd, py = bo[1], pz = bo[2] + a->mass[i] * g;
        double pp = px * vx + py * vy + pz * vz;
        double pc = (a->fx[i] - bo[0]) * vx + (a->fy[i] - bo[1]) * vy + (a->fz[i] - bo[2]) * vz;
        q += (a->fx[i] * a->fx[i] + a->fy[i] * a->fy[i] + a->fz[i] * a->fz[i]) * a->inv_mass[i];
        if (spin) {
            const double inv_i = w->species_inv_inertia[a->species[i]];
            const double si = h * inv_i;
            const double wx = a->wx[i] + si * a->tx[i], wy = a->wy[i] + si * a->ty[i],
                         wz = a->wz[i] + si * a->tz[i]; /* omega_n [rad/s] */
            pp += bo[3] * wx + bo[4] * wy + bo[5] * wz;
            pc += (a->tx[i] - bo[3]) * wx + (a->ty[i] - bo[4]) * wy + (a->tz[i] - bo[5]) * wz;
            q += (a->tx[i] * a->tx[i] + a->ty[i] * a->ty[i] + a->tz[i] * a->tz[i]) * inv_i;
        }
        /* the plates move along z only: their drive work is F_z v_plate */
        p[EN_DRIVE] += pz * vzb;
        p[EN_PLATE_REL] += pp - pz * vzb;
        p[EN_PAIRS] += pc;
        p[EN_DRAG] += fd * vx;
    }
    w->work_pairs_J += w->dt * p[EN_PAIRS];
    w->work_plate_rel_J += w->dt * p[EN_PLATE_REL];
    w->work_drive_J += w->dt * p[EN_DRIVE];
    w->work_drag_J += w->dt * p[EN_DRAG];
    obs_head *H = head(w);
    for (int c = 0; c < ENERGY_CLASSES; c++) H->half_J[c] = h * p[c];
    H->q_J = 0.5 * h * h * q; /* dt^2/8 */
}

void vl__obs_power_sums(const vl_world *w, double half_J[4], double *q_J)
{
    const obs_head *H = head(w);
    for (int c = 0; c < ENERGY_CLASSES; c++) half_J[c] = H->half_J[c];
    *q_J = H->q_J;
}

/* ------------------------------------------------------------------ pulls */

static bool layout_of(const vl_world *w, obs_layout *L)
{
    lay_out(&w->scene, L);
    return L->bytes > 0;
}

/* Mean and standard error of blocked quantity q. */
static vl_obs_value blocked(const vl_world *w, const obs_layout *L, long q)
{
    const obs_head *H = head(w);
    vl_obs_value v = { NAN, NAN };
    if (q < 0 || H->samples == 0) return v;
    const double B = (double)w->scene.measure.block_samples;
    const double *cur = PTR(w, L->o_cur, double), *s1 = PTR(w, L->o_s1, double),
                 *s2 = PTR(w, L->o_s2, double);
    v.mean = (B * s1[q] + cur[q]) / (double)H->samples;
    double nb = (double)H->blocks;
    if (nb >= 2.0) {
        double mb = s1[q] / nb;
        double var = (s2[q] / nb - mb * mb) * nb / (nb - 1.0);
        v.err = sqrt(fmax(var, 0.0) / nb);
    }
    return v;
}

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
    for (size_t k = 0; k < L.gr_bins; k++) {
        double norm = vl__gr_norm(na, nb, a == b, w->lx, w->ly, bin, k);
        vl_obs_value v = blocked(w, &L, L.q_gr + (long)((size_t)p * L.gr_bins + k));
        if (r) r[k] = bin * ((double)k + 0.5);
        if (G) G[k] = norm > 0.0 ? v.mean / norm : NAN;
        if (G_err) G_err[k] = norm > 0.0 ? v.err / norm : NAN;
    }
    return VL_OK;
}

vl_code vl_obs_get_temperature(const vl_world *w, int k, vl_obs_temperature *out)
{
    obs_layout L;
    if (!layout_of(w, &L) || L.q_T < 0 || k < 0 || k >= L.ns) return VL_ERR_INPUT;
    out->T_J = blocked(w, &L, L.q_T + 2 * k);
    out->Tz_J = blocked(w, &L, L.q_T + 2 * k + 1);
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
        info->kurtosis = blocked(w, &L, L.q_kurt + 2 * k);
        info->outside = total > 0.0 ? H->vdist_out[k] / total : NAN;
        info->v0_m_s = sqrt(blocked(w, &L, L.q_kurt + 2 * k + 1).mean);
    }
    return VL_OK;
}

vl_code vl_obs_get_pressure(const vl_world *w, vl_obs_pressure *out)
{
    obs_layout L;
    if (!layout_of(w, &L) || L.q_P < 0) return VL_ERR_INPUT;
    out->P_Pa = blocked(w, &L, L.q_P);
    out->P_small_Pa = blocked(w, &L, L.q_P + 1);
    if (L.ns < 2) out->P_small_Pa.mean = out->P_small_Pa.err = NAN;
    return VL_OK;
}

static vl_obs_value ratio(vl_obs_value num, double den, double den_err)
{
    vl_obs_value v = { num.mean / den, NAN };
    double rn = num.err / num.mean, rd = den_err / den;
    v.err = fabs(v.mean) * sqrt(rn * rn + rd * rd);
    return v;
}

vl_code vl_obs_get_depletion(const vl_world *w, vl_obs_fit *out)
{
    obs_layout L;
    if (!layout_of(w, &L) || !w->scene.measure.depletion_fit || L.q_gr < 0 || L.q_P < 0)
        return VL_ERR_INPUT;
    double r[VL_OBS_FIT_MAX_POINTS], G[VL_OBS_FIT_MAX_POINTS], E[VL_OBS_FIT_MAX_POINTS];
    const double rl = w->species_radius[LARGE], rs = w->species_radius[SMALL];
    const double bin = w->scene.measure.gr_bin_m;
    size_t na = (size_t)vl_scene_count(&w->scene, LARGE);
    /* only the window's bins: copy them out of the blocked vector */
    size_t k0 = (size_t)floor(2.0 * rl / bin), m = 0;
    for (size_t k = k0; k < L.gr_bins && m < VL_OBS_FIT_MAX_POINTS; k++) {
        double rc = bin * ((double)k + 0.5);
        if (rc >= 2.0 * rl + 2.0 * rs) break;
        double norm = vl__gr_norm(na, na, true, w->lx, w->ly, bin, k);
        vl_obs_value v = blocked(w, &L, L.q_gr + (long)k); /* pair 0 is LL */
        r[m] = rc;
        G[m] = v.mean / norm;
        E[m] = v.err / norm;
        m++;
    }
    memset(out, 0, sizeof *out);
    vl_code c = vl__depletion_fit(r, G, E, m, rl, rs, &out->points, &out->P_over_T_m3,
                                  &out->P_over_T_err_m3, &out->chi2_dof);
    vl_obs_pressure P = { { NAN, NAN }, { NAN, NAN } };
    vl_obs_get_pressure(w, &P);
    out->T_dep_J = ratio(P.P_small_Pa, out->P_over_T_m3, out->P_over_T_err_m3);
    out->T_dep_total_J = ratio(P.P_Pa, out->P_over_T_m3, out->P_over_T_err_m3);
    return c == VL_ERR_INPUT ? VL_OK : c; /* too few points yet: NaN, not an error */
}

size_t vl_obs_msd_len(const vl_world *w)
{
    obs_layout L;
    if (!layout_of(w, &L) || !L.lags) return 0;
    const obs_head *H = head(w);
    if (H->msd_samples == 0) return 0;
    size_t n = 0; /* lag tau has data from sample tau on */
    while (n < L.lags && lag_samples(n) <= H->msd_samples - 1) n++;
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
        if (tau) tau[l] = dt_s * (double)lag_samples(l);
        if (msd) msd[l] = ct + cu > 0.0 ? 0.5 * sq / (ct + cu) : NAN;
        if (drift) drift[l] = mx;
    }
    return VL_OK;
}

/* Unweighted straight line y = c0 + c1 x over lags [l0, l1): slope and its
 * standard error from the scatter (gsl_fit_linear's formulas, no arrays). */
static vl_obs_value slope_of(const double *lag, size_t l0, size_t l1, double dt_s, int which)
{
    double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0, nn = 0;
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
        double x = dt_s * (double)lag_samples(l);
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

vl_code vl_obs_get_diffusion(const vl_world *w, vl_obs_diffusion *out)
{
    obs_layout L;
    if (!layout_of(w, &L) || !L.lags) return VL_ERR_INPUT;
    const double *lag = PTR(w, L.o_lag, double);
    const double dt_s = (double)w->scene.measure.sample_every * w->dt;
    size_t len = vl_obs_msd_len(w), l0 = 0;
    const double after = w->scene.measure.fit_after_s;
    /* from fit_after_s, or over the longer half of the lags reached */
    const double from_s = after > 0.0 ? after : len ? 0.5 * dt_s * (double)lag_samples(len - 1) : 0.0;
    while (l0 < len && dt_s * (double)lag_samples(l0) < from_s) l0++;
    memset(out, 0, sizeof *out);
    out->fit_from_s = l0 < len ? dt_s * (double)lag_samples(l0) : NAN;
    out->fit_to_s = len ? dt_s * (double)lag_samples(len - 1) : NAN;
    vl_obs_value s = slope_of(lag, l0, len, dt_s, 0);
    out->D_m2_s.mean = 0.5 * s.mean;
    out->D_m2_s.err = 0.5 * s.err;
    out->F_N = w->param[VL_PARAM_DRAG_FORCE];
    vl_obs_value nan = { NAN, NAN };
    out->v_term_m_s = out->k_drag_kg_s = out->T_FD_J = nan;
    if (w->scene.measure.drag_count > 0) {
        vl_obs_value v = slope_of(lag, l0, len, dt_s, 1);
        /* the mean drift over all origins is in effect the net displacement
         * over the record divided by its duration, so its error is the
         * diffusive spread sqrt(2 D / (T_record n_tagged)), not the scatter
         * of the correlated lags about the line */
        const double record_s = dt_s * (double)(head(w)->samples > 0 ? head(w)->samples - 1 : 0);
        v.err = sqrt(2.0 * fabs(out->D_m2_s.mean) /
                     (record_s * (double)w->scene.measure.drag_count));
        out->v_term_m_s = v;
        double rv = v.err / v.mean;
        out->k_drag_kg_s.mean = out->F_N / v.mean;
        out->k_drag_kg_s.err = fabs(out->k_drag_kg_s.mean * rv);
        out->T_FD_J = ratio(out->D_m2_s, v.mean / out->F_N, v.err / fabs(out->F_N));
    }
    return VL_OK;
}

vl_code vl_obs_get_energy(const vl_world *w, vl_obs_energy *out)
{
    if (!w->scene.measure.energy || !vl__obs_size(&w->scene)) return VL_ERR_INPUT;
    const obs_head *H = head(w);
    double ke, pe;
    vl_world_energy(w, &ke, &pe);
    out->kinetic_J = ke;
    out->potential_J = pe;
    out->elastic_J = w->elastic_J;
    if (!H->energy_base) {
        out->work_plates_J = out->work_drag_J = out->dissipated_J = out->residual_J = NAN;
        return VL_OK;
    }
    /* trapezoid: the running sums weigh both ends fully; take half of each off */
    double W[ENERGY_CLASSES];
    const double w_now[ENERGY_CLASSES] = { w->work_pairs_J, w->work_plate_rel_J, w->work_drive_J,
                                           w->work_drag_J };
    const double w_then[ENERGY_CLASSES] = { H->w0_pairs_J, H->w0_plate_rel_J, H->w0_drive_J,
                                            H->w0_drag_J };
    for (int c = 0; c < ENERGY_CLASSES; c++)
        W[c] = (w_now[c] - w_then[c]) - (H->half_J[c] - H->half0_J[c]);
    out->work_plates_J = W[EN_DRIVE];
    out->work_drag_J = W[EN_DRAG];
    const double contact = W[EN_PAIRS] + W[EN_PLATE_REL];
    /* contact work = -(elastic gained) - dissipated */
    out->dissipated_J = -contact - (w->elastic_J - H->e0_elastic_J);
    out->residual_J = (ke + pe - H->e0_mech_J) + (H->q_J - H->q0_J) -
                      (out->work_plates_J + out->work_drag_J + contact);
    return VL_OK;
}

vl_code vl_obs_get_segregation(const vl_world *w, vl_obs_segregation *out)
{
    obs_layout L;
    if (!layout_of(w, &L) || L.q_seg < 0) return VL_ERR_INPUT;
    const obs_head *H = head(w);
    out->fraction = H->samples ? H->seg_fraction : NAN;
    out->neighbours = H->samples ? H->seg_neighbours : NAN;
    out->fraction_avg = blocked(w, &L, L.q_seg);
    out->neighbours_avg = blocked(w, &L, L.q_seg + 1);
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
