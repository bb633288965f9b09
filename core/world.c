/* world.c -- memory layout, initial placement, the time step, parameters,
 * hash and snapshots. */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sched.h>
#include <stdatomic.h>
#include <sys/mman.h>

#ifdef _OPENMP
#include <omp.h>
#else
static inline int omp_get_thread_num(void) { return 0; }
static inline int omp_get_num_threads(void) { return 1; }
#endif

/* ------------------------------------------------------------------ layout */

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

/* --------------------------------------------------------------- failures */

/* Keeps the failure the serial loops meet first: an earlier pass, then a lower
 * slot, then a lower partner; threads may report in any order. */
static void record_failure(vl_world *w, int pass, vl_code code, size_t slot, int64_t other_slot,
                           const char *quantity, double value, double limit)
{
    int64_t s = (int64_t)slot;
    if (w->status.code != VL_OK &&
        (w->fail_pass < pass ||
         (w->fail_pass == pass &&
          (w->fail_slot < s || (w->fail_slot == s && w->fail_other <= other_slot)))))
        return;
    w->fail_pass = pass;
    w->fail_slot = s;
    w->fail_other = other_slot;
    vl_status *st = &w->status;
    st->code = code;
    st->step = w->step;
    st->particle = slot < w->n ? (int64_t)w->a.id[slot] : -1;
    st->other = other_slot >= 0 ? (int64_t)w->a.id[other_slot] : -1;
    snprintf(st->quantity, sizeof st->quantity, "%s", quantity);
    st->value = isfinite(value) ? value : 0.0; /* never report a NaN */
    st->limit = limit;
    if (st->other >= 0)
        snprintf(st->message, sizeof st->message,
                 "%s at step %llu: particles %lld and %lld, %s = %.6g (limit %.6g)",
                 vl_code_name(code), (unsigned long long)st->step, (long long)st->particle,
                 (long long)st->other, quantity, st->value, limit);
    else
        snprintf(st->message, sizeof st->message,
                 "%s at step %llu: particle %lld, %s = %.6g (limit %.6g)%s", vl_code_name(code),
                 (unsigned long long)st->step, (long long)st->particle, quantity, st->value,
                 limit, isfinite(value) ? "" : " (not finite)");
}

void vl__fail_in(vl_world *w, int pass, vl_code code, size_t slot, int64_t other_slot,
                 const char *quantity, double value, double limit)
{
#pragma omp critical(vl_fail)
    record_failure(w, pass, code, slot, other_slot, quantity, value, limit);
}

static vl_status status_of(vl_code code, const char *fmt, const char *arg)
{
    vl_status st;
    memset(&st, 0, sizeof st);
    st.code = code;
    st.particle = st.other = -1;
    snprintf(st.message, sizeof st.message, fmt, arg);
    return st;
}

/* ---------------------------------------------------------------- placing */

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

/* v + 0.0: -0 becomes +0, every other value stays. The kicks add +0 to the
 * velocity and spin of a sphere that touches nothing, which is the identity
 * on everything but -0; a sum is -0 only when both terms are, so a state
 * that starts free of -0 stays so, and kick_drift_free may skip the +0. */
static double canonical_zero(double v) { return v + 0.0; }

static vl_code place(vl_world *w, vl_status *st)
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
            *st = status_of(VL_ERR_PLACEMENT, "placement failed: %s", what);
            return VL_ERR_PLACEMENT;
        }
    }
    return VL_OK;
}

/* ------------------------------------------------------------------- init */

static void set_laws(vl_world *w)
{
    const vl_scene *s = &w->scene;
    for (int a = 0; a < s->n_species; a++) {
        for (int b = -1; b < s->n_species; b++) {
            vl_contact_law c = vl_scene_contact_law(s, a, b);
            vl_law *l = b < 0 ? &w->wall[a] : &w->law[a][b];
            l->k_n = c.k_n_N_m;
            l->gamma_n = c.gamma_n_kg_s;
            l->k_t = c.k_t_N_m;
            l->gamma_t = c.gamma_t_kg_s;
            l->mu = b < 0 ? w->param[VL_PARAM_FRICTION_WALL] : w->param[VL_PARAM_FRICTION];
            double rmin = s->species[a].radius_m;
            if (b >= 0 && s->species[b].radius_m < rmin) rmin = s->species[b].radius_m;
            l->delta_max = s->max_overlap_fraction * rmin;
        }
    }
}

/* Asks the kernel for huge pages on the whole 2 MiB pages inside the block,
 * before its first touch (the memset below): a large box's passes then miss
 * the TLB far less (lammps-parity at 100x N, 343,200 spheres in 300 MB: 0.86x
 * the time per step, median of 5 alternating runs). A hint on memory the
 * caller owns, not an allocation; it changes no result, and where the kernel
 * does not take it (no Linux, huge pages off, a file mapping) nothing
 * happens. */
static void advise_huge_pages(void *mem, size_t bytes)
{
#ifdef MADV_HUGEPAGE
    const uintptr_t page = VL_HUGE_PAGE_BYTES;
    const uintptr_t b = ((uintptr_t)mem + page - 1) & ~(page - 1);
    const uintptr_t e = ((uintptr_t)mem + bytes) & ~(page - 1);
    if (e > b) (void)madvise((void *)b, e - b, MADV_HUGEPAGE);
#else
    (void)mem;
    (void)bytes;
#endif
}

vl_world *vl_world_init(void *mem, size_t bytes, const vl_scene *s, vl_status *st)
{
    vl_status local;
    if (!st) st = &local;
    char msg[VL_MSG_LEN];
    if (vl_scene_check(s, msg, sizeof msg) != VL_OK) {
        *st = status_of(VL_ERR_INPUT, "%s", msg);
        return NULL;
    }
    size_t need = vl__layout(NULL, s, NULL);
    if (!mem || bytes < need || ((uintptr_t)mem % VL_WORLD_ALIGN) != 0) {
        char what[96];
        snprintf(what, sizeof what, "need %zu bytes aligned to %d, got %zu", need, VL_WORLD_ALIGN,
                 bytes);
        *st = status_of(VL_ERR_MEMORY, "memory block: %s", what);
        return NULL;
    }
    advise_huge_pages(mem, need);
    memset(mem, 0, need);
    vl_world *w = mem;
    w->magic = VL_WORLD_MAGIC;
    w->bytes = need;
    w->scene = *s;
    w->scene_hash = vl_scene_hash(s);
    vl__layout(w, s, mem);
    w->n_species = s->n_species;
    w->dt = vl_scene_dt(s);
    w->lx = s->lx_m;
    w->ly = s->ly_m;
    w->gap = s->gap_m;
    w->gravity = s->gravity_m_s2;
    w->skin = vl_scene_skin(s);
    w->cell_wx = w->lx / w->ncx;
    w->cell_wy = w->ly / w->ncy;
    double rmin = INFINITY;
    for (int k = 0; k < s->n_species; k++) {
        w->species_radius[k] = s->species[k].radius_m;
        w->species_mass[k] = s->species[k].density_kg_m3 * vl_sphere_volume(s->species[k].radius_m);
        w->species_inv_inertia[k] = 1.0 / (0.4 * w->species_mass[k] * s->species[k].radius_m *
                                           s->species[k].radius_m);
        if (s->species[k].radius_m < rmin) rmin = s->species[k].radius_m;
    }
    /* no sphere may move further in one step than the overlap the health
     * check allows, or a contact can be stepped over */
    w->step_limit = s->max_overlap_fraction * rmin;
    w->param[VL_PARAM_FRICTION] = s->friction;
    w->param[VL_PARAM_FRICTION_WALL] = s->friction_wall;
    w->param[VL_PARAM_DRAG_FORCE] = s->measure.drag_force_N;
    vl__drive_init(w, s->gamma, s->frequency_Hz);
    set_laws(w);
    w->kernel = -1; /* chosen by forces.c on first use */
    vl__rng_seed(w->rng, s->seed);
    w->counters.pair_capacity = w->pair_cap;
    vl_arrays *a = &w->a;
    if (place(w, st) != VL_OK) return NULL;
    for (size_t i = 0; i < w->n; i++) {
        int k = a->species[i];
        double m = w->species_mass[k];
        a->id[i] = (uint32_t)i;
        a->mass[i] = m;
        a->inv_mass[i] = 1.0 / m;
        /* as kick_open forms h (1/m) f_z from the force the reset writes */
        a->free_dvz[i] = (0.5 * w->dt * a->inv_mass[i]) * (-a->mass[i] * w->gravity);
        if (s->initial_speed_m_s > 0.0) {
            double sd = s->initial_speed_m_s / sqrt(3.0); /* per component */
            a->vx[i] = canonical_zero(sd * vl__rng_normal(w->rng));
            a->vy[i] = canonical_zero(sd * vl__rng_normal(w->rng));
            a->vz[i] = canonical_zero(sd * vl__rng_normal(w->rng));
        }
    }
    w->drag_id_base = UINT32_MAX;
    for (size_t i = 0; i < w->n; i++)
        if (a->species[i] == 0 && a->id[i] < w->drag_id_base) w->drag_id_base = a->id[i];
    vl__obs_init(w);
#ifdef _OPENMP
    if (s->threads > 1) { /* the runtime's thread pool is made now, not in the first step
                             (a region with a barrier: an empty one is optimised away) */
#pragma omp parallel num_threads(s->threads)
        {
#pragma omp barrier
        }
    }
#endif
    memset(a->contact_mark, VL_MARK_FORCES, w->n); /* every sphere: gravity alone before the first forces */
    vl__forces_reset(w, 0, w->n);
    w->need_rebuild = true;
    vl__rebuild(w);
    vl_code c = vl__forces(w);
    if (c != VL_OK) {
        *st = w->status;
        return NULL;
    }
    memset(st, 0, sizeof *st);
    st->particle = st->other = -1;
    return w;
}

void vl_world_destroy(vl_world *w)
{
    if (w) w->magic = 0;
}

/* -------------------------------------------------------------------- step */

/* The loops over spheres take their arrays as restrict parameters: that is
 * what lets the compiler vectorise them (restrict on locals is not used). */

/* The species' inverse inertias, copied into locals (the loops then select
 * between values, which gcc 12 vectorises, where a table lookup it does not). */
typedef struct inv_by_species {
    double t[VL_MAX_SPECIES];
} inv_by_species;

static inv_by_species inertia_table(const vl_world *w)
{
    inv_by_species t;
    memcpy(t.t, w->species_inv_inertia, sizeof t.t);
    return t;
}

/* The inverse mass of sphere i from inv, or, inv NULL, its species'
 * inverse inertia from tab (the inertia is not kept per sphere). */
static inline __attribute__((always_inline)) double
inverse_of(const double *restrict inv, const uint8_t *restrict species, inv_by_species tab,
           size_t i)
{
    if (inv) return inv[i];
    const int k = species[i];
    return k == 0 ? tab.t[0] : k == 1 ? tab.t[1] : k == 2 ? tab.t[2] : tab.t[3];
}

/* v += (dt/2) f / m over one set of three components. */
static void kick3(size_t n, double h, double *restrict vx, double *restrict vy,
                  double *restrict vz, const double *restrict fx, const double *restrict fy,
                  const double *restrict fz, const double *restrict inv_m,
                  const uint8_t *restrict species, inv_by_species tab)
{
    for (size_t i = 0; i < n; i++) {
        double s = h * inverse_of(inv_m, species, tab, i);
        vx[i] += s * fx[i];
        vy[i] += s * fy[i];
        vz[i] += s * fz[i];
    }
}

/* Half kick of velocities (and spins) of spheres [b, e) by the current forces. */
static void kick_range(vl_world *w, bool spin, size_t b, size_t e)
{
    vl_arrays *a = &w->a;
    const double h = 0.5 * w->dt;
    kick3(e - b, h, a->vx + b, a->vy + b, a->vz + b, a->fx + b, a->fy + b, a->fz + b,
          a->inv_mass + b, a->species + b, inertia_table(w));
    if (spin)
        kick3(e - b, h, a->wx + b, a->wy + b, a->wz + b, a->tx + b, a->ty + b, a->tz + b, NULL,
              a->species + b, inertia_table(w));
}

static void kick(vl_world *w, bool spin) { kick_range(w, spin, 0, w->n); }

/* One component's opening half kick v + s f, after the previous step's
 * closing one when `closing` (the same two roundings as two passes, so the
 * same bits). */
static inline __attribute__((always_inline)) double
kick_open(double v, double s, double f, const bool closing)
{
    if (closing) v += s * f;
    return v + s * f;
}

/* The opening half kick of three components (kick_open) and,
 * given p, the prediction p = v(t+dt/2) + dt/2 a(t) of v(t+dt) from the same
 * forces. */
static inline __attribute__((always_inline)) void
kick3_open(size_t n, double h, double *restrict vx, double *restrict vy, double *restrict vz,
           const double *restrict fx, const double *restrict fy, const double *restrict fz,
           const double *restrict inv_m, const uint8_t *restrict species, inv_by_species tab,
           double *restrict px, double *restrict py, double *restrict pz, const bool closing,
           const bool predict)
{
    for (size_t i = 0; i < n; i++) {
        double s = h * inverse_of(inv_m, species, tab, i);
        double ux = kick_open(vx[i], s, fx[i], closing), uy = kick_open(vy[i], s, fy[i], closing),
               uz = kick_open(vz[i], s, fz[i], closing);
        vx[i] = ux; vy[i] = uy; vz[i] = uz;
        if (predict) { px[i] = ux + s * fx[i]; py[i] = uy + s * fy[i]; pz[i] = uz + s * fz[i]; }
    }
}

static void kick3_any(size_t n, double h, double *vx, double *vy, double *vz, const double *fx,
                      const double *fy, const double *fz, const double *inv_m,
                      const uint8_t *species, inv_by_species tab, double *px, double *py,
                      double *pz, bool closing)
{
#define OPEN(c, p) kick3_open(n, h, vx, vy, vz, fx, fy, fz, inv_m, species, tab, px, py, pz, c, p)
    if (px) {
        if (closing) OPEN(true, true);
        else OPEN(false, true);
    } else {
        if (closing) OPEN(true, false);
        else OPEN(false, false);
    }
#undef OPEN
}

/* Velocities and spins in one loop (the same arithmetic as two kick3_open
 * without prediction): one sweep of memory instead of two where the arrays
 * do not fit in cache (lammps-parity at 100x N: 4 % faster). With the
 * predictions too, a loop over 22 arrays is slower than two over 10. */
static inline __attribute__((always_inline)) void
kick6_open(size_t n, double h, double *restrict vx, double *restrict vy, double *restrict vz,
           const double *restrict fx, const double *restrict fy, const double *restrict fz,
           const double *restrict inv_m, double *restrict wx, double *restrict wy,
           double *restrict wz, const double *restrict tx, const double *restrict ty,
           const double *restrict tz, const uint8_t *restrict species, inv_by_species inv_i,
           const bool closing)
{
    for (size_t i = 0; i < n; i++) {
        const double s = h * inv_m[i], q = h * inverse_of(NULL, species, inv_i, i);
        vx[i] = kick_open(vx[i], s, fx[i], closing);
        vy[i] = kick_open(vy[i], s, fy[i], closing);
        vz[i] = kick_open(vz[i], s, fz[i], closing);
        wx[i] = kick_open(wx[i], q, tx[i], closing);
        wy[i] = kick_open(wy[i], q, ty[i], closing);
        wz[i] = kick_open(wz[i], q, tz[i], closing);
    }
}

/* The drift's flags (drift3, kick_drift_free). */
enum { DRIFT_FAST = 1, DRIFT_MOVED = 2, DRIFT_OVER = 4 };

/* Drift by dt. Returns DRIFT_FAST: some move above the health limit (or
 * NaN); DRIFT_MOVED: some displacement since the last rebuild above half the
 * skin; DRIFT_OVER: some move above the move bound (bound2 its square). */
static int drift3(size_t n, double dt, double lim2, double half_skin2, double bound2,
                  double *restrict x, double *restrict y, double *restrict z,
                  const double *restrict vx, const double *restrict vy,
                  const double *restrict vz, const double *restrict x0,
                  const double *restrict y0, const double *restrict z0)
{
    /* flags kept as selects between doubles: that form vectorises (gcc 12
     * leaves an integer OR scalar) and, unlike a count, carries no chain of
     * in-order floating-point additions from one sphere to the next */
    double fast = 0.0, moved = 0.0, over = 0.0;
    for (size_t i = 0; i < n; i++) {
        double dx = dt * vx[i], dy = dt * vy[i], dz = dt * vz[i];
        const double d2 = dx * dx + dy * dy + dz * dz;
        fast = d2 <= lim2 ? fast : 1.0; /* NaN counts too */
        over = d2 <= bound2 ? over : 1.0;
        double nx = x[i] + dx, ny = y[i] + dy, nz = z[i] + dz;
        x[i] = nx;
        y[i] = ny;
        z[i] = nz;
        double ex = nx - x0[i], ey = ny - y0[i], ez = nz - z0[i];
        moved = ex * ex + ey * ey + ez * ez > half_skin2 ? 1.0 : moved;
    }
    return (fast != 0.0 ? DRIFT_FAST : 0) | (moved != 0.0 ? DRIFT_MOVED : 0) |
           (over != 0.0 ? DRIFT_OVER : 0);
}

/* Kick and drift of spheres that the last force pass left with gravity
 * alone (unmarked): f = (0, 0, fz) and no torque, so the kicks add +0 to
 * vx, vy and the spin, which leaves them as they are (no velocity or spin is
 * ever -0: see canonical_zero), and only vz moves. With predictions (px, not
 * NULL), p = v + (h/m) f is vx, vy and vz + (h/m) fz, and the predicted spin
 * is the spin already (VL_MARK_STALE). The same arithmetic as
 * kick6_open/kick3_open then drift3 for those spheres, so the same bits,
 * from about half the memory traffic: f, the torque, the spin and the
 * inverse inertia are not read, and vx, vy, the spin not written. This is
 * one such sphere's (for kick_drift_free and kick_drift_untested); it
 * returns the square of its move [m^2]. No restrict here: on an inlined
 * helper's parameters it stops gcc 12 vectorising the callers' loops (their
 * own restrict pointers say the arrays do not overlap). */
static inline __attribute__((always_inline)) double
free_kick_drift(size_t i, double dt, double *x, double *y, double *z, const double *vx,
                const double *vy, double *vz, const double *dvz, double *px, double *py,
                double *pz, const bool closing, const bool predict)
{
    double uz = vz[i];
    if (closing) uz += dvz[i];
    uz += dvz[i];
    vz[i] = uz;
    if (predict) { px[i] = vx[i]; py[i] = vy[i]; pz[i] = uz + dvz[i]; }
    const double dx = dt * vx[i], dy = dt * vy[i], dz = dt * uz;
    x[i] += dx;
    y[i] += dy;
    z[i] += dz;
    return dx * dx + dy * dy + dz * dz;
}

/* free_kick_drift over n spheres, with drift3's speed and displacement tests. */
static inline __attribute__((always_inline)) int
kick_drift_free(size_t n, double dt, double lim2, double half_skin2, double *restrict x,
                double *restrict y, double *restrict z, const double *restrict vx,
                const double *restrict vy, double *restrict vz, const double *restrict dvz,
                double *restrict px, double *restrict py, double *restrict pz,
                const double *restrict x0, const double *restrict y0,
                const double *restrict z0, const bool closing, const bool predict)
{
    double fast = 0.0, moved = 0.0; /* as in drift3 */
    for (size_t i = 0; i < n; i++) {
        const double d2 = free_kick_drift(i, dt, x, y, z, vx, vy, vz, dvz, px, py, pz, closing,
                                          predict);
        fast = d2 <= lim2 ? fast : 1.0;
        double ex = x[i] - x0[i], ey = y[i] - y0[i], ez = z[i] - z0[i];
        moved = ex * ex + ey * ey + ez * ez > half_skin2 ? 1.0 : moved;
    }
    return (fast != 0.0 ? DRIFT_FAST : 0) | (moved != 0.0 ? DRIFT_MOVED : 0);
}

/* The displacement test alone, for n spheres already drifted. */
static int displaced(size_t n, double half_skin2, const double *x, const double *y,
                     const double *z, const double *x0, const double *y0, const double *z0)
{
    double moved = 0.0;
    for (size_t i = 0; i < n; i++) {
        double ex = x[i] - x0[i], ey = y[i] - y0[i], ez = z[i] - z0[i];
        moved = ex * ex + ey * ey + ez * ez > half_skin2 ? 1.0 : moved;
    }
    return moved != 0.0 ? DRIFT_MOVED : 0;
}

/* Spheres per block of the free-sphere test: one cache line of doubles, and
 * one 8-byte word of contact_mark; also the blocks of move_over. */
#define FREE_BLOCK 8
_Static_assert(FREE_BLOCK == VL_PLATE_BLOCK, "move_over is kept per plate block");

/* True when none of the FREE_BLOCK spheres from `mark` is marked. */
static inline bool block_free(const uint8_t *mark)
{
    uint64_t word;
    memcpy(&word, mark, sizeof word);
    return word == 0;
}

static int kick_drift_full(vl_world *w, bool spin, bool closing, size_t b, size_t e);

/* kick_drift_free over the unmarked spheres [i, j), the variant's flags made
 * constants. */
static int free_run(vl_world *w, size_t i, size_t j, bool closing)
{
    vl_arrays *a = &w->a;
    const bool pred = a->px != NULL;
    const double lim2 = w->step_limit * w->step_limit, half_skin2 = 0.25 * w->skin * w->skin;
#define FREE(closing, predict)                                                                 \
    kick_drift_free(j - i, w->dt, lim2, half_skin2, a->x + i, a->y + i, a->z + i, a->vx + i,    \
                    a->vy + i, a->vz + i, a->free_dvz + i, pred ? a->px + i : NULL,             \
                    pred ? a->py + i : NULL, pred ? a->pz + i : NULL, a->x0 + i, a->y0 + i,     \
                    a->z0 + i, closing, predict)
    if (pred) return closing ? FREE(true, true) : FREE(false, true);
    return closing ? FREE(true, false) : FREE(false, false);
#undef FREE
}

/* kick_drift_free without the displacement test, block by block from x (a
 * block start), for at most nblk blocks: it stops before a block already
 * marked in `over`, or after one that moved more than the bound in this step
 * (*hit; drifted, and its test is the caller's). Returns the blocks drifted. */
static inline __attribute__((always_inline)) size_t
kick_drift_untested(size_t nblk, double dt, double lim2, double bound2, double *restrict x,
                    double *restrict y, double *restrict z, const double *restrict vx,
                    const double *restrict vy, double *restrict vz,
                    const double *restrict dvz, double *restrict px, double *restrict py,
                    double *restrict pz, const uint8_t *restrict over, int *flags, bool *hit,
                    const bool closing, const bool predict)
{
    double fast = 0.0, o = 0.0;
    size_t b = 0;
    while (b < nblk && !over[b]) {
        for (size_t k = 0; k < FREE_BLOCK; k++) {
            const double d2 = free_kick_drift(b * FREE_BLOCK + k, dt, x, y, z, vx, vy, vz, dvz,
                                              px, py, pz, closing, predict);
            fast = d2 <= lim2 ? fast : 1.0;
            o = d2 <= bound2 ? o : 1.0;
        }
        b++;
        if (o != 0.0) break;
    }
    *hit = o != 0.0;
    if (fast != 0.0) *flags |= DRIFT_FAST;
    return b;
}

/* Unmarked blocks [i, j) (from a multiple of FREE_BLOCK) in the first
 * bound_steps steps after a rebuild: a block none of whose moves since has
 * been above move_bound skips the displacement test, which cannot fire (see
 * set_move_bound, neighbour.c), and so does not read x0 (a quarter of the
 * free sphere's traffic); a block moving more than that in this step takes
 * the test after all, and every step until the next rebuild. Same flags,
 * so the same rebuilds and bits, as the test everywhere. */
static int free_run_bounded(vl_world *w, size_t i, size_t j, bool closing)
{
    vl_arrays *a = &w->a;
    uint8_t *over = a->move_over;
    const bool pred = a->px != NULL;
    const double dt = w->dt, lim2 = w->step_limit * w->step_limit,
                 half_skin2 = 0.25 * w->skin * w->skin, bound2 = w->move_bound * w->move_bound;
    int flags = 0;
    while (i < j) {
        bool hit = false;
#define UNTESTED(closing, predict)                                                            \
    kick_drift_untested((j - i) / FREE_BLOCK, dt, lim2, bound2, a->x + i, a->y + i, a->z + i,  \
                        a->vx + i, a->vy + i, a->vz + i, a->free_dvz + i,                      \
                        pred ? a->px + i : NULL, pred ? a->py + i : NULL,                      \
                        pred ? a->pz + i : NULL, over + i / FREE_BLOCK, &flags, &hit, closing, \
                        predict)
        size_t done;
        if (pred) done = closing ? UNTESTED(true, true) : UNTESTED(false, true);
        else done = closing ? UNTESTED(true, false) : UNTESTED(false, false);
#undef UNTESTED
        i += done * FREE_BLOCK;
        if (hit) {
            const size_t k = i - FREE_BLOCK;
            over[k / FREE_BLOCK] = 1;
            flags |= displaced(FREE_BLOCK, half_skin2, a->x + k, a->y + k, a->z + k, a->x0 + k,
                               a->y0 + k, a->z0 + k);
        }
        size_t m = i;
        while (m < j && over[m / FREE_BLOCK]) m += FREE_BLOCK;
        if (m > i) flags |= free_run(w, i, m, closing);
        i = m;
    }
    return flags;
}

/* Opening half kick (with `closing`, also the previous step's closing half
 * kick) and drift by dt of spheres [b, e) (b a multiple of FREE_BLOCK), then
 * the marked ones' forces reset (vl__forces_reset) while they are in cache.
 * Returns drift3's DRIFT_FAST and DRIFT_MOVED. Runs of unmarked blocks take
 * kick_drift_free (in a dilute layer almost all of them: lammps-parity has 1 %
 * of its blocks marked); they have nothing to reset. */
static int kick_drift_range(vl_world *w, bool spin, bool closing, size_t b, size_t e)
{
    vl_arrays *a = &w->a;
    if (w->shortcuts_off) {
        const int flags = kick_drift_full(w, spin, closing, b, e);
        vl__forces_reset(w, b, e);
        return flags & ~DRIFT_OVER;
    }
    const bool bounded = w->move_bound > 0.0 && w->step - w->rebuild_step < w->bound_steps;
    int flags = 0;
    size_t i = b;
    while (i < e) {
        size_t j = i;
        while (j + FREE_BLOCK <= e && block_free(&a->contact_mark[j])) j += FREE_BLOCK;
        if (j > i) {
            flags |= bounded ? free_run_bounded(w, i, j, closing) : free_run(w, i, j, closing);
            i = j;
        }
        /* then marked blocks up to the next free one (or the end) */
        while (j < e && !(j + FREE_BLOCK <= e && block_free(&a->contact_mark[j])))
            j = j + FREE_BLOCK < e ? j + FREE_BLOCK : e;
        if (j > i) {
            const int f = kick_drift_full(w, spin, closing, i, j);
            if (bounded && (f & DRIFT_OVER))
                for (size_t k = i; k < j; k += FREE_BLOCK) a->move_over[k / FREE_BLOCK] = 1;
            flags |= f & ~DRIFT_OVER;
            vl__forces_reset(w, i, j);
            i = j;
        }
    }
    return flags;
}

/* kick_drift_range for every sphere of [b, e), marked or not. */
static int kick_drift_full(vl_world *w, bool spin, bool closing, size_t b, size_t e)
{
    vl_arrays *a = &w->a;
    const double h = 0.5 * w->dt;
    const size_t m = e - b;
    const bool pred = a->px != NULL;
    if (spin && !pred) {
#define KICK6(closing)                                                                       \
    kick6_open(m, h, a->vx + b, a->vy + b, a->vz + b, a->fx + b, a->fy + b, a->fz + b,         \
               a->inv_mass + b, a->wx + b, a->wy + b, a->wz + b, a->tx + b, a->ty + b,         \
               a->tz + b, a->species + b, inertia_table(w), closing)
        if (closing) KICK6(true);
        else KICK6(false);
#undef KICK6
    } else {
        kick3_any(m, h, a->vx + b, a->vy + b, a->vz + b, a->fx + b, a->fy + b, a->fz + b,
                  a->inv_mass + b, a->species + b, inertia_table(w), pred ? a->px + b : NULL,
                  pred ? a->py + b : NULL, pred ? a->pz + b : NULL, closing);
        if (spin)
            kick3_any(m, h, a->wx + b, a->wy + b, a->wz + b, a->tx + b, a->ty + b, a->tz + b,
                      NULL, a->species + b, inertia_table(w), pred ? a->pwx + b : NULL,
                      pred ? a->pwy + b : NULL, pred ? a->pwz + b : NULL, closing);
    }
    return drift3(m, w->dt, w->step_limit * w->step_limit, 0.25 * w->skin * w->skin,
                  w->move_bound * w->move_bound, a->x + b, a->y + b, a->z + b, a->vx + b,
                  a->vy + b, a->vz + b, a->x0 + b, a->y0 + b, a->z0 + b);
}

/* After a too-fast move: undo the drift so the state stays finite, and name
 * the fastest sphere. */
static void fail_too_fast(vl_world *w)
{
    vl_arrays *a = &w->a;
    const double dt = w->dt;
    double worst = -1.0;
    size_t wi = 0;
    for (size_t i = 0; i < w->n; i++) {
        a->x[i] -= dt * a->vx[i];
        a->y[i] -= dt * a->vy[i];
        a->z[i] -= dt * a->vz[i];
        double v2 = a->vx[i] * a->vx[i] + a->vy[i] * a->vy[i] + a->vz[i] * a->vz[i];
        if (!(v2 <= worst)) { worst = v2; wi = i; }
        if (!isfinite(a->x[i]) || !isfinite(a->y[i]) || !isfinite(a->z[i]) || !isfinite(v2)) {
            /* not recoverable: put the sphere back where the last rebuild saw it */
            a->x[i] = a->x0[i]; a->y[i] = a->y0[i]; a->z[i] = a->z0[i];
            a->vx[i] = a->vy[i] = a->vz[i] = 0.0;
        }
    }
    vl__fail_in(w, VL_PASS_DRIFT, VL_ERR_NUMERIC, wi, -1, "speed", sqrt(worst), w->step_limit / dt);
}

/* Sample when the step count is a multiple of sample_every, after warmup. */
static bool sample_due(const vl_world *w)
{
    if (w->obs_bytes == 0) return false;
    if (w->step % (uint64_t)w->scene.measure.sample_every) return false;
    return (double)w->step * w->dt >= w->scene.warmup_s;
}

/* Contact sums: every step for the energy balance, sample steps for P. */
static bool accumulate_due(const vl_world *w, bool sample)
{
    return w->scene.measure.energy || (w->scene.measure.pressure && sample);
}

static vl_code step_serial(vl_world *w, uint64_t nsteps)
{
    const bool spin = w->a.tx != NULL;
    bool pending = false; /* the closing half kick of the previous step is due */
    for (uint64_t k = 0; k < nsteps; k++) {
        int f = kick_drift_range(w, spin, pending, 0, w->n);
        pending = false;
        if (f & 1) {
            fail_too_fast(w);
            return w->status.code;
        }
        w->step++;
        if ((f & 2) || w->need_rebuild) vl__rebuild(w);
        const bool sample = sample_due(w);
        w->accumulate = accumulate_due(w, sample);
        vl_code c = vl__forces(w);
        if (c != VL_OK) {
            kick(w, spin);
            return c;
        }
        if (k + 1 == nsteps || sample) {
            kick(w, spin);
            if (sample) vl__obs_sample(w);
        } else {
            pending = true;
        }
    }
    return VL_OK;
}

/* The same step on several threads, with the same bits: every pass splits
 * the spheres into contiguous ranges; the rows' owners evaluate each pair
 * once, then every sphere collects its force in the serial order (forces.c);
 * what is serial anyway (rebuild, sampling, steps that accumulate contact
 * sums) runs on thread 0 between barriers (barriers, unlike `single`, take
 * no work-share memory from the OpenMP runtime: the step allocates nothing). */
/* A sense-reversing barrier for the threaded step: a few hundred ns where
 * the OpenMP barrier costs ~1.4 us on this kind of machine; it spins, then
 * yields the core, so an oversubscribed machine still makes progress. */
typedef struct spin_barrier {
    _Atomic int count;  /* threads arrived in this round */
    _Atomic int sense;  /* flips when a round completes */
    int n;              /* threads in the team */
} spin_barrier;

static void spin_barrier_init(spin_barrier *b, int n)
{
    atomic_store(&b->count, 0);
    atomic_store(&b->sense, 0);
    b->n = n;
}

static void spin_barrier_wait(spin_barrier *b, int *local_sense)
{
    const int want = !*local_sense;
    *local_sense = want;
    if (atomic_fetch_add(&b->count, 1) == b->n - 1) {
        atomic_store(&b->count, 0);
        atomic_store(&b->sense, want);
        return;
    }
    for (unsigned spins = 0; atomic_load(&b->sense) != want; spins++)
        if (spins > VL_SPIN_BEFORE_YIELD) sched_yield();
}

static vl_code step_threads(vl_world *w, uint64_t nsteps)
{
    const bool spin = w->a.tx != NULL;
    const int nt = w->scene.threads;
    int flags[VL_MAX_THREADS];
    uint64_t contacts[VL_MAX_THREADS];
    double worst[VL_MAX_THREADS];
    bool pending = false, stop = false, serial_forces = false, sample = false;
    spin_barrier bar;
#pragma omp parallel num_threads(nt)
    {
        const int t = omp_get_thread_num(), tn = omp_get_num_threads();
        if (t == 0) spin_barrier_init(&bar, tn);
#pragma omp barrier
        int sense = 0;
        /* ranges from multiples of FREE_BLOCK: each thread owns its blocks' move_over */
        const size_t b = w->n * (size_t)t / (size_t)tn / FREE_BLOCK * FREE_BLOCK,
                     e = t + 1 == tn ? w->n
                                     : w->n * (size_t)(t + 1) / (size_t)tn / FREE_BLOCK * FREE_BLOCK;
        for (uint64_t k = 0; k < nsteps; k++) {
            flags[t] = kick_drift_range(w, spin, pending, b, e);
            spin_barrier_wait(&bar, &sense);
            if (t == 0) {
                int f = 0;
                for (int u = 0; u < tn; u++) f |= flags[u];
                pending = false;
                if (f & 1) {
                    fail_too_fast(w);
                    stop = true;
                } else {
                    w->step++;
                    if ((f & 2) || w->need_rebuild) vl__rebuild(w);
                    sample = sample_due(w);
                    w->accumulate = accumulate_due(w, sample);
                    serial_forces = w->accumulate;
                    w->n_contact_slots = 0;
                }
            }
            spin_barrier_wait(&bar, &sense);
            if (stop) break;
            if (serial_forces) {
                if (t == 0) vl__forces(w);
            } else {
                worst[t] = 0.0;
                contacts[t] = vl__forces_rows(w, b, e, &worst[t]);
            spin_barrier_wait(&bar, &sense);
                vl__forces_collect(w, b, e);
            }
            spin_barrier_wait(&bar, &sense);
            if (t == 0) {
                if (!serial_forces) {
                    uint64_t c = 0;
                    double m = w->counters.max_overlap_ratio;
                    for (int u = 0; u < tn; u++) {
                        c += contacts[u];
                        if (worst[u] > m) m = worst[u];
                    }
                    w->counters.contacts = c;
                    w->counters.max_overlap_ratio = m;
                }
                if (w->status.code != VL_OK) {
                    kick(w, spin);
                    stop = true;
                } else if (k + 1 == nsteps || sample) {
                    kick(w, spin);
                    if (sample) vl__obs_sample(w);
                } else {
                    pending = true;
                }
            }
            spin_barrier_wait(&bar, &sense);
            if (stop) break;
        }
    }
    return w->status.code;
}

vl_code vl_world_step(vl_world *w, uint64_t nsteps)
{
    if (w->status.code != VL_OK) return w->status.code;
    if (w->scene.threads > 1 && nsteps > 1) return step_threads(w, nsteps);
    return step_serial(w, nsteps);
}

const vl_status *vl_world_status(const vl_world *w) { return &w->status; }

/* -------------------------------------------------------------- parameters */

static const char *param_names[VL_PARAM_COUNT] = { "gamma", "frequency", "friction",
                                                   "friction_wall", "drag_force" };
#ifndef VL_BUILD_FLAGS
#define VL_BUILD_FLAGS "unknown (built without the Makefile)"
#endif
const char *vl_build_flags(void) { return VL_BUILD_FLAGS; }

const char *vl_param_name(vl_param p) { return p < VL_PARAM_COUNT ? param_names[p] : "?"; }

vl_code vl_world_set_param(vl_world *w, vl_param p, double v)
{
    if (!isfinite(v)) return VL_ERR_INPUT;
    switch (p) {
    case VL_PARAM_GAMMA:
        if (v < 0.0 || v > 1e3) return VL_ERR_INPUT;
        vl__drive_set(w, v, w->param[VL_PARAM_FREQUENCY]);
        return VL_OK;
    case VL_PARAM_FREQUENCY:
        if (v <= 0.0 || v > 1e6) return VL_ERR_INPUT;
        vl__drive_set(w, w->param[VL_PARAM_GAMMA], v);
        return VL_OK;
    case VL_PARAM_FRICTION:
    case VL_PARAM_FRICTION_WALL:
        if (v < 0.0 || v > 10.0) return VL_ERR_INPUT;
        /* the kernel without friction has no spin arrays: it cannot gain friction */
        if (v > 0.0 && w->a.tx == NULL) return VL_ERR_INPUT;
        w->param[p] = v;
        set_laws(w);
        return VL_OK;
    case VL_PARAM_DRAG_FORCE:
        if (fabs(v) > 1e6) return VL_ERR_INPUT;
        w->param[p] = v;
        return VL_OK;
    default: return VL_ERR_INPUT;
    }
}

double vl_world_param(const vl_world *w, vl_param p) { return p < VL_PARAM_COUNT ? w->param[p] : NAN; }

/* --------------------------------------------------------------- accessors */

const vl_scene *vl_world_scene(const vl_world *w) { return &w->scene; }
uint64_t vl_world_steps(const vl_world *w) { return w->step; }
double vl_world_time(const vl_world *w) { return (double)w->step * w->dt; }
double vl_world_dt(const vl_world *w) { return w->dt; }
void vl_world_plates(const vl_world *w, double *z, double *vz)
{
    double zz, vv;
    vl__plate(w, w->step, &zz, &vv);
    if (z) *z = zz;
    if (vz) *vz = vv;
}

vl_particles vl_world_particles(const vl_world *w)
{
    const vl_arrays *a = &w->a;
    vl_particles p = { w->n, a->x, a->y, a->z, a->vx, a->vy, a->vz, a->wx, a->wy, a->wz,
                       a->radius, a->mass, a->species, a->id, a->image_x, a->image_y };
    return p;
}

vl_counters vl_world_counters(const vl_world *w)
{
    vl_counters c = w->counters;
    c.pairs = w->n_pairs;
    c.pair_capacity = w->pair_cap;
    return c;
}

vl_code vl_world_set_particle(vl_world *w, uint32_t id, const double p[3], const double v[3],
                              const double om[3])
{
    vl_arrays *a = &w->a;
    for (size_t i = 0; i < w->n; i++) {
        if (a->id[i] != id) continue;
        if (p) { a->x[i] = p[0]; a->y[i] = p[1]; a->z[i] = p[2]; }
        if (v) {
            a->vx[i] = canonical_zero(v[0]);
            a->vy[i] = canonical_zero(v[1]);
            a->vz[i] = canonical_zero(v[2]);
        }
        if (om) {
            a->wx[i] = canonical_zero(om[0]);
            a->wy[i] = canonical_zero(om[1]);
            a->wz[i] = canonical_zero(om[2]);
        }
        if (a->plate_xi) { /* its contacts start afresh */
            memset(&a->plate_xi[6 * i], 0, 6 * sizeof(double));
            a->plate_touch[i] = 0;
            for (size_t q = 0; q < w->n_pairs; q++)
                if (a->pair_i[q] == i || a->pair_j[q] == i) {
                    memset(&a->pair_xi[3 * q], 0, 3 * sizeof(double));
                    a->pair_flags[q] &= (uint8_t)~VL_PAIR_TOUCH;
                }
        }
        /* No second force pass at this step: it would advance every spring
         * again. This step's forces stand; the sphere's own are gravity and
         * drag alone, as for a sphere the pass finds touching nothing (and
         * its prediction is formed by the next kick); the next step's pass,
         * after a rebuild, sees the new state. */
        a->contact_mark[i] |= VL_MARK_FORCES;
        vl__forces_reset(w, i, i + 1);
        const double drag = w->param[VL_PARAM_DRAG_FORCE];
        if (drag != 0.0 && a->species[i] == 0 &&
            (int64_t)(a->id[i] - w->drag_id_base) < w->scene.measure.drag_count) {
            a->fx[i] += drag;
            a->contact_mark[i] = VL_MARK_FORCES;
        }
        w->need_rebuild = true;
        return VL_OK;
    }
    return VL_ERR_INPUT;
}

void vl_world_energy(const vl_world *w, double *ke, double *pe)
{
    const vl_arrays *a = &w->a;
    double k = 0.0, u = 0.0;
    for (size_t i = 0; i < w->n; i++) {
        double m = a->mass[i];
        k += 0.5 * m * (a->vx[i] * a->vx[i] + a->vy[i] * a->vy[i] + a->vz[i] * a->vz[i]);
        double w2 = a->wx[i] * a->wx[i] + a->wy[i] * a->wy[i] + a->wz[i] * a->wz[i];
        k += 0.5 * w2 / w->species_inv_inertia[a->species[i]];
        u += m * w->gravity * a->z[i];
    }
    if (ke) *ke = k;
    if (pe) *pe = u;
}

/* ------------------------------------------------------------ hash, snapshot */

uint64_t vl_world_hash(const vl_world *w)
{
    const vl_arrays *a = &w->a;
    const size_t n = w->n;
    uint64_t h = VL_HASH_SEED;
    h = vl_hash_bytes(h, &w->scene_hash, sizeof w->scene_hash);
    h = vl_hash_bytes(h, &w->step, sizeof w->step);
    h = vl_hash_bytes(h, w->rng, sizeof w->rng);
    h = vl_hash_bytes(h, w->param, sizeof w->param);
    h = vl_hash_bytes(h, &w->drive, sizeof w->drive);
    const double *arr[] = { a->x, a->y, a->z, a->vx, a->vy, a->vz, a->wx, a->wy, a->wz };
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++)
        h = vl_hash_bytes(h, arr[k], n * sizeof(double));
    h = vl_hash_bytes(h, a->id, n * sizeof(uint32_t));
    h = vl_hash_bytes(h, a->image_x, n * sizeof(int32_t));
    h = vl_hash_bytes(h, a->image_y, n * sizeof(int32_t));
    if (a->plate_xi) {
        h = vl_hash_bytes(h, a->plate_xi, 6 * n * sizeof(double));
        h = vl_hash_bytes(h, &w->n_pairs, sizeof w->n_pairs);
        h = vl_hash_bytes(h, a->pair_first, (n + 1) * sizeof(uint32_t));
        h = vl_hash_bytes(h, a->pair_j, w->n_pairs * sizeof(uint32_t));
        h = vl_hash_bytes(h, a->pair_xi, 3 * w->n_pairs * sizeof(double));
    }
    return vl__obs_hash(w, h);
}

/* A snapshot is a header, then the whole block with its pointers zeroed. */
typedef struct snap_header {
    uint64_t magic;
    uint32_t layout;
    uint32_t pad;
    uint64_t scene_hash;
    uint64_t bytes;
    char version[16];
} snap_header;

size_t vl_world_snapshot_size(const vl_world *w) { return sizeof(snap_header) + w->bytes; }

vl_code vl_world_snapshot(const vl_world *w, void *buf, size_t len)
{
    if (len < vl_world_snapshot_size(w)) return VL_ERR_MEMORY;
    snap_header h;
    memset(&h, 0, sizeof h);
    h.magic = VL_WORLD_MAGIC;
    h.layout = VL_LAYOUT_VERSION;
    h.scene_hash = w->scene_hash;
    h.bytes = w->bytes;
    snprintf(h.version, sizeof h.version, "%s", VL_VERSION);
    unsigned char *out = buf;
    memcpy(out, &h, sizeof h);
    memcpy(out + sizeof h, w, w->bytes);
    struct vl_world *copy = (struct vl_world *)(void *)(out + sizeof h);
    memset(&copy->a, 0, sizeof copy->a);
    return VL_OK;
}

vl_code vl_world_restore(vl_world *w, const void *buf, size_t len, vl_status *st)
{
    vl_status local;
    if (!st) st = &local;
    snap_header h;
    if (len < sizeof h) {
        *st = status_of(VL_ERR_SNAPSHOT, "snapshot: %s", "truncated header");
        return VL_ERR_SNAPSHOT;
    }
    memcpy(&h, buf, sizeof h);
    char why[VL_MSG_LEN];
    why[0] = '\0';
    if (h.magic != VL_WORLD_MAGIC)
        snprintf(why, sizeof why, "not a vlayer snapshot");
    else if (h.layout != VL_LAYOUT_VERSION || strncmp(h.version, VL_VERSION, sizeof h.version))
        snprintf(why, sizeof why, "written by version %.15s layout %u, this is version %s layout %u",
                 h.version, h.layout, VL_VERSION, VL_LAYOUT_VERSION);
    else if (h.scene_hash != w->scene_hash)
        snprintf(why, sizeof why, "of another scene (scene hash %016llx, this scene %016llx)",
                 (unsigned long long)h.scene_hash, (unsigned long long)w->scene_hash);
    else if (h.bytes != w->bytes || len != sizeof h + h.bytes)
        snprintf(why, sizeof why, "truncated or of another size (%zu bytes, expected %zu)", len,
                 sizeof h + w->bytes);
    if (why[0]) {
        *st = status_of(VL_ERR_SNAPSHOT, "snapshot refused: %s", why);
        return VL_ERR_SNAPSHOT;
    }
    vl_arrays keep = w->a;
    int threads = w->scene.threads;
    memcpy(w, (const unsigned char *)buf + sizeof h, h.bytes);
    w->a = keep;
    w->scene.threads = threads; /* same bits at any thread count */
    memset(st, 0, sizeof *st);
    st->particle = st->other = -1;
    return VL_OK;
}
