/* forces.c -- every force at the current positions: gravity, drag, the two
 * plates and the sphere-sphere contacts of the neighbour list.
 *
 * One kernel per (tangential model, integrator) is generated from a single
 * inline body with compile-time flags and chosen once per world, so nothing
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
 * the half-step velocity (VERLET) or the predicted v(t) + dt a(t) (PREDICT). */
#include "internal.h"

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

/* Plates: bottom at zb moving at vzb, top at zb + gap. n is the plate normal
 * into the layer, rz the contact point's z offset from the centre. */
ALWAYS_INLINE void plate_contact(vl_world *w, size_t i, int plate, double delta, double zb_v,
                                 const double *vdx, const double *vdy, const double *vdz,
                                 const double *wdx, const double *wdy, const int FRIC,
                                 const bool acc)
{
    vl_arrays *a = &w->a;
    const vl_law *l = &w->wall[a->species[i]];
    const double nz = plate == VL_PLATE_BOTTOM ? 1.0 : -1.0;
    const double r = a->radius[i];
    if (delta > l->delta_max) vl__fail(w, VL_ERR_NUMERIC, i, -1, "plate overlap", delta, l->delta_max);
    double vn = nz * (vdz[i] - zb_v); /* > 0: moving away from the plate */
    double fn = l->k_n * delta - l->gamma_n * vn;
    double ft[3] = { 0.0, 0.0, 0.0 };
    double vt[2] = { 0.0, 0.0 };
    if (FRIC != FRIC_NONE) {
        const double rz = -nz * r; /* contact point below (bottom) or above (top) */
        vt[0] = vdx[i] + wdy[i] * rz;
        vt[1] = vdy[i] - wdx[i] * rz;
        if (FRIC == FRIC_COULOMB) {
            ft[0] = -l->gamma_t * vt[0];
            ft[1] = -l->gamma_t * vt[1];
            cap_tangential(ft, l->mu * fabs(fn));
        } else {
            double *xi = &a->plate_xi[6 * i + 3 * plate];
            a->plate_touch[i] |= (uint8_t)(1u << plate);
            /* the spring advances with the half-step velocity, like x */
            double vhx = a->vx[i] + a->wy[i] * rz, vhy = a->vy[i] - a->wx[i] * rz;
            xi[0] += vhx * w->dt;
            xi[1] += vhy * w->dt;
            ft[0] = -l->k_t * xi[0] - l->gamma_t * vt[0];
            ft[1] = -l->k_t * xi[1] - l->gamma_t * vt[1];
            if (cap_tangential(ft, l->mu * fabs(fn)) && l->k_t > 0.0) {
                xi[0] = -(ft[0] + l->gamma_t * vt[0]) / l->k_t;
                xi[1] = -(ft[1] + l->gamma_t * vt[1]) / l->k_t;
            }
        }
        a->fx[i] += ft[0];
        a->fy[i] += ft[1];
        a->tx[i] += -rz * ft[1];
        a->ty[i] += rz * ft[0];
    }
    a->fz[i] += nz * fn;
    if (acc) {
        double fz = nz * fn;
        w->work_plate_rel_J += w->dt * (ft[0] * vt[0] + ft[1] * vt[1] + fz * (vdz[i] - zb_v));
        /* the plate receives -F; the work it does on the sphere is F . v_plate */
        w->work_drive_J += w->dt * fz * zb_v;
        w->elastic_J += 0.5 * l->k_n * delta * delta;
        if (FRIC == FRIC_HISTORY) {
            const double *xi = &a->plate_xi[6 * i + 3 * plate];
            w->elastic_J += 0.5 * l->k_t * (xi[0] * xi[0] + xi[1] * xi[1]);
        }
    }
}

ALWAYS_INLINE vl_code forces_body(vl_world *w, const int FRIC, const bool PRED, const bool acc)
{
    vl_arrays *a = &w->a;
    const size_t n = w->n;
    const double *vdx = PRED ? a->px : a->vx, *vdy = PRED ? a->py : a->vy,
                 *vdz = PRED ? a->pz : a->vz;
    const double *wdx = FRIC == FRIC_NONE ? NULL : (PRED ? a->pwx : a->wx);
    const double *wdy = FRIC == FRIC_NONE ? NULL : (PRED ? a->pwy : a->wy);
    const double *wdz = FRIC == FRIC_NONE ? NULL : (PRED ? a->pwz : a->wz);
    double zb, vzb;
    vl__plate(w, w->step, &zb, &vzb);
    const double zt = zb + w->gap, g = w->gravity;
    if (acc) {
        memset(w->virial, 0, sizeof w->virial);
        w->elastic_J = 0.0;
    }

    /* body forces and plates, one sphere at a time */
    for (size_t i = 0; i < n; i++) {
        a->fx[i] = 0.0;
        a->fy[i] = 0.0;
        a->fz[i] = -a->mass[i] * g;
        if (FRIC != FRIC_NONE) a->tx[i] = a->ty[i] = a->tz[i] = 0.0;
        const double z = a->z[i], r = a->radius[i];
        const double db = r - (z - zb), dt_ = r - (zt - z);
        if (db > 0.0) {
            if (!(z > zb)) vl__fail(w, VL_ERR_ESCAPE, i, -1, "z below the bottom plate", z, zb);
            plate_contact(w, i, VL_PLATE_BOTTOM, db, vzb, vdx, vdy, vdz, wdx, wdy, FRIC, acc);
        } else if (FRIC == FRIC_HISTORY && (a->plate_touch[i] & 1u)) {
            double *xi = &a->plate_xi[6 * i];
            xi[0] = xi[1] = xi[2] = 0.0;
            a->plate_touch[i] &= (uint8_t)~1u;
        }
        if (dt_ > 0.0) {
            if (!(z < zt)) vl__fail(w, VL_ERR_ESCAPE, i, -1, "z above the top plate", z, zt);
            plate_contact(w, i, VL_PLATE_TOP, dt_, vzb, vdx, vdy, vdz, wdx, wdy, FRIC, acc);
        } else if (FRIC == FRIC_HISTORY && (a->plate_touch[i] & 2u)) {
            double *xi = &a->plate_xi[6 * i + 3];
            xi[0] = xi[1] = xi[2] = 0.0;
            a->plate_touch[i] &= (uint8_t)~2u;
        }
    }
    const double drag = w->param[VL_PARAM_DRAG_FORCE];
    const int64_t ndrag = w->scene.measure.drag_count;
    if (ndrag > 0 && drag != 0.0)
        for (size_t i = 0; i < n; i++)
            if (a->species[i] == 0 && (int64_t)(a->id[i] - w->drag_id_base) < ndrag) {
                a->fx[i] += drag;
                if (acc) w->work_drag_J += w->dt * drag * vdx[i];
            }

    /* sphere-sphere contacts over the half list */
    const double lx = w->lx, ly = w->ly, dt = w->dt;
    uint64_t contacts = 0;
    double worst = w->counters.max_overlap_ratio;
    for (size_t i = 0; i < n; i++) {
        const uint32_t pb = a->pair_first[i], pe = a->pair_first[i + 1];
        if (pb == pe) continue;
        const double xi_ = a->x[i], yi = a->y[i], zi = a->z[i], ri = a->radius[i];
        const int si = a->species[i];
        double fxi = 0.0, fyi = 0.0, fzi = 0.0, txi = 0.0, tyi = 0.0, tzi = 0.0;
        for (uint32_t p = pb; p < pe; p++) {
            const uint32_t j = a->pair_j[p];
            const double dx = (a->x[j] - xi_) + (double)a->pair_sx[p] * lx;
            const double dy = (a->y[j] - yi) + (double)a->pair_sy[p] * ly;
            const double dz = a->z[j] - zi;
            const double rj = a->radius[j], rsum = ri + rj;
            const double r2 = dx * dx + dy * dy + dz * dz;
            if (r2 >= rsum * rsum) {
                if (FRIC == FRIC_HISTORY && a->pair_touch[p]) {
                    double *xi = &a->pair_xi[3 * (size_t)p];
                    xi[0] = xi[1] = xi[2] = 0.0;
                    a->pair_touch[p] = 0;
                }
                continue;
            }
            contacts++;
            const vl_law *l = &w->law[si][a->species[j]];
            const double r = sqrt(r2), inv_r = 1.0 / r;
            const double nx = dx * inv_r, ny = dy * inv_r, nz = dz * inv_r;
            const double delta = rsum - r;
            if (delta > l->delta_max) vl__fail(w, VL_ERR_NUMERIC, i, j, "overlap", delta, l->delta_max);
            const double ratio = delta / (ri < rj ? ri : rj);
            if (ratio > worst) worst = ratio;
            /* relative velocity of j with respect to i */
            const double vrx = vdx[j] - vdx[i], vry = vdy[j] - vdy[i], vrz = vdz[j] - vdz[i];
            const double vn = vrx * nx + vry * ny + vrz * nz; /* > 0: separating */
            const double fn = l->k_n * delta - l->gamma_n * vn; /* on j, along n */
            double fx = fn * nx, fy = fn * ny, fz = fn * nz;
            double ft[3] = { 0.0, 0.0, 0.0 }, vt[3] = { 0.0, 0.0, 0.0 };
            if (FRIC != FRIC_NONE) {
                /* contact-point velocity: v_r - (r_i w_i + r_j w_j) x n */
                const double sx = ri * wdx[i] + rj * wdx[j], sy = ri * wdy[i] + rj * wdy[j],
                             sz = ri * wdz[i] + rj * wdz[j];
                const double vcx = vrx - (sy * nz - sz * ny);
                const double vcy = vry - (sz * nx - sx * nz);
                const double vcz = vrz - (sx * ny - sy * nx);
                const double vcn = vcx * nx + vcy * ny + vcz * nz;
                vt[0] = vcx - vcn * nx; vt[1] = vcy - vcn * ny; vt[2] = vcz - vcn * nz;
                if (FRIC == FRIC_COULOMB) {
                    ft[0] = -l->gamma_t * vt[0];
                    ft[1] = -l->gamma_t * vt[1];
                    ft[2] = -l->gamma_t * vt[2];
                    cap_tangential(ft, l->mu * fabs(fn));
                } else {
                    double *xi = &a->pair_xi[3 * (size_t)p];
                    a->pair_touch[p] = 1;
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
                    xi[0] += hx * dt; xi[1] += hy * dt; xi[2] += hz * dt;
                    ft[0] = -l->k_t * xi[0] - l->gamma_t * vt[0];
                    ft[1] = -l->k_t * xi[1] - l->gamma_t * vt[1];
                    ft[2] = -l->k_t * xi[2] - l->gamma_t * vt[2];
                    if (cap_tangential(ft, l->mu * fabs(fn)) && l->k_t > 0.0) {
                        xi[0] = -(ft[0] + l->gamma_t * vt[0]) / l->k_t;
                        xi[1] = -(ft[1] + l->gamma_t * vt[1]) / l->k_t;
                        xi[2] = -(ft[2] + l->gamma_t * vt[2]) / l->k_t;
                    }
                }
                fx += ft[0]; fy += ft[1]; fz += ft[2];
                /* torques: both spheres get -r (n x F_t) */
                const double cx = ny * ft[2] - nz * ft[1];
                const double cy = nz * ft[0] - nx * ft[2];
                const double cz = nx * ft[1] - ny * ft[0];
                txi -= ri * cx; tyi -= ri * cy; tzi -= ri * cz;
                a->tx[j] -= rj * cx; a->ty[j] -= rj * cy; a->tz[j] -= rj * cz;
            }
            fxi -= fx; fyi -= fy; fzi -= fz;
            a->fx[j] += fx; a->fy[j] += fy; a->fz[j] += fz;
            if (acc) {
                w->virial[si][a->species[j]] += dx * fx + dy * fy;
                w->work_pairs_J += dt * (fn * vn + ft[0] * vt[0] + ft[1] * vt[1] + ft[2] * vt[2]);
                w->elastic_J += 0.5 * l->k_n * delta * delta;
                if (FRIC == FRIC_HISTORY) {
                    const double *xi = &a->pair_xi[3 * (size_t)p];
                    w->elastic_J += 0.5 * l->k_t * (xi[0] * xi[0] + xi[1] * xi[1] + xi[2] * xi[2]);
                }
            }
        }
        a->fx[i] += fxi; a->fy[i] += fyi; a->fz[i] += fzi;
        if (FRIC != FRIC_NONE) { a->tx[i] += txi; a->ty[i] += tyi; a->tz[i] += tzi; }
    }
    w->counters.contacts = contacts;
    w->counters.max_overlap_ratio = worst;
    return w->status.code;
}

#define KERNEL(name, FRIC, PRED)                                                   \
    static vl_code name(vl_world *w)                                               \
    {                                                                              \
        return w->accumulate ? forces_body(w, FRIC, PRED, true)                    \
                             : forces_body(w, FRIC, PRED, false);                  \
    }
KERNEL(k_none, FRIC_NONE, false)
KERNEL(k_coulomb, FRIC_COULOMB, false)
KERNEL(k_history, FRIC_HISTORY, false)
KERNEL(k_none_p, FRIC_NONE, true)
KERNEL(k_coulomb_p, FRIC_COULOMB, true)
KERNEL(k_history_p, FRIC_HISTORY, true)

typedef vl_code (*kernel_fn)(vl_world *);
static const kernel_fn kernels[2][3] = { { k_none, k_coulomb, k_history },
                                         { k_none_p, k_coulomb_p, k_history_p } };

vl_code vl__forces(vl_world *w)
{
    if (w->kernel < 0) {
        const vl_scene *s = &w->scene;
        int fric = w->a.tx == NULL ? FRIC_NONE
                   : s->tangential == VL_TANGENTIAL_HISTORY ? FRIC_HISTORY : FRIC_COULOMB;
        w->kernel = 3 * (s->integrator == VL_INTEGRATOR_VERLET_PREDICT) + fric;
    }
    return kernels[w->kernel / 3][w->kernel % 3](w);
}
