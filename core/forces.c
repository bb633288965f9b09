/* forces.c -- every force at the current positions: gravity, drag, the two
 * plates and the sphere-sphere contacts of the neighbour list.
 *
 * One kernel per (tangential model, integrator) is generated from single
 * inline bodies with compile-time flags and chosen once per world, so nothing
 * inside the pair loop branches on a scene option.
 *
 * Normal force: linear spring-dashpot F_n = k_n delta - gamma_n v_n, where
 * v_n > 0 is separation. A net attractive F_n at the end of a contact is not
 * clipped: that is the model whose restitution is exactly e (and what LAMMPS
 * gran/hooke does). Tangential: regularised Coulomb F_t = -min(g_t |v_t|,
 * mu |F_n|) t, or the Cundall-Strack spring xi with Coulomb cap.
 *
 * Time levels (velocity Verlet): positions and the spring xi are at t + dt
 * (xi advanced with the half-step tangential velocity, like x); dashpots see
 * the half-step velocity (VERLET) or the predicted v(t) + dt a(t) (PREDICT).
 *
 * Two ways through the pairs give the same bits. Serial: the half list, each
 * pair once, its force added to j as it is found and to i at the end of i's
 * row. Threaded: the rows' owners evaluate each pair once (with the same
 * arithmetic), advance its spring and put a touching pair's force in a
 * contact slot; after a barrier every sphere collects its force, first from
 * the pairs (k, i), k < i, ascending (the reverse index), then from its own
 * row, so the sums run in the serial order. */
#include "internal.h"

#include <float.h>
#include <math.h>
#include <string.h>

enum { FRIC_NONE = 0, FRIC_COULOMB = 1, FRIC_HISTORY = 2 };

#define ALWAYS_INLINE static inline __attribute__((always_inline))

/* Coulomb cap of a tangential force (ft) given the normal force magnitude. */
ALWAYS_INLINE bool cap_tangential(double ft[3], double mu_fn)
{
    double f2 = ft[0] * ft[0] + ft[1] * ft[1] + ft[2] * ft[2];
    if (f2 <= mu_fn * mu_fn) return false;
    double s = mu_fn / sqrt(f2);
    ft[0] *= s; ft[1] *= s; ft[2] *= s;
    return true;
}

/* Velocity sources of a kernel: the dashpots' (half-step or predicted). */
typedef struct vsrc {
    const double *vx, *vy, *vz, *wx, *wy, *wz;
} vsrc;

ALWAYS_INLINE vsrc damping_velocities(const vl_arrays *a, const int FRIC, const bool PRED)
{
    vsrc v;
    v.vx = PRED ? a->px : a->vx;
    v.vy = PRED ? a->py : a->vy;
    v.vz = PRED ? a->pz : a->vz;
    v.wx = FRIC == FRIC_NONE ? NULL : (PRED ? a->pwx : a->wx);
    v.wy = FRIC == FRIC_NONE ? NULL : (PRED ? a->pwy : a->wy);
    v.wz = FRIC == FRIC_NONE ? NULL : (PRED ? a->pwz : a->wz);
    return v;
}

/* Weight of the damping in a step whose overlap is delta > 0, given the
 * overlap one step back and one step ahead (extrapolated): the step's force
 * stands for its time cell [t - dt/2, t + dt/2]; a first step also stands for
 * the part of the previous cell after the contact began, a last step for the
 * part of the next cell before it ends (times by linear interpolation). */
ALWAYS_INLINE double edge_weight(double delta, double d_prev, double d_next)
{
    double before = d_prev <= 0.0 ? delta / (delta - d_prev) : 0.5;
    double after = d_next <= 0.0 ? delta / (delta - d_next) : 0.5;
    return before + after;
}

/* ------------------------------------------------------------------ plates */

/* Plates: bottom at zb moving at vzb, top at zb + gap. nz is the plate normal
 * into the layer, rz the contact point's z offset from the centre. */
ALWAYS_INLINE void plate_contact(vl_world *w, size_t i, int plate, double delta, double zb_v,
                                 double zb_prev, const vsrc *vd, const int FRIC, const bool EDGE,
                                 const bool acc, double acc_out[1])
{
    vl_arrays *a = &w->a;
    const vl_law *l = &w->wall[a->species[i]];
    const double nz = plate == VL_PLATE_BOTTOM ? 1.0 : -1.0;
    const double r = w->species_radius[a->species[i]];
    if (delta > l->delta_max)
        vl__fail_in(w, VL_PASS_PLATES, VL_ERR_NUMERIC, i, -1, "plate overlap", delta,
                    l->delta_max);
    double vn = nz * (vd->vz[i] - zb_v); /* > 0: moving away from the plate */
    double edge = 1.0;
    if (EDGE) { /* the plate one step back, the sphere from its half-step velocity */
        double z_prev = a->z[i] - w->dt * a->vz[i];
        double d_prev = plate == VL_PLATE_BOTTOM ? r - (z_prev - zb_prev)
                                                 : r - (zb_prev + w->gap - z_prev);
        edge = edge_weight(delta, d_prev, delta - w->dt * vn);
    }
    double fn = l->k_n * delta - edge * l->gamma_n * vn;
    double ft[3] = { 0.0, 0.0, 0.0 };
    double vt[2] = { 0.0, 0.0 };
    if (FRIC != FRIC_NONE) {
        const double rz = -nz * r; /* contact point below (bottom) or above (top) */
        vt[0] = vd->vx[i] + vd->wy[i] * rz;
        vt[1] = vd->vy[i] - vd->wx[i] * rz;
        const double gt = edge * l->gamma_t;
        if (FRIC == FRIC_COULOMB) {
            ft[0] = -gt * vt[0];
            ft[1] = -gt * vt[1];
            cap_tangential(ft, l->mu * fabs(fn));
        } else {
            double *xi = &a->plate_xi[6 * i + 3 * plate];
            a->plate_touch[i] |= (uint8_t)(1u << plate);
            /* the spring advances with the half-step velocity, like x */
            double vhx = a->vx[i] + a->wy[i] * rz, vhy = a->vy[i] - a->wx[i] * rz;
            xi[0] += vhx * w->dt;
            xi[1] += vhy * w->dt;
            ft[0] = -l->k_t * xi[0] - gt * vt[0];
            ft[1] = -l->k_t * xi[1] - gt * vt[1];
            if (cap_tangential(ft, l->mu * fabs(fn)) && l->k_t > 0.0) {
                xi[0] = -(ft[0] + gt * vt[0]) / l->k_t;
                xi[1] = -(ft[1] + gt * vt[1]) / l->k_t;
            }
        }
        a->fx[i] += ft[0];
        a->fy[i] += ft[1];
        a->tx[i] += -rz * ft[1];
        a->ty[i] += rz * ft[0];
    }
    a->fz[i] += nz * fn;
    if (acc) { /* elastic energy; the work is summed after the step (observe.c) */
        acc_out[0] += 0.5 * l->k_n * delta * delta;
        if (FRIC == FRIC_HISTORY) {
            const double *xi = &a->plate_xi[6 * i + 3 * plate];
            acc_out[0] += 0.5 * l->k_t * (xi[0] * xi[0] + xi[1] * xi[1]);
        }
    }
}

#define PLATE_BLOCK VL_PLATE_BLOCK

/* With history: some of the PLATE_BLOCK spheres from i holds a plate spring
 * (the block cannot be skipped: the spring must be cleared or advanced). */
ALWAYS_INLINE bool plate_springs(const vl_arrays *a, size_t i, const int FRIC)
{
    if (FRIC != FRIC_HISTORY) return false;
    uint64_t word;
    memcpy(&word, &a->plate_touch[i], sizeof word);
    return word != 0;
}

/* True when block k (slots k PLATE_BLOCK ...) is, by its bounds at the last
 * rebuild, more than half the skin (every sphere's largest move since)
 * from both plates: no z read. */
ALWAYS_INLINE bool plates_far(const vl_arrays *a, size_t k, double zb, double zt, double margin)
{
    return a->plate_lo[k] - zb > margin && zt - a->plate_hi[k] > margin;
}

/* True when none of the PLATE_BLOCK spheres from i can touch a plate (every
 * centre at least the largest radius from both; then r - (z - zb) <= 0
 * exactly, as the contact test computes it). A NaN z fails the test and
 * takes the full path. */
ALWAYS_INLINE bool plates_clear(const vl_arrays *a, size_t i, double zb, double zt,
                                const double r_of[2])
{
    const double *z = a->z + i;
    const uint8_t *sp = a->species + i;
    long clear = 1;
    for (int k = 0; k < PLATE_BLOCK; k++) {
        const double r = sp[k] ? r_of[1] : r_of[0];
        clear &= (z[k] - zb >= r) & (zt - z[k] >= r);
    }
    return clear;
}

/* Gravity, drag and plates for spheres [b, e): sets f and the torque. */
ALWAYS_INLINE void body_plates(vl_world *w, size_t b, size_t e, const int FRIC, const bool PRED,
                               const bool EDGE, const bool acc)
{
    vl_arrays *a = &w->a;
    const vsrc vd = damping_velocities(a, FRIC, PRED);
    double zb, vzb, zb_prev = 0.0, vzb_prev;
    vl__plate(w, w->step, &zb, &vzb);
    if (EDGE) vl__plate(w, w->step - 1, &zb_prev, &vzb_prev);
    const double zt = zb + w->gap;
    const double drag = w->param[VL_PARAM_DRAG_FORCE];
    const int64_t ndrag = drag != 0.0 ? w->scene.measure.drag_count : 0;
    double sums[1] = { 0.0 }; /* elastic [J] */
    /* energy balance: gravity + drag + plates per sphere, for the work sums
     * at full-step velocities after the forces (vl__obs_power) */
    double *body = acc ? vl__obs_body(w) : NULL;
    /* blocks of spheres that can touch no plate and hold no plate spring are
       skipped whole, from a test on z alone (only without drag and energy
       sums, which visit every sphere) */
    const bool skip = !acc && ndrag == 0 && !w->shortcuts_off;
    /* the test's radius of species 0 and of the others (exact for two species,
       the largest for more) */
    double r_of[2] = { w->species_radius[0], 0.0 };
    for (int k = 1; k < w->n_species; k++)
        if (w->species_radius[k] > r_of[1]) r_of[1] = w->species_radius[k];
    if (w->n_species > 2 && r_of[0] < r_of[1]) r_of[0] = r_of[1];
    /* plates_far's margin: half the skin, and the rounding of z0 - r and of
       the differences, at most a few ulps of the plates' |z| (a sphere that
       far outside the plates is not skipped: its bound is below zb) */
    const double r_max = r_of[0] > r_of[1] ? r_of[0] : r_of[1];
    const double margin = 0.5 * w->skin * (1.0 + VL_PLATE_BOUND_SLACK) +
                          VL_PLATE_BOUND_ULPS * DBL_EPSILON * (fabs(zb) + fabs(zt) + r_max);
    size_t full_until = b; /* the block test failed: spheres before this go one by one */
    for (size_t i = b; i < e; i++) {
        if (skip && i >= full_until && i % PLATE_BLOCK == 0 && i + PLATE_BLOCK <= e) {
            if (!plate_springs(a, i, FRIC) && (plates_far(a, i / PLATE_BLOCK, zb, zt, margin) ||
                                                plates_clear(a, i, zb, zt, r_of))) {
                i += PLATE_BLOCK - 1;
                continue;
            }
            full_until = i + PLATE_BLOCK;
        }
        /* f and the torque hold gravity alone here (vl__forces_reset) */
        const double z = a->z[i], r = w->species_radius[a->species[i]];
        const double db = r - (z - zb), dt_ = r - (zt - z);
        if (db > 0.0 || dt_ > 0.0) /* j's owner may mark it at the same time: both write 1 */
            __atomic_store_n(&a->contact_mark[i], VL_MARK_FORCES, __ATOMIC_RELAXED);
        if (db > 0.0) {
            if (!(z > zb))
                vl__fail_in(w, VL_PASS_PLATES, VL_ERR_ESCAPE, i, -1, "z below the bottom plate", z,
                            zb);
            plate_contact(w, i, VL_PLATE_BOTTOM, db, vzb, zb_prev, &vd, FRIC, EDGE, acc, sums);
        } else if (FRIC == FRIC_HISTORY && (a->plate_touch[i] & 1u)) {
            double *xi = &a->plate_xi[6 * i];
            xi[0] = xi[1] = xi[2] = 0.0;
            a->plate_touch[i] &= (uint8_t)~1u;
        }
        if (dt_ > 0.0) {
            if (!(z < zt))
                vl__fail_in(w, VL_PASS_PLATES, VL_ERR_ESCAPE, i, -1, "z above the top plate", z,
                            zt);
            plate_contact(w, i, VL_PLATE_TOP, dt_, vzb, zb_prev, &vd, FRIC, EDGE, acc, sums);
        } else if (FRIC == FRIC_HISTORY && (a->plate_touch[i] & 2u)) {
            double *xi = &a->plate_xi[6 * i + 3];
            xi[0] = xi[1] = xi[2] = 0.0;
            a->plate_touch[i] &= (uint8_t)~2u;
        }
        if (vl__is_tagged(w, i, ndrag)) {
            a->fx[i] += drag;
            __atomic_store_n(&a->contact_mark[i], VL_MARK_FORCES, __ATOMIC_RELAXED);
        }
        if (acc && body) {
            double *bo = body + 6 * i;
            bo[0] = a->fx[i]; bo[1] = a->fy[i]; bo[2] = a->fz[i];
            if (FRIC != FRIC_NONE) { bo[3] = a->tx[i]; bo[4] = a->ty[i]; bo[5] = a->tz[i]; }
        }
    }
    if (acc) w->elastic_J += sums[0]; /* only on serial steps: see vl__forces */
}

/* ------------------------------------------------------------------- pairs */

/* One pair (i, j), i < j, list entry p: the force on j (on i: minus it), the
 * vector c = n x F_t (torque on each sphere s: -r_s c), and, for history,
 * the spring after this step in xi_new. Returns false when not touching. */
typedef struct pair_out {
    double f[3], c[3];
    double xi_new[3];
    double fn, vn, vt[3], ft[3], delta, dx, dy;
    const vl_law *law;
} pair_out;

ALWAYS_INLINE bool pair_eval(const vl_world *w, size_t i, uint32_t j, uint32_t p, const vsrc *vd,
                             const int FRIC, const bool PRED, const bool EDGE, pair_out *o)
{
    const vl_arrays *a = &w->a;
    const int flags = a->pair_flags[p], shift_x = (flags & 3) - 1, shift_y = ((flags >> 2) & 3) - 1;
    const double dx = (a->x[j] - a->x[i]) + (double)shift_x * w->lx;
    const double dy = (a->y[j] - a->y[i]) + (double)shift_y * w->ly;
    const double dz = a->z[j] - a->z[i];
    /* radii by species: one byte per sphere to fetch, not eight (the pass is
     * mostly this distance test, and memory-bound in large boxes) */
    const int si = a->species[i], sj = a->species[j];
    const double ri = w->species_radius[si], rj = w->species_radius[sj], rsum = ri + rj;
    const double r2 = dx * dx + dy * dy + dz * dz;
    if (r2 >= rsum * rsum) return false;
    const vl_law *l = &w->law[si][sj];
    const double r = sqrt(r2), inv_r = 1.0 / r;
    const double nx = dx * inv_r, ny = dy * inv_r, nz = dz * inv_r;
    const double delta = rsum - r;
    /* relative velocity of j with respect to i */
    const double vrx = vd->vx[j] - vd->vx[i], vry = vd->vy[j] - vd->vy[i],
                 vrz = vd->vz[j] - vd->vz[i];
    const double vn = vrx * nx + vry * ny + vrz * nz; /* > 0: separating */
    double edge = 1.0;
    if (EDGE) { /* the separation one step back, from the half-step velocities */
        const double dt = w->dt;
        const double qx = dx - dt * (a->vx[j] - a->vx[i]), qy = dy - dt * (a->vy[j] - a->vy[i]),
                     qz = dz - dt * (a->vz[j] - a->vz[i]);
        const double q2 = qx * qx + qy * qy + qz * qz;
        const double d_prev = q2 >= rsum * rsum ? rsum - sqrt(q2) : delta;
        edge = edge_weight(delta, d_prev, delta - dt * vn);
    }
    const double fn = l->k_n * delta - edge * l->gamma_n * vn; /* on j, along n */
    o->f[0] = fn * nx; o->f[1] = fn * ny; o->f[2] = fn * nz;
    o->fn = fn; o->vn = vn; o->delta = delta; o->dx = dx; o->dy = dy; o->law = l;
    if (FRIC != FRIC_NONE) {
        double *ft = o->ft, *vt = o->vt;
        /* contact-point velocity: v_r - (r_i w_i + r_j w_j) x n */
        const double sx = ri * vd->wx[i] + rj * vd->wx[j], sy = ri * vd->wy[i] + rj * vd->wy[j],
                     sz = ri * vd->wz[i] + rj * vd->wz[j];
        const double vcx = vrx - (sy * nz - sz * ny);
        const double vcy = vry - (sz * nx - sx * nz);
        const double vcz = vrz - (sx * ny - sy * nx);
        const double vcn = vcx * nx + vcy * ny + vcz * nz;
        vt[0] = vcx - vcn * nx; vt[1] = vcy - vcn * ny; vt[2] = vcz - vcn * nz;
        const double gt = edge * l->gamma_t;
        if (FRIC == FRIC_COULOMB) {
            ft[0] = -gt * vt[0];
            ft[1] = -gt * vt[1];
            ft[2] = -gt * vt[2];
            cap_tangential(ft, l->mu * fabs(fn));
        } else {
            double *xi = o->xi_new;
            const double *old = &a->pair_xi[3 * (size_t)p];
            xi[0] = old[0]; xi[1] = old[1]; xi[2] = old[2];
            /* keep the spring in the tangent plane, length preserved */
            double xn = xi[0] * nx + xi[1] * ny + xi[2] * nz;
            double old2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
            if (old2 > 0.0) {
                xi[0] -= xn * nx; xi[1] -= xn * ny; xi[2] -= xn * nz;
                double new2 = xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2];
                if (new2 > 0.0) {
                    double s = sqrt(old2 / new2);
                    xi[0] *= s; xi[1] *= s; xi[2] *= s;
                }
            }
            /* advance with the half-step tangential velocity */
            double hx, hy, hz;
            if (PRED) {
                const double ux = a->vx[j] - a->vx[i], uy = a->vy[j] - a->vy[i],
                             uz = a->vz[j] - a->vz[i];
                const double qx = ri * a->wx[i] + rj * a->wx[j],
                             qy = ri * a->wy[i] + rj * a->wy[j],
                             qz = ri * a->wz[i] + rj * a->wz[j];
                hx = ux - (qy * nz - qz * ny);
                hy = uy - (qz * nx - qx * nz);
                hz = uz - (qx * ny - qy * nx);
                double hn = hx * nx + hy * ny + hz * nz;
                hx -= hn * nx; hy -= hn * ny; hz -= hn * nz;
            } else {
                hx = vt[0]; hy = vt[1]; hz = vt[2];
            }
            const double dt = w->dt;
            xi[0] += hx * dt; xi[1] += hy * dt; xi[2] += hz * dt;
            ft[0] = -l->k_t * xi[0] - gt * vt[0];
            ft[1] = -l->k_t * xi[1] - gt * vt[1];
            ft[2] = -l->k_t * xi[2] - gt * vt[2];
            if (cap_tangential(ft, l->mu * fabs(fn)) && l->k_t > 0.0) {
                xi[0] = -(ft[0] + gt * vt[0]) / l->k_t;
                xi[1] = -(ft[1] + gt * vt[1]) / l->k_t;
                xi[2] = -(ft[2] + gt * vt[2]) / l->k_t;
            }
        }
        o->f[0] += ft[0]; o->f[1] += ft[1]; o->f[2] += ft[2];
        o->c[0] = ny * ft[2] - nz * ft[1];
        o->c[1] = nz * ft[0] - nx * ft[2];
        o->c[2] = nx * ft[1] - ny * ft[0];
    }
    return true;
}

/* The row owner's checks and counts for a touching pair. */
ALWAYS_INLINE void pair_health(vl_world *w, size_t i, uint32_t j, const pair_out *o,
                               uint64_t *contacts, double *worst)
{
    const vl_arrays *a = &w->a;
    (*contacts)++;
    if (o->delta > o->law->delta_max)
        vl__fail_in(w, VL_PASS_PAIRS, VL_ERR_NUMERIC, i, j, "overlap", o->delta,
                    o->law->delta_max);
    const double ri = w->species_radius[a->species[i]], rj = w->species_radius[a->species[j]];
    const double ratio = o->delta / (ri < rj ? ri : rj);
    if (ratio > *worst) *worst = ratio;
}

/* Serial: the half list, scattering to j; sphere i's sum over its row is
 * added to it once the row is done (later rows only add to spheres above
 * their own, so adding it when the next touching pair of another row comes,
 * or at the end, gives the same bits). The loop runs over the pairs, not the
 * rows: most rows are empty or touch nothing, and a branch per row on its
 * length defeats the prediction that keeps many misses in flight in a
 * large box. */
ALWAYS_INLINE void pairs_serial(vl_world *w, const int FRIC, const bool PRED, const bool EDGE,
                                const bool acc)
{
    vl_arrays *a = &w->a;
    const size_t np = w->n_pairs;
    const vsrc vd = damping_velocities(a, FRIC, PRED);
    uint64_t contacts = 0;
    double worst = w->counters.max_overlap_ratio;
    double elastic = 0.0;
    /* the row being summed: none yet */
    size_t row = SIZE_MAX;
    double fxi = 0.0, fyi = 0.0, fzi = 0.0, txi = 0.0, tyi = 0.0, tzi = 0.0;
    for (size_t p = 0; p < np; p++) {
        const uint32_t j = a->pair_j[p];
        const size_t i = a->pair_i[p];
        pair_out o;
        if (!pair_eval(w, i, j, (uint32_t)p, &vd, FRIC, PRED, EDGE, &o)) {
            if (FRIC == FRIC_HISTORY && (a->pair_flags[p] & VL_PAIR_TOUCH)) {
                double *xi = &a->pair_xi[3 * p];
                xi[0] = xi[1] = xi[2] = 0.0;
                a->pair_flags[p] &= (uint8_t)~VL_PAIR_TOUCH;
            }
            continue;
        }
        if (i != row) {
            if (row != SIZE_MAX) {
                a->fx[row] += fxi; a->fy[row] += fyi; a->fz[row] += fzi;
                if (FRIC != FRIC_NONE) { a->tx[row] += txi; a->ty[row] += tyi; a->tz[row] += tzi; }
            }
            row = i;
            fxi = fyi = fzi = txi = tyi = tzi = 0.0;
        }
        pair_health(w, i, j, &o, &contacts, &worst);
        if (FRIC == FRIC_HISTORY) {
            double *xi = &a->pair_xi[3 * p];
            xi[0] = o.xi_new[0]; xi[1] = o.xi_new[1]; xi[2] = o.xi_new[2];
            a->pair_flags[p] |= VL_PAIR_TOUCH;
        }
        a->contact_mark[i] = a->contact_mark[j] = VL_MARK_FORCES;
        const int si = a->species[i];
        const double ri = w->species_radius[si], rj = w->species_radius[a->species[j]];
        if (FRIC != FRIC_NONE) {
            txi -= ri * o.c[0]; tyi -= ri * o.c[1]; tzi -= ri * o.c[2];
            a->tx[j] -= rj * o.c[0]; a->ty[j] -= rj * o.c[1]; a->tz[j] -= rj * o.c[2];
        }
        fxi -= o.f[0]; fyi -= o.f[1]; fzi -= o.f[2];
        a->fx[j] += o.f[0]; a->fy[j] += o.f[1]; a->fz[j] += o.f[2];
        if (acc) {
            const vl_law *l = o.law;
            w->virial[si][a->species[j]] += o.dx * o.f[0] + o.dy * o.f[1];
            elastic += 0.5 * l->k_n * o.delta * o.delta;
            if (FRIC == FRIC_HISTORY) {
                const double *xi = o.xi_new;
                elastic += 0.5 * l->k_t * (xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]);
            }
        }
    }
    if (row != SIZE_MAX) {
        a->fx[row] += fxi; a->fy[row] += fyi; a->fz[row] += fzi;
        if (FRIC != FRIC_NONE) { a->tx[row] += txi; a->ty[row] += tyi; a->tz[row] += tzi; }
    }
    if (acc) w->elastic_J += elastic;
    w->counters.contacts = contacts;
    w->counters.max_overlap_ratio = worst;
}

/* Threaded, rows [b, e): each pair once, by its row's owner (who alone
 * touches its spring); a touching pair's force goes into a contact slot. */
ALWAYS_INLINE uint64_t pairs_rows(vl_world *w, size_t b, size_t e, const int FRIC,
                                  const bool PRED, const bool EDGE, double *worst)
{
    vl_arrays *a = &w->a;
    const vsrc vd = damping_velocities(a, FRIC, PRED);
    uint64_t contacts = 0;
    /* flat over the rows' pairs, as in pairs_serial */
    for (uint32_t p = a->pair_first[b], pe = a->pair_first[e]; p < pe; p++) {
        const size_t i = a->pair_i[p];
        const uint32_t j = a->pair_j[p];
        pair_out o;
        if (!pair_eval(w, i, j, p, &vd, FRIC, PRED, EDGE, &o)) {
            a->contact_slot[p] = UINT32_MAX;
            if (FRIC == FRIC_HISTORY && (a->pair_flags[p] & VL_PAIR_TOUCH)) {
                double *xi = &a->pair_xi[3 * (size_t)p];
                xi[0] = xi[1] = xi[2] = 0.0;
                a->pair_flags[p] &= (uint8_t)~VL_PAIR_TOUCH;
            }
            continue;
        }
        pair_health(w, i, j, &o, &contacts, worst);
        if (FRIC == FRIC_HISTORY) {
            double *xi = &a->pair_xi[3 * (size_t)p];
            xi[0] = o.xi_new[0]; xi[1] = o.xi_new[1]; xi[2] = o.xi_new[2];
            a->pair_flags[p] |= VL_PAIR_TOUCH;
        }
        uint32_t slot;
#pragma omp atomic capture
        slot = w->n_contact_slots++;
        if (slot >= w->contact_cap) {
            vl__fail_in(w, VL_PASS_PAIRS, VL_ERR_OVERFLOW, i, j,
                        "contact table (raise numerics.pair_capacity)", (double)slot,
                        (double)w->contact_cap);
            a->contact_slot[p] = UINT32_MAX;
            continue;
        }
        double *c = &a->contact_f[6 * (size_t)slot];
        c[0] = o.f[0]; c[1] = o.f[1]; c[2] = o.f[2];
        if (FRIC != FRIC_NONE) { c[3] = o.c[0]; c[4] = o.c[1]; c[5] = o.c[2]; }
        a->contact_slot[p] = slot;
        /* j may be another thread's: both write the same 1 */
        __atomic_store_n(&a->contact_mark[i], VL_MARK_FORCES, __ATOMIC_RELAXED);
        __atomic_store_n(&a->contact_mark[j], VL_MARK_FORCES, __ATOMIC_RELAXED);
    }
    return contacts;
}

/* Threaded, spheres [b, e): the force of sphere i in the serial order: its
 * body and plate forces, then the pairs (k, i), k < i, ascending (the reverse
 * index), then its own row, summed apart and added at the end. */
ALWAYS_INLINE void pairs_collect(vl_world *w, size_t b, size_t e, const int FRIC)
{
    vl_arrays *a = &w->a;
    for (size_t i = b; i < e; i++) {
        /* untouched: body and plate forces only (the serial loop adds zeros, which
           cannot change a sum that is not -0) */
        if (!(a->contact_mark[i] & VL_MARK_FORCES)) continue;
        const uint32_t qb = a->rev_first[i], qe = a->rev_first[i + 1];
        const uint32_t pb = a->pair_first[i], pe = a->pair_first[i + 1];
        const double ri = a->radius[i];
        double fx = a->fx[i], fy = a->fy[i], fz = a->fz[i];
        double tx = 0.0, ty = 0.0, tz = 0.0;
        if (FRIC != FRIC_NONE) { tx = a->tx[i]; ty = a->ty[i]; tz = a->tz[i]; }
        for (uint32_t q = qb; q < qe; q++) {
            const uint32_t slot = a->contact_slot[a->rev_pair[q]];
            if (slot == UINT32_MAX) continue;
            const double *c = &a->contact_f[6 * (size_t)slot];
            if (FRIC != FRIC_NONE) { tx -= ri * c[3]; ty -= ri * c[4]; tz -= ri * c[5]; }
            fx += c[0]; fy += c[1]; fz += c[2];
        }
        double fxi = 0.0, fyi = 0.0, fzi = 0.0, txi = 0.0, tyi = 0.0, tzi = 0.0;
        for (uint32_t p = pb; p < pe; p++) {
            const uint32_t slot = a->contact_slot[p];
            if (slot == UINT32_MAX) continue;
            const double *c = &a->contact_f[6 * (size_t)slot];
            if (FRIC != FRIC_NONE) { txi -= ri * c[3]; tyi -= ri * c[4]; tzi -= ri * c[5]; }
            fxi -= c[0]; fyi -= c[1]; fzi -= c[2];
        }
        if (pb != pe) {
            fx += fxi; fy += fyi; fz += fzi;
            if (FRIC != FRIC_NONE) { tx += txi; ty += tyi; tz += tzi; }
        }
        a->fx[i] = fx; a->fy[i] = fy; a->fz[i] = fz;
        if (FRIC != FRIC_NONE) { a->tx[i] = tx; a->ty[i] = ty; a->tz[i] = tz; }
    }
}

/* ------------------------------------------------------------------ reset */

/* Spheres [b, e) that a force pass marked (a plate, a contact or the drag)
 * get gravity alone back, and lose the mark, once a kick has used their
 * forces: the plate pass then writes nothing for the spheres that touch
 * nothing, most of them in a dilute layer. With predictions, the mark
 * becomes VL_MARK_STALE for one more kick (their predicted velocities hold
 * the contact forces until a kick forms them again). */
void vl__forces_reset(vl_world *w, size_t b, size_t e)
{
    vl_arrays *a = &w->a;
    const double g = w->gravity;
    const bool spin = a->tx != NULL;
    const uint8_t after = a->px != NULL ? VL_MARK_STALE : 0;
    for (size_t i = b; i < e; i++) {
        /* most marks are 0: skip them eight at a time */
        if ((i & 7) == 0 && i + 8 <= e) {
            uint64_t word;
            memcpy(&word, &a->contact_mark[i], sizeof word);
            if (word == 0) {
                i += 7;
                continue;
            }
        }
        if (!(a->contact_mark[i] & VL_MARK_FORCES)) {
            a->contact_mark[i] = 0; /* stale predictions: formed by the kick just done */
            continue;
        }
        a->contact_mark[i] = after;
        a->fx[i] = 0.0;
        a->fy[i] = 0.0;
        a->fz[i] = -a->mass[i] * g;
        if (spin) a->tx[i] = a->ty[i] = a->tz[i] = 0.0;
    }
}

/* ----------------------------------------------------------------- kernels */

#define KERNELS(suffix, FRIC, PRED, EDGE)                                              \
    static vl_code serial_##suffix(vl_world *w)                                        \
    {                                                                                  \
        if (w->accumulate) {                                                           \
            memset(w->virial, 0, sizeof w->virial);                                    \
            w->elastic_J = 0.0;                                                        \
            body_plates(w, 0, w->n, FRIC, PRED, EDGE, true);                           \
            pairs_serial(w, FRIC, PRED, EDGE, true);                                   \
            if (w->scene.measure.energy) vl__obs_power(w);                             \
        } else {                                                                       \
            body_plates(w, 0, w->n, FRIC, PRED, EDGE, false);                          \
            pairs_serial(w, FRIC, PRED, EDGE, false);                                  \
        }                                                                              \
        return w->status.code;                                                         \
    }                                                                                  \
    static uint64_t rows_##suffix(vl_world *w, size_t b, size_t e, double *worst)      \
    {                                                                                  \
        body_plates(w, b, e, FRIC, PRED, EDGE, false);                                 \
        return pairs_rows(w, b, e, FRIC, PRED, EDGE, worst);                           \
    }                                                                                  \
    static void collect_##suffix(vl_world *w, size_t b, size_t e)                      \
    {                                                                                  \
        pairs_collect(w, b, e, FRIC);                                                  \
    }
#define KERNELS_OF(name, PRED, EDGE)                                                   \
    KERNELS(none_##name, FRIC_NONE, PRED, EDGE)                                        \
    KERNELS(coulomb_##name, FRIC_COULOMB, PRED, EDGE)                                  \
    KERNELS(history_##name, FRIC_HISTORY, PRED, EDGE)
KERNELS_OF(v, false, false)
KERNELS_OF(p, true, false)
KERNELS_OF(ve, false, true)
KERNELS_OF(pe, true, true)

typedef struct kernel {
    vl_code (*serial)(vl_world *);
    uint64_t (*rows)(vl_world *, size_t, size_t, double *);
    void (*collect)(vl_world *, size_t, size_t);
} kernel;

#define K(s) { serial_##s, rows_##s, collect_##s }
#define K3(x) { K(none_##x), K(coulomb_##x), K(history_##x) }
/* [integrator][tangential model]; the integrator's bits: predict, edge */
static const kernel kernels[4][3] = { K3(v), K3(p), K3(ve), K3(pe) };

static const kernel *kernel_of(vl_world *w)
{
    if (w->kernel < 0) {
        const vl_scene *s = &w->scene;
        int fric = w->a.tx == NULL ? FRIC_NONE
                   : s->tangential == VL_TANGENTIAL_HISTORY ? FRIC_HISTORY : FRIC_COULOMB;
        w->kernel = 3 * (int)s->integrator + fric;
    }
    return &kernels[w->kernel / 3][w->kernel % 3];
}

vl_code vl__forces(vl_world *w) { return kernel_of(w)->serial(w); }

uint64_t vl__forces_rows(vl_world *w, size_t b, size_t e, double *worst)
{
    return kernel_of(w)->rows(w, b, e, worst);
}

void vl__forces_collect(vl_world *w, size_t b, size_t e) { kernel_of(w)->collect(w, b, e); }
