/* access.c -- what a world shows without changing it: time, plates, the
 * spheres, the counters and the mechanical energy. It calls nothing above
 * drive.c, so the observables may use it. */
#include "internal.h"

const vl_status *vl_world_status(const vl_world *w) { return &w->status; }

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

