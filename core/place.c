/* place.c -- the initial placement of the spheres. */
#include "internal.h"

#include <assert.h>
#include <math.h>
#include <stdio.h>

/* Placement, largest species first, overlap-free against every placed
 * sphere including periodic images, centres at least a radius from both
 * plates at t = 0; deterministic from the seed. First random sequential
 * addition; where it jams (RSA stops near 55 % in a monolayer, 38 % in
 * bulk) that species is taken out again and put onto the free sites of a
 * lattice instead (hexagonal layers, spacing 2r(1 + VL_LATTICE_MARGIN)),
 * visited in a seed-dependent order: up to 91 % of a monolayer, ~60 % in
 * bulk. The spheres are found on
 * the cell grid: cell_start holds the heads of per-cell lists, order the
 * links (both are rebuilt by the first neighbour-list build). */
typedef struct placer {
    vl_world *w;
    uint32_t *head, *next;
    size_t placed;
} placer;

static bool placer_fits(const placer *pl, double x, double y, double z, double r)
{
    const vl_world *w = pl->w;
    const vl_arrays *a = &w->a;
    int cx = (int)(x / w->cell_wx), cy = (int)(y / w->cell_wy);
    if (cx >= w->ncx) cx = w->ncx - 1;
    if (cy >= w->ncy) cy = w->ncy - 1;
    for (int dy = -1; dy <= 1; dy++)
        for (int dx = -1; dx <= 1; dx++) {
            int qx = (cx + dx + w->ncx) % w->ncx, qy = (cy + dy + w->ncy) % w->ncy;
            for (uint32_t j = pl->head[(size_t)qy * w->ncx + qx]; j != UINT32_MAX; j = pl->next[j]) {
                double ddx = x - a->x[j], ddy = y - a->y[j], ddz = z - a->z[j];
                if (ddx > 0.5 * w->lx) ddx -= w->lx;
                if (ddx < -0.5 * w->lx) ddx += w->lx;
                if (ddy > 0.5 * w->ly) ddy -= w->ly;
                if (ddy < -0.5 * w->ly) ddy += w->ly;
                double rr = r + a->radius[j];
                if (ddx * ddx + ddy * ddy + ddz * ddz < rr * rr) return false;
            }
        }
    return true;
}

static void placer_add(placer *pl, double x, double y, double z, double r, int k)
{
    vl_world *w = pl->w;
    vl_arrays *a = &w->a;
    assert(pl->placed < w->n); /* place() adds each species' count, no more */
    size_t i = pl->placed++;
    a->x[i] = x; a->y[i] = y; a->z[i] = z;
    a->radius[i] = r;
    a->species[i] = (uint8_t)k;
    int cx = (int)(x / w->cell_wx), cy = (int)(y / w->cell_wy);
    if (cx >= w->ncx) cx = w->ncx - 1;
    if (cy >= w->ncy) cy = w->ncy - 1;
    size_t c = (size_t)cy * w->ncx + cx;
    pl->next[i] = pl->head[c];
    pl->head[c] = (uint32_t)i;
}

/* Removes the sphere added last (it heads its cell's list). */
static void placer_pop(placer *pl)
{
    vl_world *w = pl->w;
    size_t i = --pl->placed;
    int cx = (int)(w->a.x[i] / w->cell_wx), cy = (int)(w->a.y[i] / w->cell_wy);
    if (cx >= w->ncx) cx = w->ncx - 1;
    if (cy >= w->ncy) cy = w->ncy - 1;
    pl->head[(size_t)cy * w->ncx + cx] = pl->next[i];
}

static uint64_t gcd_u64(uint64_t a, uint64_t b)
{
    while (b) { uint64_t t = a % b; a = b; b = t; }
    return a;
}

/* Lattice sites for radius r: hexagonal rows in x-y, layers in z (the
 * layers alternate their offset); one layer at mid-gap if only one fits.
 * Visits every site once in the order i -> (start + i * stride) mod count. */
static size_t place_lattice(placer *pl, double r, int k, size_t want)
{
    vl_world *w = pl->w;
    const double sp = 2.0 * r * (1.0 + VL_LATTICE_MARGIN);
    const double row = sp * sqrt(3.0) / 2.0;
    const size_t nx = (size_t)floor(w->lx / sp), ny = (size_t)floor(w->ly / row);
    const double zr = w->gap - 2.0 * r * (1.0 + VL_LATTICE_MARGIN);
    const size_t nz = zr < 0.0 ? 0 : (size_t)floor(zr / sp) + 1;
    const uint64_t count = (uint64_t)nx * ny * nz;
    if (count == 0) return 0;
    uint64_t stride = 1 + vl__rng_next(w->rng) % count;
    while (gcd_u64(stride, count) != 1) stride++;
    const uint64_t start = vl__rng_next(w->rng) % count;
    const double z0 = nz == 1 ? 0.5 * w->gap : r * (1.0 + VL_LATTICE_MARGIN);
    size_t got = 0;
    for (uint64_t q = 0; q < count && got < want; q++) {
        uint64_t site = (start + q * stride) % count;
        size_t ix = site % nx, iy = (site / nx) % ny, iz = site / (nx * ny);
        double x = ((double)ix + 0.5 * (double)(iy % 2) + 0.25 * (double)(iz % 2)) * sp;
        double y = ((double)iy + (double)(iz % 2) / 3.0) * row;
        double z = z0 + (double)iz * sp;
        x -= floor(x / w->lx) * w->lx;
        y -= floor(y / w->ly) * w->ly;
        if (!placer_fits(pl, x, y, z, r)) continue;
        placer_add(pl, x, y, z, r, k);
        got++;
    }
    return got;
}
vl_code vl__place(vl_world *w, vl_status *st)
{
    vl_arrays *a = &w->a;
    const vl_scene *s = &w->scene;
    int ord[VL_MAX_SPECIES];
    for (int k = 0; k < s->n_species; k++) ord[k] = k;
    for (int i = 1; i < s->n_species; i++) /* by radius, descending */
        for (int j = i; j > 0 && s->species[ord[j]].radius_m > s->species[ord[j - 1]].radius_m; j--) {
            int t = ord[j]; ord[j] = ord[j - 1]; ord[j - 1] = t;
        }
    placer pl = { w, a->cell_start, a->order, 0 };
    size_t ncell = (size_t)w->ncx * (size_t)w->ncy;
    for (size_t c = 0; c <= ncell; c++) pl.head[c] = UINT32_MAX;
    for (int oi = 0; oi < s->n_species; oi++) {
        int k = ord[oi];
        size_t count = (size_t)vl_scene_count(s, k);
        double r = s->species[k].radius_m;
        size_t m = 0;
        for (; m < count; m++) {
            uint64_t tries = 0;
            bool ok = false;
            while (!ok && ++tries <= VL_PLACEMENT_TRIES_PER_SPHERE) {
                double x = vl__rng_uniform(w->rng) * w->lx;
                double y = vl__rng_uniform(w->rng) * w->ly;
                double z = r + vl__rng_uniform(w->rng) * (w->gap - 2.0 * r);
                if ((ok = placer_fits(&pl, x, y, z, r))) placer_add(&pl, x, y, z, r, k);
            }
            if (!ok) break;
        }
        if (m < count) { /* jammed: the whole species goes onto the lattice instead */
            for (; m > 0; m--) placer_pop(&pl);
            m = place_lattice(&pl, r, k, count);
        }
        if (m < count) {
            char what[224];
            snprintf(what, sizeof what,
                     "placed %zu of %zu spheres of species %d (radius %g m), randomly and then on "
                     "a lattice: lower the volume fractions or enlarge the box",
                     m, count, k, r);
            *st = vl__status_of(VL_ERR_PLACEMENT, "placement failed: %s", what);
            return VL_ERR_PLACEMENT;
        }
    }
    return VL_OK;
}
