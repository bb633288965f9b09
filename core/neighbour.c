/* neighbour.c -- horizontal cell list, reordering by cell, and the half
 * neighbour list with its periodic shifts and contact history.
 *
 * Rebuilt when some sphere has moved more than half the skin since the last
 * rebuild. At a rebuild the positions are wrapped into the box, the spheres
 * are sorted by cell (stable, so deterministic) for memory locality, and the
 * tangential-spring history is carried from the old list to the new one. */
#include "internal.h"

#include <assert.h>
#include <float.h>
#include <math.h>
#include <string.h>

static void wrap(vl_world *w)
{
    vl_arrays *a = &w->a;
    for (size_t i = 0; i < w->n; i++) {
        double fx = floor(a->x[i] / w->lx), fy = floor(a->y[i] / w->ly);
        if (fx != 0.0) { a->x[i] -= fx * w->lx; a->image_x[i] += (int32_t)fx; }
        if (fy != 0.0) { a->y[i] -= fy * w->ly; a->image_y[i] += (int32_t)fy; }
        /* floor can leave x == lx after rounding */
        if (a->x[i] >= w->lx) { a->x[i] -= w->lx; a->image_x[i]++; }
        if (a->y[i] >= w->ly) { a->y[i] -= w->ly; a->image_y[i]++; }
    }
}

static inline uint32_t cell_index(const vl_world *w, double x, double y)
{
    int cx = (int)(x / w->cell_wx), cy = (int)(y / w->cell_wy);
    if (cx >= w->ncx) cx = w->ncx - 1;
    if (cy >= w->ncy) cy = w->ncy - 1;
    if (cx < 0) cx = 0;
    if (cy < 0) cy = 0;
    return (uint32_t)cy * (uint32_t)w->ncx + (uint32_t)cx;
}

/* Storage order of the cells: strips VL_CELL_STRIP cells tall, each walked
 * along x a column of cells at a time, so that most neighbouring cells are a
 * few cells apart in memory (row-major order puts the row above a whole row
 * of spheres away, out of cache in large boxes). */
static inline uint32_t cell_rank(const vl_world *w, uint32_t c)
{
    const uint32_t ncx = (uint32_t)w->ncx, ncy = (uint32_t)w->ncy;
    const uint32_t cx = c % ncx, cy = c / ncx;
    const uint32_t strip = cy / VL_CELL_STRIP, base = strip * VL_CELL_STRIP;
    const uint32_t tall = ncy - base < VL_CELL_STRIP ? ncy - base : VL_CELL_STRIP;
    return base * ncx + cx * tall + (cy - base);
}

#define PERMUTE(arr, type, count_per)                                               \
    do {                                                                            \
        if (arr) {                                                                  \
            type *tmp_ = (type *)(void *)a->scratch;                                \
            for (size_t i_ = 0; i_ < n; i_++)                                       \
                for (size_t c_ = 0; c_ < (count_per); c_++)                         \
                    tmp_[i_ * (count_per) + c_] = (arr)[order[i_] * (count_per) + c_]; \
            memcpy((arr), tmp_, n * (count_per) * sizeof(type));                    \
        }                                                                           \
    } while (0)

/* Counting sort by cell; order[new] = old. */
static void sort_by_cell(vl_world *w)
{
    vl_arrays *a = &w->a;
    const size_t n = w->n, ncell = (size_t)w->ncx * (size_t)w->ncy;
    uint32_t *start = a->cell_start, *order = a->order;
    memset(start, 0, (ncell + 1) * sizeof(uint32_t));
    for (size_t i = 0; i < n; i++) {
        a->cell_of[i] = cell_index(w, a->x[i], a->y[i]);
        start[cell_rank(w, a->cell_of[i]) + 1]++;
    }
    for (size_t c = 0; c < ncell; c++) start[c + 1] += start[c];
    /* stable placement: start[k] runs as the fill pointer of the cell of rank k,
     * then is shifted back so that start[k] .. start[k + 1] is that cell */
    for (size_t i = 0; i < n; i++) order[start[cell_rank(w, a->cell_of[i])]++] = (uint32_t)i;
    for (size_t c = ncell; c > 0; c--) start[c] = start[c - 1];
    start[0] = 0;
    for (size_t i = 0; i < n; i++) a->slot_of_old[order[i]] = (uint32_t)i;
    PERMUTE(a->x, double, 1); PERMUTE(a->y, double, 1); PERMUTE(a->z, double, 1);
    PERMUTE(a->vx, double, 1); PERMUTE(a->vy, double, 1); PERMUTE(a->vz, double, 1);
    PERMUTE(a->wx, double, 1); PERMUTE(a->wy, double, 1); PERMUTE(a->wz, double, 1);
    PERMUTE(a->fx, double, 1); PERMUTE(a->fy, double, 1); PERMUTE(a->fz, double, 1);
    PERMUTE(a->tx, double, 1); PERMUTE(a->ty, double, 1); PERMUTE(a->tz, double, 1);
    PERMUTE(a->px, double, 1); PERMUTE(a->py, double, 1); PERMUTE(a->pz, double, 1);
    PERMUTE(a->pwx, double, 1); PERMUTE(a->pwy, double, 1); PERMUTE(a->pwz, double, 1);
    PERMUTE(a->radius, double, 1); PERMUTE(a->mass, double, 1);
    PERMUTE(a->inv_mass, double, 1); PERMUTE(a->free_dvz, double, 1);
    PERMUTE(a->plate_xi, double, 6);
    PERMUTE(a->plate_touch, uint8_t, 1);
    PERMUTE(a->contact_mark, uint8_t, 1); /* VL_MARK_STALE is state between steps */
    PERMUTE(a->id, uint32_t, 1); PERMUTE(a->species, uint8_t, 1);
    PERMUTE(a->image_x, int32_t, 1); PERMUTE(a->image_y, int32_t, 1);
    for (size_t i = 0; i < n; i++) a->cell_of[i] = cell_index(w, a->x[i], a->y[i]);
}

/* Spring of old pair (old slots lo < hi), or NULL: binary search. */
static const double *old_history(const vl_old_contact *old, size_t n_old, uint32_t lo, uint32_t hi)
{
    size_t b = 0, e = n_old;
    while (b < e) {
        size_t m = b + (e - b) / 2;
        if (old[m].lo < lo || (old[m].lo == lo && old[m].hi < hi)) b = m + 1;
        else e = m;
    }
    if (b < n_old && old[b].lo == lo && old[b].hi == hi) return old[b].xi;
    return NULL;
}

/* The drift's displacement test (integrate.c) for the interval that starts:
 * move_bound, a little above the fastest sphere's move in one step now, and
 * bound_steps, the steps that many such moves take to come within half the
 * skin, with a margin for the rounding of each step's position sums (at most
 * an ulp of the largest coordinate, per component) and of the test's own
 * arithmetic. Every block starts with no move above the bound. */
static void set_move_bound(vl_world *w, double v2max)
{
    const double move = VL_MOVE_BOUND_OVER_VMAX * w->dt * sqrt(v2max);
    /* no coordinate between rebuilds is near this (the health checks stop
       an escape first): wrapped x and y within the box plus half the skin,
       z between the plates */
    const double coord = 10.0 * (w->lx + w->ly + w->gap + fabs(w->drive.amplitude) + w->skin);
    const double per_step = move * (1.0 + 8.0 * DBL_EPSILON) + 2.0 * DBL_EPSILON * coord;
    const double budget = 0.5 * w->skin * (1.0 - VL_MOVE_BOUND_SLACK);
    w->move_bound = 0.0;
    w->bound_steps = 0;
    if (move > 0.0 && isfinite(move) && budget / per_step >= 2.0) {
        const double steps = floor(budget / per_step);
        w->move_bound = move;
        w->bound_steps = steps < 1e18 ? (uint64_t)steps : (uint64_t)1e18;
    }
    w->rebuild_step = w->step;
    memset(w->a.move_over, 0, w->n / VL_PLATE_BLOCK + 1);
}

void vl__rebuild(vl_world *w)
{
    vl_arrays *a = &w->a;
    const size_t n = w->n;
    const bool history = a->pair_xi != NULL;
    size_t n_old = 0;
    if (history) { /* keep the springs in contact, in the old slot numbering;
                      rows and their partners ascend, so the list is sorted */
        for (size_t i = 0; i < n && w->n_pairs > 0; i++)
            for (uint32_t p = a->pair_first[i]; p < a->pair_first[i + 1]; p++) {
                if (!(a->pair_flags[p] & VL_PAIR_TOUCH)) continue;
                const double *x = &a->pair_xi[3 * (size_t)p];
                if (n_old == w->old_cap) {
                    vl__fail_in(w, VL_PASS_REBUILD, VL_ERR_OVERFLOW, i, a->pair_j[p], "contact history table",
                             (double)n_old, (double)w->old_cap);
                    break;
                }
                vl_old_contact *o = &a->old[n_old++];
                o->lo = (uint32_t)i;
                o->hi = a->pair_j[p];
                o->xi[0] = x[0]; o->xi[1] = x[1]; o->xi[2] = x[2];
            }
    }
    wrap(w);
    sort_by_cell(w);
    const uint32_t *start = a->cell_start;
    const int ncx = w->ncx, ncy = w->ncy;
    const double lx = w->lx, ly = w->ly, skin = w->skin;
    size_t np = 0;
    bool full = false;
    /* the ranks of the 3 x 3 cells around the current one, in stencil order:
       the spheres come sorted by cell, so they are formed once per cell */
    uint32_t stencil[9], stencil_of = UINT32_MAX;
    /* With five or more cells a side the minimum image of a partner is the
       periodic shift of its cell in the stencil (a neighbour cell's spheres
       are under 2 widths, 0.4 of the box, away; a wrapped one's over 0.6),
       so it too is formed once per cell; with fewer, per partner. */
    const bool shift_by_cell = ncx >= 5 && ncy >= 5 && !w->shortcuts_off;
    int8_t cell_sx[9], cell_sy[9];
    for (size_t i = 0; i < n && !full; i++) {
        a->pair_first[i] = (uint32_t)np;
        size_t row = np;
        if (a->cell_of[i] != stencil_of) {
            stencil_of = a->cell_of[i];
            const int cx = (int)(stencil_of % (uint32_t)ncx), cy = (int)(stencil_of / (uint32_t)ncx);
            int m = 0;
            for (int dy = -1; dy <= 1; dy++) {
                const int qy = (cy + dy + ncy) % ncy;
                for (int dx = -1; dx <= 1; dx++) {
                    const int qx = (cx + dx + ncx) % ncx;
                    cell_sx[m] = (int8_t)(cx + dx < 0 ? -1 : cx + dx >= ncx ? 1 : 0);
                    cell_sy[m] = (int8_t)(cy + dy < 0 ? -1 : cy + dy >= ncy ? 1 : 0);
                    stencil[m++] = cell_rank(w, (uint32_t)qy * (uint32_t)ncx + (uint32_t)qx);
                }
            }
        }
        const double xi = a->x[i], yi = a->y[i], zi = a->z[i], ri = a->radius[i];
        for (int m = 0; m < 9 && !full; m++) {
            const uint32_t c = stencil[m];
            uint32_t jb = start[c] > i + 1 ? start[c] : (uint32_t)(i + 1);
            for (uint32_t j = jb; j < start[c + 1]; j++) {
                double ddx = a->x[j] - xi, ddy = a->y[j] - yi, ddz = a->z[j] - zi;
                int8_t sx = 0, sy = 0;
                if (shift_by_cell) {
                    sx = cell_sx[m];
                    sy = cell_sy[m];
                } else {
                    if (ddx > 0.5 * lx) sx = -1;
                    else if (ddx < -0.5 * lx) sx = 1;
                    if (ddy > 0.5 * ly) sy = -1;
                    else if (ddy < -0.5 * ly) sy = 1;
                }
                ddx += sx * lx;
                ddy += sy * ly;
                double rc = ri + a->radius[j] + skin;
                if (ddx * ddx + ddy * ddy + ddz * ddz >= rc * rc) continue;
                if (np == w->pair_cap) {
                    vl__fail_in(w, VL_PASS_REBUILD, VL_ERR_OVERFLOW, i, j,
                             "pair table (raise numerics.pair_capacity)", (double)np,
                             (double)w->pair_cap);
                    full = true;
                    break;
                }
                /* insertion into the ascending row */
                size_t k = np++;
                while (k > row && a->pair_j[k - 1] > j) {
                    a->pair_j[k] = a->pair_j[k - 1];
                    a->pair_flags[k] = a->pair_flags[k - 1];
                    k--;
                }
                a->pair_j[k] = j;
                a->pair_flags[k] = (uint8_t)((sx + 1) | (sy + 1) << 2);
            }
        }
    }
    if (full) np = 0;
    for (size_t i = full ? 0 : n; i <= n; i++) a->pair_first[i] = (uint32_t)np;
    for (size_t i = 0; i < n; i++)
        for (uint32_t p = a->pair_first[i]; p < a->pair_first[i + 1]; p++) a->pair_i[p] = (uint32_t)i;
    w->n_pairs = np;
    assert(np <= w->pair_cap); /* the list stops at the capacity, with VL_ERR_OVERFLOW */
    if (history) {
        for (size_t i = 0; i < n; i++)
            for (uint32_t p = a->pair_first[i]; p < a->pair_first[i + 1]; p++) {
                uint32_t oi = a->order[i], oj = a->order[a->pair_j[p]];
                const double *h = oi < oj ? old_history(a->old, n_old, oi, oj)
                                          : old_history(a->old, n_old, oj, oi);
                /* the spring is stored oriented from the lower slot to the higher */
                double sgn = oi < oj ? 1.0 : -1.0;
                double *x = &a->pair_xi[3 * (size_t)p];
                if (h) { x[0] = sgn * h[0]; x[1] = sgn * h[1]; x[2] = sgn * h[2]; }
                else { x[0] = x[1] = x[2] = 0.0; }
                if (h) a->pair_flags[p] |= VL_PAIR_TOUCH;
            }
    }
    /* reverse index, filled in row order so each sphere's list ascends */
    memset(a->rev_first, 0, (n + 1) * sizeof(uint32_t));
    for (size_t p = 0; p < np; p++) a->rev_first[a->pair_j[p] + 1]++;
    for (size_t i = 0; i < n; i++) a->rev_first[i + 1] += a->rev_first[i];
    for (size_t i = 0; i < n; i++) /* rev_first[j] runs as j's fill pointer */
        for (uint32_t p = a->pair_first[i]; p < a->pair_first[i + 1]; p++) {
            uint32_t q = a->rev_first[a->pair_j[p]]++;
            a->rev_pair[q] = p;
        }
    for (size_t i = n; i > 0; i--) a->rev_first[i] = a->rev_first[i - 1];
    a->rev_first[0] = 0;
    memcpy(a->x0, a->x, n * sizeof(double));
    memcpy(a->y0, a->y, n * sizeof(double));
    memcpy(a->z0, a->z, n * sizeof(double));
    double v2max = 0.0;
    for (size_t b = 0; b < n; b += VL_PLATE_BLOCK) { /* the plate pass's block bounds */
        double lo = INFINITY, hi = -INFINITY;
        for (size_t i = b; i < n && i < b + VL_PLATE_BLOCK; i++) {
            const double r = w->species_radius[a->species[i]];
            if (!(a->z[i] - r >= lo)) lo = a->z[i] - r; /* a NaN makes the bound fail */
            if (!(a->z[i] + r <= hi)) hi = a->z[i] + r;
            const double v2 = a->vx[i] * a->vx[i] + a->vy[i] * a->vy[i] + a->vz[i] * a->vz[i];
            if (v2 > v2max) v2max = v2; /* a NaN speed: the drift's speed check stops the step */
        }
        a->plate_lo[b / VL_PLATE_BLOCK] = lo;
        a->plate_hi[b / VL_PLATE_BLOCK] = hi;
    }
    set_move_bound(w, v2max);
    w->need_rebuild = false;
    w->counters.rebuilds++;
}
