/* test_conservation.c -- an elastic (e = 1), frictionless gas of large and
 * small spheres in the periodic box between plates at rest, without gravity.
 *
 * With e = 1 the dashpots vanish (gamma_n ~ ln e = 0) and the plates push
 * only along z, so
 *   - the horizontal momentum is conserved exactly by the pair forces (equal
 *     and opposite): only rounding can change it;
 *   - the total energy E = kinetic + elastic overlap energy is conserved by
 *     the continuous dynamics, and velocity Verlet, being symplectic, keeps a
 *     nearby shadow energy: E(t) fluctuates by O((w dt)^2) of the energy in
 *     contacts but must not drift.
 * The elastic energy is computed here from the positions (1/2 k_n delta^2
 * per sphere pair and per sphere-plate contact), independently of the core.
 *
 * Drift bound. Verlet on a harmonic contact of frequency w conserves a
 * shadow energy that differs from E by a relative (w dt)^2 / 8 of the energy
 * in the contact; one collision therefore changes E by at most about that
 * fraction of the pair's energy, with a sign set by the contact's phase on
 * the step grid, so these errors add like a random walk and E(t) stays within
 * a band, without a trend. We fit a straight line to E(t) over the run and
 * require |slope| x run length < (w dt)^2 / 8 of E (4.9e-4 at t_c/50): the
 * most one O(dt^2) contact error could explain. A first-order error (a kick
 * with a stale force, a dashpot left on, a contact missed by the neighbour
 * list) changes E by O(w dt) per collision, always one way, and over the
 * ~10^4 collisions of the run would exceed it by orders of magnitude.
 * Measured (seed 1): 1.9e-4 over 1e5 steps, 0.9e-4 over 1e6; at t_c/100
 * the band shrinks by ~4, as a dt^2 error should.
 */
#include "helpers.h"

#define VT_STEPS 100000          /* run length [steps] */
#define VT_SAMPLE_EVERY 100      /* steps between energy samples */
#define VT_N_LARGE 12
#define VT_N_SMALL 120
#define VT_BOX_M 0.04            /* box side [m] */
#define VT_SPEED_M_S 0.5         /* rms initial speed [m/s] */
#define VT_MOMENTUM_TOL 1e-12    /* |dP| / sum m|v| allowed [1] */
#define VT_MIXED 0.3             /* mean |v_end - v_start| / v_rms the gas must reach: it collided [1] */

/* Elastic energy of every overlap [J]. */
static double elastic_energy(const vl_world *w, const vl_scene *s)
{
    vl_particles p = vl_world_particles(w);
    double zb, vzb;
    vl_world_plates(w, &zb, &vzb);
    double u = 0.0;
    for (size_t i = 0; i < p.n; i++) {
        double kw = vl_scene_contact_law(s, p.species[i], -1).k_n_N_m;
        double db = p.radius[i] - (p.z[i] - zb), dt = p.radius[i] - (zb + s->gap_m - p.z[i]);
        if (db > 0.0) u += 0.5 * kw * db * db;
        if (dt > 0.0) u += 0.5 * kw * dt * dt;
        for (size_t j = i + 1; j < p.n; j++) {
            double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i], dz = p.z[j] - p.z[i];
            dx -= s->lx_m * nearbyint(dx / s->lx_m);
            dy -= s->ly_m * nearbyint(dy / s->ly_m);
            double d = p.radius[i] + p.radius[j] - sqrt(dx * dx + dy * dy + dz * dz);
            if (d > 0.0) u += 0.5 * vl_scene_contact_law(s, p.species[i], p.species[j]).k_n_N_m * d * d;
        }
    }
    return u;
}

static void momentum(const vl_world *w, double *px, double *py, double *scale)
{
    vl_particles p = vl_world_particles(w);
    *px = *py = *scale = 0.0;
    for (size_t i = 0; i < p.n; i++) {
        *px += p.mass[i] * p.vx[i];
        *py += p.mass[i] * p.vy[i];
        *scale += p.mass[i] * sqrt(p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i] + p.vz[i] * p.vz[i]);
    }
}

static void test_elastic_gas_conserves_momentum_and_energy_without_drift(void **state)
{
    (void)state;
    vl_scene s = vt_scene_counts(VT_N_LARGE, VT_N_SMALL);
    s.lx_m = s.ly_m = VT_BOX_M;
    s.gamma = 0.0;
    s.gravity_m_s2 = 0.0;
    s.restitution = s.restitution_wall = 1.0;
    s.friction = s.friction_wall = 0.0;
    s.initial_speed_m_s = VT_SPEED_M_S;
    vt_world t = vt_world_must(&s);
    vl_world *w = t.w;
    double px0, py0, scale;
    momentum(w, &px0, &py0, &scale);
    enum { N = VT_N_LARGE + VT_N_SMALL };
    static double v_start[N][3];
    for (uint32_t id = 0; id < N; id++) {
        vl_particles p = vl_world_particles(w);
        size_t i = vt_slot(w, id);
        v_start[id][0] = p.vx[i]; v_start[id][1] = p.vy[i]; v_start[id][2] = p.vz[i];
    }
    double ke, pe;
    vl_world_energy(w, &ke, &pe);
    const double e0 = ke + pe + elastic_energy(w, &s);
    /* least-squares line through E(t) (t in steps) */
    enum { NS = VT_STEPS / VT_SAMPLE_EVERY + 1 };
    static double es[NS];
    double dp_max = 0.0, de_max = 0.0;
    es[0] = e0;
    for (int k = 1; k < NS; k++) {
        assert_int_equal(vl_world_step(w, VT_SAMPLE_EVERY), VL_OK);
        double px, py, sc;
        momentum(w, &px, &py, &sc);
        double dp = hypot(px - px0, py - py0) / scale;
        if (dp > dp_max) dp_max = dp;
        vl_world_energy(w, &ke, &pe);
        es[k] = ke + pe + elastic_energy(w, &s);
        if (fabs(es[k] - e0) > de_max) de_max = fabs(es[k] - e0);
    }
    double st = 0.0, se = 0.0, stt = 0.0, ste = 0.0;
    for (int k = 0; k < NS; k++) {
        double tk = (double)k * VT_SAMPLE_EVERY;
        st += tk; se += es[k]; stt += tk * tk; ste += tk * es[k];
    }
    double slope = (NS * ste - st * se) / (NS * stt - st * st); /* [J/step] */
    double drift = fabs(slope) * VT_STEPS / e0;                   /* [1] */
    const double omega_dt = M_PI / s.steps_per_contact;           /* w dt of a contact [rad] */
    vl_counters c = vl_world_counters(w);
    printf("  %zu spheres, %d steps: |dP|/sum m|v| max %.2e; E0 = %.6e J, max |E - E0|/E0 = %.2e, "
           "drift (fitted slope x run)/E0 = %.2e (w dt = %.4f, (w dt)^2 = %.2e), rebuilds %llu\n",
           vl_world_particles(w).n, VT_STEPS, dp_max, e0, de_max / e0, drift, omega_dt,
           omega_dt * omega_dt, (unsigned long long)c.rebuilds);
    double dv = 0.0, v2 = 0.0;
    for (uint32_t id = 0; id < N; id++) {
        vl_particles p = vl_world_particles(w);
        size_t i = vt_slot(w, id);
        dv += sqrt(pow(p.vx[i] - v_start[id][0], 2) + pow(p.vy[i] - v_start[id][1], 2) +
                   pow(p.vz[i] - v_start[id][2], 2));
        v2 += v_start[id][0] * v_start[id][0] + v_start[id][1] * v_start[id][1] +
              v_start[id][2] * v_start[id][2];
    }
    double mixed = (dv / N) / sqrt(v2 / N);
    printf("  mean |v_end - v_start| / v_rms = %.3f\n", mixed);
    assert_true(mixed > VT_MIXED); /* the gas really collided: conservation is not trivial */
    assert_true(dp_max < VT_MOMENTUM_TOL);
    assert_true(drift < omega_dt * omega_dt / 8.0);
    vt_world_free(&t);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_elastic_gas_conserves_momentum_and_energy_without_drift),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
