/* layout.c -- the world block: where every array lies in the caller's
 * memory, and the capacities of the tables sized from the scene. */
#include "internal.h"

#include <assert.h>
#include <math.h>
#include <string.h>

static size_t align_up(size_t v) { return (v + (VL_WORLD_ALIGN - 1)) & ~(size_t)(VL_WORLD_ALIGN - 1); }


/* Pair-list capacity. A hard upper bound from packing: around a sphere of
 * radius r_a, partners of radius r_b listed within r_a + r_b + skin lie in a
 * shell whose volume, times the densest packing over V_b, bounds their
 * number (overlaps up to the health limit allowed for). That bound is ~100x
 * what a layer at these densities ever holds, so the automatic capacity is
 * the ideal-gas estimate (centres uniform in the slab they can reach) times
 * VL_PAIRS_MEANFIELD_FACTOR plus VL_PAIRS_PER_PARTICLE per sphere (room for a
 * close-packed cluster), never above the hard bound. Running out stops the
 * step with VL_ERR_OVERFLOW naming the table and numerics.pair_capacity. */
static size_t pair_capacity(const vl_scene *s, double skin)
{
    const double packing = 0.7405;
    double hard = 0.0, ideal = 0.0, ntot = 0.0;
    for (int a = 0; a < s->n_species; a++) {
        double na = (double)vl_scene_count(s, a);
        double ra = s->species[a].radius_m;
        ntot += na;
        for (int b = 0; b < s->n_species; b++) {
            double nb = (double)vl_scene_count(s, b);
            double rb = s->species[b].radius_m;
            double outer = ra + 2.0 * rb + skin;
            double shell = vl_sphere_volume(outer) - vl_sphere_volume(ra);
            double per = floor(packing * shell / vl_sphere_volume(rb * (1.0 - s->max_overlap_fraction))) + 1.0;
            if (per > nb) per = nb;
            hard += 0.5 * na * per; /* each pair once */
            double rc = ra + rb + skin, slab = s->gap_m - 2.0 * rb;
            double reach = fmin(vl_sphere_volume(rc), M_PI * rc * rc * slab);
            ideal += 0.5 * na * nb / (s->lx_m * s->ly_m * slab) * reach;
        }
    }
    if (s->pair_capacity > 0) return (size_t)s->pair_capacity;
    double cap = VL_PAIRS_MEANFIELD_FACTOR * ideal + VL_PAIRS_PER_PARTICLE * ntot;
    return (size_t)fmin(cap, hard) + 16;
}

/* The threaded step's table of this step's contacts (forces.c). */
static size_t contact_capacity(size_t pair_cap) { return pair_cap / VL_CONTACT_FRACTION + 16; }

/* Spring histories carried across a rebuild: only pairs in contact. */
static size_t history_capacity(size_t pair_cap) { return pair_cap / VL_HISTORY_FRACTION + 16; }

static void cells_of(const vl_scene *s, double skin, int *ncx, int *ncy)
{
    double rmax = 0.0;
    for (int k = 0; k < s->n_species; k++)
        if (s->species[k].radius_m > rmax) rmax = s->species[k].radius_m;
    double cell = 2.0 * rmax + skin;
    *ncx = (int)floor(s->lx_m / cell);
    *ncy = (int)floor(s->ly_m / cell);
}

size_t vl__layout(vl_world *w, const vl_scene *s, unsigned char *base)
{
    size_t n = 0;
    for (int k = 0; k < s->n_species; k++) n += (size_t)vl_scene_count(s, k);
    double skin = vl_scene_skin(s);
    size_t cap = pair_capacity(s, skin);
    int ncx, ncy;
    cells_of(s, skin, &ncx, &ncy);
    size_t ncell = (size_t)ncx * (size_t)ncy;
    bool history = s->tangential == VL_TANGENTIAL_HISTORY;
    bool predict = (s->integrator & VL_INTEGRATOR_PREDICT_BIT) != 0;
    bool spin = s->friction > 0.0 || s->friction_wall > 0.0;
    size_t off = align_up(sizeof(struct vl_world));
    vl_arrays a;
    memset(&a, 0, sizeof a);
#define TAKE(ptr, count, type)                                   \
    do {                                                         \
        if (base) (ptr) = (type *)(void *)(base + off);          \
        off = align_up(off + (size_t)(count) * sizeof(type));    \
    } while (0)
    TAKE(a.x, n, double); TAKE(a.y, n, double); TAKE(a.z, n, double);
    TAKE(a.vx, n, double); TAKE(a.vy, n, double); TAKE(a.vz, n, double);
    TAKE(a.wx, n, double); TAKE(a.wy, n, double); TAKE(a.wz, n, double);
    TAKE(a.fx, n, double); TAKE(a.fy, n, double); TAKE(a.fz, n, double);
    if (spin) { TAKE(a.tx, n, double); TAKE(a.ty, n, double); TAKE(a.tz, n, double); }
    if (predict) {
        TAKE(a.px, n, double); TAKE(a.py, n, double); TAKE(a.pz, n, double);
        if (spin) { TAKE(a.pwx, n, double); TAKE(a.pwy, n, double); TAKE(a.pwz, n, double); }
    }
    TAKE(a.radius, n, double); TAKE(a.mass, n, double);
    TAKE(a.inv_mass, n, double); TAKE(a.free_dvz, n, double);
    TAKE(a.x0, n, double); TAKE(a.y0, n, double); TAKE(a.z0, n, double);
    TAKE(a.plate_lo, n / VL_PLATE_BLOCK + 1, double);
    TAKE(a.plate_hi, n / VL_PLATE_BLOCK + 1, double);
    TAKE(a.move_over, n / VL_PLATE_BLOCK + 1, uint8_t);
    if (history) TAKE(a.plate_xi, 6 * n, double);
    TAKE(a.id, n, uint32_t); TAKE(a.species, n, uint8_t);
    TAKE(a.image_x, n, int32_t); TAKE(a.image_y, n, int32_t);
    TAKE(a.pair_first, n + 1, uint32_t); TAKE(a.pair_j, cap, uint32_t);
    TAKE(a.pair_i, cap, uint32_t); TAKE(a.pair_flags, cap, uint8_t);
    TAKE(a.rev_first, n + 1, uint32_t);
    TAKE(a.contact_mark, n, uint8_t);
    if (history) {
        TAKE(a.pair_xi, 3 * cap, double);
        TAKE(a.plate_touch, n, uint8_t);
    }
    TAKE(a.cell_start, ncell + 1, uint32_t); TAKE(a.cell_of, n, uint32_t);
    TAKE(a.order, n, uint32_t); TAKE(a.slot_of_old, n, uint32_t);
    /* Last, what the serial step never sweeps, in regions shared by arrays
     * never live at once. The rebuild's carried springs (old) are taken
     * before the new list is made and used up before the reverse index is
     * written over them; the threaded step's contact slots are rewritten
     * every step after the rebuild. The rebuild's permutation scratch uses
     * the contact forces, which are likewise per step. */
    size_t slots_bytes = 2 * cap * sizeof(uint32_t);
    size_t old_bytes = history ? history_capacity(cap) * sizeof(vl_old_contact) : 0;
    unsigned char *shared = NULL;
    TAKE(shared, slots_bytes > old_bytes ? slots_bytes : old_bytes, unsigned char);
    if (base) {
        a.rev_pair = (uint32_t *)(void *)shared;
        a.contact_slot = a.rev_pair + cap;
        if (history) a.old = (vl_old_contact *)(void *)shared;
    }
    size_t cf = 6 * contact_capacity(cap);
    TAKE(a.contact_f, cf > 6 * n ? cf : 6 * n, double);
    a.scratch = a.contact_f;
    TAKE(a.obs, vl__obs_size(s), unsigned char);
#undef TAKE
    assert(off % VL_WORLD_ALIGN == 0); /* every array starts on an aligned boundary */
    if (w) {
        w->a = a;
        w->n = n;
        w->pair_cap = cap;
        w->contact_cap = contact_capacity(cap);
        w->obs_bytes = vl__obs_size(s);
        w->old_cap = history ? history_capacity(cap) : 0;
        w->ncx = ncx;
        w->ncy = ncy;
    }
    return off;
}

size_t vl_world_size(const vl_scene *s)
{
    if (vl_scene_check(s, NULL, 0) != VL_OK) return 0;
    return vl__layout(NULL, s, NULL);
}
