/* observe_energy.c -- the energy balance: the body forces the force pass
 * stores, each force class's work at velocity Verlet's full-step velocities,
 * the baseline and the pull. */
#include "observe.h"

#include <math.h>
#include <string.h>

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

/* The baseline at the first sample, then the row's energy columns. */
void vl__energy_sample(vl_world *w, double row[VL_COL_COUNT])
{
    obs_head *H = head(w);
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
    if (vl_obs_get_energy(w, &e) != VL_OK) return; /* energy is on: cannot fail */
    row[VL_COL_E_KINETIC] = e.kinetic_J;
    row[VL_COL_E_POTENTIAL] = e.potential_J;
    row[VL_COL_E_ELASTIC] = e.elastic_J;
    row[VL_COL_W_PLATES] = e.work_plates_J;
    row[VL_COL_DISSIPATED] = e.dissipated_J;
    row[VL_COL_RESIDUAL] = e.residual_J;
}
