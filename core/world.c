/* world.c -- a world's init and destroy, its run-time parameters (drive,
 * friction, drag) and moving one sphere by hand. */
#include "internal.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/mman.h>


/* v + 0.0: -0 becomes +0, every other value stays. The kicks add +0 to the
 * velocity and spin of a sphere that touches nothing, which is the identity
 * on everything but -0; a sum is -0 only when both terms are, so a state
 * that starts free of -0 stays so, and kick_drift_free may skip the +0. */
static double canonical_zero(double v) { return v + 0.0; }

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
        *st = vl__status_of(VL_ERR_INPUT, "%s", msg);
        return NULL;
    }
    size_t need = vl__layout(NULL, s, NULL);
    if (!mem || bytes < need || ((uintptr_t)mem % VL_WORLD_ALIGN) != 0) {
        char what[96];
        snprintf(what, sizeof what, "need %zu bytes aligned to %d, got %zu", need, VL_WORLD_ALIGN,
                 bytes);
        *st = vl__status_of(VL_ERR_MEMORY, "memory block: %s", what);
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
    if (vl__place(w, st) != VL_OK) return NULL;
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

/* -------------------------------------------------------------- parameters */

static const char *param_names[VL_PARAM_COUNT] = { "gamma", "frequency", "friction",
                                                   "friction_wall", "drag_force" };
#ifndef VL_BUILD_FLAGS
#define VL_BUILD_FLAGS "unknown (built without the Makefile)"
#endif
const char *vl_build_flags(void) { return VL_BUILD_FLAGS; }
const char *vl_version(void) { return VL_VERSION; }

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
        if (drag != 0.0 && vl__is_tagged(w, i, w->scene.measure.drag_count)) {
            a->fx[i] += drag;
            a->contact_mark[i] = VL_MARK_FORCES;
        }
        w->need_rebuild = true;
        return VL_OK;
    }
    return VL_ERR_INPUT;
}

