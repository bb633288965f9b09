/* test_observe.c -- the observables' machinery on inputs whose answer is
 * known: G(r) of random points and of a lattice, the depletion fit on
 * synthetic data, the virial pressure of a dilute gas, the MSD of free and
 * random-walking spheres, snapshot and reset of the accumulators. Positions
 * are written straight into the world (internal.h) and vl__obs_sample is
 * called as the step would, so the whole gather -> bin -> block -> pull path
 * runs. */
#include "helpers.h"
#include "internal.h"

#define CHI2_20_HI 45.31  /* chi^2 with 20 dof: P(chi^2 > 45.31) = 0.001 */
#define CHI2_20_LO 5.92   /* P(chi^2 < 5.92) = 0.001 */

/* A one-species scene of `n` point-like spheres, G(r) LL on. */
static vl_scene points_scene(int64_t n, double lx, double ly)
{
    vl_scene s = vl_scene_default();
    s.n_species = 1;
    s.species[0].radius_m = 0.3e-3;
    s.species[0].count = n;
    s.lx_m = lx;
    s.ly_m = ly;
    s.gap_m = 1e-3;
    s.gamma = 0.0;
    s.gravity_m_s2 = 0.0;
    s.measure.gr = VL_GR_LL;
    return s;
}

static void test_gr_of_uniform_points_is_one_within_errors_chi2(void **state)
{
    (void)state;
    enum { N = 300, DRAWS = 400, BINS = 20 };
    vl_scene s = points_scene(N, 0.04, 0.04);
    s.measure.gr_bin_m = 1e-3;
    s.measure.gr_rmax_m = BINS * 1e-3;
    vt_world t = vt_world_must(&s);
    vl_world *w = t.w;
    uint64_t rng[4];
    vl__rng_seed(rng, 12345);
    for (int d = 0; d < DRAWS; d++) {
        for (size_t i = 0; i < w->n; i++) {
            w->a.x[i] = vl__rng_uniform(rng) * w->lx;
            w->a.y[i] = vl__rng_uniform(rng) * w->ly;
        }
        vl__obs_sample(w);
    }
    assert_int_equal(vl_obs_gr_bins(w), BINS);
    double r[BINS], G[BINS], E[BINS], chi2 = 0.0;
    assert_int_equal(vl_obs_get_gr(w, 0, 0, r, G, E, BINS), VL_OK);
    for (int k = 0; k < BINS; k++) {
        assert_true(E[k] > 0.0 && isfinite(E[k]));
        chi2 += (G[k] - 1.0) * (G[k] - 1.0) / (E[k] * E[k]);
    }
    printf("  uniform points: chi2 = %.2f for %d bins, G[0] = %.3f +- %.3f, G[19] = %.4f +- %.4f\n",
           chi2, BINS, G[0], E[0], G[19], E[19]);
    assert_true(chi2 < CHI2_20_HI);
    assert_true(chi2 > CHI2_20_LO); /* errors not inflated either */
    assert_int_equal(vl_obs_get_gr(w, 0, 1, r, G, E, BINS), VL_ERR_INPUT);
    vt_world_free(&t);
}

/* Triangular lattice of spacing a: shells at a, sqrt3 a, 2a, sqrt7 a, 3a
 * hold 6, 6, 6, 12, 6 neighbours, and nothing lies between them. */
static void test_gr_of_triangular_lattice_has_peaks_with_lattice_weights(void **state)
{
    (void)state;
    enum { COLS = 20, ROWS = 24 };
    const double a = 2e-3, hrow = a * sqrt(3.0) / 2.0, bin = 0.05e-3;
    vl_scene s = points_scene(COLS * ROWS, COLS * a, ROWS * hrow);
    s.measure.gr_bin_m = bin;
    s.measure.gr_rmax_m = 3.4 * a;
    vt_world t = vt_world_must(&s);
    vl_world *w = t.w;
    for (size_t i = 0; i < w->n; i++) {
        size_t row = i / COLS, col = i % COLS;
        w->a.x[i] = (double)col * a + (row % 2 ? 0.5 * a : 0.0) + 1e-7;
        w->a.y[i] = (double)row * hrow + 1e-7;
    }
    vl__obs_sample(w);
    size_t nb = vl_obs_gr_bins(w);
    double r[200], G[200];
    assert_true(nb <= 200);
    assert_int_equal(vl_obs_get_gr(w, 0, 0, r, G, NULL, nb), VL_OK);
    const double shell[] = { 1.0, sqrt(3.0), 2.0, sqrt(7.0), 3.0 };
    const double weight[] = { 6, 6, 6, 12, 6 };
    const double n_dens = (double)w->n / (w->lx * w->ly);
    double found = 0.0;
    for (int sh = 0; sh < 5; sh++) {
        double z = 0.0, rpeak = 0.0, gmax = 0.0;
        for (size_t k = 0; k < nb; k++) {
            if (fabs(r[k] - shell[sh] * a) > 2.0 * bin) continue;
            /* neighbours per sphere in the bin: G n ring area (N-1)/N */
            double ring = M_PI * (pow(bin * (double)(k + 1), 2) - pow(bin * (double)k, 2));
            z += G[k] * n_dens * ring * ((double)w->n - 1.0) / (double)w->n;
            if (G[k] > gmax) { gmax = G[k]; rpeak = r[k]; }
        }
        printf("  shell %.3f a: peak at %.4f a, %.3f neighbours (expected %.0f)\n", shell[sh],
               rpeak / a, z, weight[sh]);
        assert_true(fabs(rpeak - shell[sh] * a) <= bin);
        assert_true(fabs(z - weight[sh]) < 1e-9 * weight[sh] + 1e-9);
        found += z;
    }
    /* everything else is empty: total count equals the shells' */
    double total = 0.0;
    for (size_t k = 0; k < nb; k++) {
        double ring = M_PI * (pow(bin * (double)(k + 1), 2) - pow(bin * (double)k, 2));
        total += G[k] * n_dens * ring * ((double)w->n - 1.0) / (double)w->n;
    }
    assert_true(fabs(total - found) < 1e-9);
    vt_world_free(&t);
}

/* Synthetic ln G = c V_ov(r) + noise of known size: the fit's estimate and
 * its error bar are right on average and the pull has unit width. */
static void test_depletion_fit_recovers_P_over_T_and_its_pull_has_unit_width(void **state)
{
    (void)state;
    enum { BINS = 120, DRAWS = 2000 };
    const double rl = 4e-3, rs = 1.2e-3, bin = 0.1e-3;
    const double c_true = 3e7; /* P/T [1/m^3]: ln G at contact ~ 1.3 */
    const double rel_noise = 0.03;
    double r[BINS], G[BINS], E[BINS];
    uint64_t rng[4];
    vl__rng_seed(rng, 777);
    double sum = 0.0, sum2 = 0.0, chi = 0.0;
    int points = 0;
    for (int d = 0; d < DRAWS; d++) {
        for (int k = 0; k < BINS; k++) {
            r[k] = bin * (k + 0.5);
            double vov = r[k] < 2.0 * (rl + rs) ? vl_obs_overlap_volume(r[k], rl, rs) : 0.0;
            double g = exp(c_true * vov);
            E[k] = rel_noise * g;
            G[k] = g + E[k] * vl__rng_normal(rng);
        }
        double c, ce, chi2;
        assert_int_equal(vl__depletion_fit(r, G, E, BINS, rl, rs, &points, &c, &ce, &chi2, NULL), VL_OK);
        if (d == 0) {
            printf("  fit: P/T = %.4g +- %.3g (true %.4g), chi2/dof %.2f, %d points\n", c, ce,
                   c_true, chi2, points);
            assert_true(fabs(c - c_true) < 3.0 * ce);
        }
        double pull = (c - c_true) / ce;
        sum += pull;
        sum2 += pull * pull;
        chi += chi2;
    }
    double mean = sum / DRAWS, sd = sqrt(sum2 / DRAWS - mean * mean);
    printf("  pull over %d draws: mean %.3f, width %.3f; <chi2/dof> = %.3f\n", DRAWS, mean, sd,
           chi / DRAWS);
    assert_int_equal(points, 24); /* bin centres 8.05 .. 10.35 mm */
    assert_true(fabs(mean) < 0.1);
    assert_true(fabs(sd - 1.0) < 0.1);
    assert_true(fabs(chi / DRAWS - 1.0) < 0.1);
}

/* A dilute elastic gas between plates at rest: P = n T within 2 %, and the
 * contact part is positive and no larger than twice the hard-sphere second
 * virial term 4 rho. */
static void test_virial_pressure_of_dilute_elastic_gas_is_nT(void **state)
{
    (void)state;
    vl_scene s = vl_scene_default();
    s.n_species = 1;
    s.species[0].radius_m = 1.2e-3;
    s.species[0].count = -1;
    s.species[0].volume_fraction = 0.004;
    s.lx_m = s.ly_m = 0.08;
    s.gap_m = 0.012;
    s.gamma = 0.0;
    s.gravity_m_s2 = 0.0;
    s.restitution = s.restitution_wall = 1.0;
    s.friction = s.friction_wall = 0.0;
    s.initial_speed_m_s = 0.5;
    s.measure.pressure = 1;
    s.measure.temperatures = 1;
    s.measure.sample_every = 5;
    vt_world t = vt_world_must(&s);
    vl_world *w = t.w;
    assert_int_equal(vl_world_step(w, 200000), VL_OK);
    vl_obs_pressure P;
    vl_obs_temperature T;
    assert_int_equal(vl_obs_get_pressure(w, &P), VL_OK);
    assert_int_equal(vl_obs_get_temperature(w, 0, &T), VL_OK);
    double n = (double)w->n / (w->lx * w->ly * w->gap);
    double ratio = P.P_Pa.mean / (n * T.T_J.mean);
    printf("  dilute gas (rho 0.004, N %zu): P = %.4g +- %.2g Pa, nT = %.4g Pa, P/(nT) = %.4f\n",
           w->n, P.P_Pa.mean, P.P_Pa.err, n * T.T_J.mean, ratio);
    assert_true(fabs(ratio - 1.0) < 0.02);
    assert_true(ratio > 1.0 && ratio - 1.0 < 8.0 * 0.004);
    vt_world_free(&t);
}

/* One free sphere (no gravity, elastic frictionless plates): x grows
 * linearly, so msd = v_h^2 tau^2 / 2 exactly (ballistic limit). */
static void test_msd_of_free_sphere_is_ballistic(void **state)
{
    (void)state;
    vl_scene s = vt_scene_counts(1, 0);
    s.gamma = 0.0;
    s.gravity_m_s2 = 0.0;
    s.restitution = s.restitution_wall = 1.0;
    s.friction = s.friction_wall = 0.0;
    s.measure.msd = 1;
    s.measure.msd_points = 50;
    s.measure.sample_every = 20;
    vt_world t = vt_world_must(&s);
    vl_world *w = t.w;
    const double pos[3] = { 0.04, 0.04, 0.5 * s.gap_m }, vel[3] = { 0.3, -0.2, 0.1 };
    assert_int_equal(vl_world_set_particle(w, 0, pos, vel, NULL), VL_OK);
    assert_int_equal(vl_world_step(w, 20 * 200), VL_OK); /* crosses the periodic box */
    /* lags (multiple-tau, 16 positions per level, spacing x4 per level):
     * 1..15 samples, then 16, 20, .., 48 up to msd_points = 50 */
    size_t len = vl_obs_msd_len(w);
    assert_int_equal(len, 15 + 9);
    double tau[24], msd[24];
    assert_int_equal(vl_obs_get_msd(w, tau, msd, NULL, len), VL_OK);
    const double dt_s = 20 * vl_world_dt(w);
    for (size_t l = 0; l < len; l++) {
        const double want = l < 15 ? (double)(l + 1) : 16.0 + 4.0 * (double)(l - 15);
        assert_true(fabs(tau[l] / dt_s - want) < 1e-9 * want);
    }
    double v2 = vel[0] * vel[0] + vel[1] * vel[1];
    for (size_t l = 0; l < len; l++)
        assert_true(fabs(msd[l] - 0.5 * v2 * tau[l] * tau[l]) < 1e-9 * msd[l]);
    vl_obs_diffusion D;
    assert_int_equal(vl_obs_get_diffusion(w, &D), VL_OK);
    assert_true(isnan(D.v_term_m_s.mean)); /* no tagged spheres */
    vt_world_free(&t);
}

/* Random walks of known D, the tagged ones with a known drift: the fit
 * returns D within its error and 5 %, and the drift velocity (diffusive
 * limit of the machinery; the drift is removed from the tagged MSD). */
static void test_msd_of_random_walk_gives_D_and_drift(void **state)
{
    (void)state;
    enum { NL = 200, TAGGED = 100, SAMPLES = 3000 };
    vl_scene s = points_scene(NL, 0.05, 0.05);
    s.measure.gr = VL_GR_NONE;
    s.measure.msd = 1;
    s.measure.msd_points = 40;
    s.measure.drag_count = TAGGED;
    s.measure.drag_force_N = 1e-3;
    vt_world t = vt_world_must(&s);
    vl_world *w = t.w;
    const double dt_s = (double)s.measure.sample_every * w->dt;
    const double D_true = 1e-4, v_true = 0.1;         /* [m^2/s], [m/s] */
    const double sigma = sqrt(2.0 * D_true * dt_s);   /* step per component [m] */
    uint64_t rng[4];
    vl__rng_seed(rng, 99);
    for (int k = 0; k < SAMPLES; k++) {
        for (size_t i = 0; i < w->n; i++) {
            bool tagged = w->a.id[i] < TAGGED;
            w->a.x[i] += sigma * vl__rng_normal(rng) + (tagged ? v_true * dt_s : 0.0);
            w->a.y[i] += sigma * vl__rng_normal(rng);
        }
        vl__obs_sample(w);
    }
    vl_obs_diffusion D;
    assert_int_equal(vl_obs_get_diffusion(w, &D), VL_OK);
    printf("  random walk: D = %.4g +- %.2g (true %.4g), v_term = %.4g +- %.2g (true %.4g), "
           "k_drag = %.4g, T_FD = %.4g J\n", D.D_m2_s.mean, D.D_m2_s.err, D_true,
           D.v_term_m_s.mean, D.v_term_m_s.err, v_true, D.k_drag_kg_s.mean, D.T_FD_J.mean);
    /* the drift's error: net displacement over the record, diffusive spread */
    double v_err = sqrt(2.0 * D_true / ((SAMPLES - 1) * dt_s * TAGGED));
    assert_true(fabs(D.D_m2_s.mean - D_true) < 0.05 * D_true);
    assert_true(fabs(D.v_term_m_s.mean - v_true) < 3.0 * D.v_term_m_s.err);
    assert_true(fabs(D.v_term_m_s.err - v_err) < 0.05 * v_err);
    assert_true(fabs(D.v_term_m_s.mean - v_true) < 0.05 * v_true);
    assert_true(fabs(D.T_FD_J.mean - D_true * 1e-3 / v_true) < 0.1 * D_true * 1e-3 / v_true);
    vt_world_free(&t);
}

/* A driven mixture with everything on: a snapshot taken mid-run and
 * restored into a second world continues to the same accumulators and hash;
 * reset clears them. */
static void test_snapshot_resumes_averages_and_reset_clears(void **state)
{
    (void)state;
    vl_scene s = vt_scene_counts(12, 120);
    s.lx_m = s.ly_m = 0.04;
    s.measure.gr = VL_GR_ALL;
    s.measure.temperatures = s.measure.vdist = s.measure.pressure = 1;
    s.measure.depletion_fit = s.measure.msd = s.measure.segregation = s.measure.energy = 1;
    s.measure.sample_every = 10;
    s.measure.drag_count = 2;
    s.measure.drag_force_N = 1e-4;
    s.initial_speed_m_s = 0.2;
    vt_world a = vt_world_must(&s), b = vt_world_must(&s);
    assert_int_equal(vl_world_step(a.w, 3000), VL_OK);
    size_t len = vl_world_snapshot_size(a.w);
    void *buf = malloc(len);
    assert_int_equal(vl_world_snapshot(a.w, buf, len), VL_OK);
    assert_int_equal(vl_world_restore(b.w, buf, len, NULL), VL_OK);
    free(buf);
    assert_int_equal(vl_world_step(a.w, 2000), VL_OK);
    assert_int_equal(vl_world_step(b.w, 2000), VL_OK);
    assert_true(vl_world_hash(a.w) == vl_world_hash(b.w));
    assert_int_equal(vl_obs_samples(a.w), 500);
    vl_obs_temperature Ta, Tb;
    vl_obs_get_temperature(a.w, 1, &Ta);
    vl_obs_get_temperature(b.w, 1, &Tb);
    assert_true(Ta.T_J.mean == Tb.T_J.mean && Ta.T_J.mean > 0.0);
    vl_obs_energy E;
    assert_int_equal(vl_obs_get_energy(a.w, &E), VL_OK);
    assert_true(E.work_plates_J > 0.0 && E.dissipated_J > 0.0);
    vl_obs_segregation S;
    assert_int_equal(vl_obs_get_segregation(a.w, &S), VL_OK);
    assert_true(S.fraction >= 1.0 / 12.0 - 1e-12 && S.fraction <= 1.0);
    assert_true(vl_obs_series_len(a.w) == 500);
    double tcol[500];
    assert_int_equal(vl_obs_get_series(a.w, VL_COL_TIME, tcol, 500), 500);
    assert_true(fabs(tcol[499] - 5000 * vl_world_dt(a.w)) < 1e-12);
    vl_obs_reset(a.w);
    assert_int_equal(vl_obs_samples(a.w), 0);
    assert_int_equal(vl_obs_series_len(a.w), 0);
    vl_obs_get_temperature(a.w, 1, &Ta);
    assert_true(isnan(Ta.T_J.mean));
    vt_world_free(&a);
    vt_world_free(&b);
}

/* Energy balance of a driven mixture with friction, drag and every force
 * class at work. Velocity Verlet's bookkeeping (each force's work with the
 * full-step velocity, trapezoid ends, the dt^2/8 |F|^2/m term) closes the
 * balance exactly but for gravity's g dt^2/4 times the change of the total
 * vertical force between the baseline and now: the residual must equal that
 * term to rounding. With the half-step velocities of the kernels it was
 * 30 % of the plates' work at t_c/50. */
typedef struct energy_run {
    double w_plates, dissipated, residual, predicted, kinetic_change; /* [J] */
    double step_error; /* mean |change of dissipated| between series rows [J] */
} energy_run;

static double total_fz(const vl_world *w)
{
    double f = 0.0;
    for (size_t i = 0; i < w->n; i++) f += w->a.fz[i];
    return f;
}

static energy_run energy_balance(double steps_per_contact, double restitution)
{
    vl_scene s = vt_scene_counts(12, 120);
    s.lx_m = s.ly_m = 0.04;
    s.measure.energy = 1;
    s.measure.sample_every = (int64_t)(steps_per_contact / 5.0); /* samples 10 us apart */
    s.measure.drag_count = 2;
    s.measure.drag_force_N = 1e-4;
    s.initial_speed_m_s = 0.2;
    s.steps_per_contact = steps_per_contact;
    s.restitution = s.restitution_wall = restitution;
    if (restitution == 1.0) s.friction = s.friction_wall = 0.0; /* nothing dissipates */
    vt_world t = vt_world_must(&s);
    /* the baseline is the first sample, at step sample_every */
    assert_int_equal(vl_world_step(t.w, (uint64_t)s.measure.sample_every), VL_OK);
    double fz0 = total_fz(t.w), ke0, pe0;
    vl_world_energy(t.w, &ke0, &pe0);
    assert_int_equal(vl_world_step(t.w, (uint64_t)(0.1 / vl_world_dt(t.w))), VL_OK);
    vl_obs_energy E;
    assert_int_equal(vl_obs_get_energy(t.w, &E), VL_OK);
    const double dt = vl_world_dt(t.w);
    energy_run r = { E.work_plates_J, E.dissipated_J, E.residual_J,
                     t.w->gravity * dt * dt / 4.0 * (fz0 - total_fz(t.w)), E.kinetic_J - ke0, 0.0 };
    static double d[4000];
    size_t len = vl_obs_get_series(t.w, VL_COL_DISSIPATED, d, 4000);
    for (size_t k = 1; k < len; k++) r.step_error += fabs(d[k] - d[k - 1]) / (double)(len - 1);
    printf("  e = %.2f, t_c/%.0f: W_plates %.6g J, W_drag %.3g J, dissipated %.6g J, residual "
           "%.3g J (gravity term %.3g J)\n", restitution, steps_per_contact, E.work_plates_J,
           E.work_drag_J, E.dissipated_J, E.residual_J, r.predicted);
    assert_true(E.work_drag_J != 0.0);
    vt_world_free(&t);
    return r;
}

static void test_energy_residual_is_gravity_dt2_boundary_term(void **state)
{
    (void)state;
    const double spc[2] = { 50.0, 100.0 };
    for (int k = 0; k < 2; k++) {
        energy_run r = energy_balance(spc[k], 0.9);
        assert_true(r.w_plates > 0.0 && r.dissipated > 0.0);
        assert_true(r.dissipated < r.w_plates + fabs(r.kinetic_change) + 1e-3);
        /* rounding of ~10^4 steps of sums of ~10^-3 J terms: far below 1e-9 */
        assert_true(fabs(r.residual - r.predicted) < 1e-9 * r.w_plates);
        assert_true(fabs(r.residual) < 1e-6 * r.w_plates);
    }
}

/* In an elastic, frictionless layer nothing is dissipated: "dissipated" is
 * then velocity Verlet's energy error, second order in dt. Each contact's
 * error has either sign, so the total is a random walk; its mean step
 * between rows equally spaced in time (the same number of contacts) is what
 * falls by 4 when dt halves. */
static void test_elastic_layer_energy_error_is_second_order(void **state)
{
    (void)state;
    energy_run a = energy_balance(50.0, 1.0), b = energy_balance(100.0, 1.0);
    double ra = a.step_error / a.w_plates, rb = b.step_error / b.w_plates;
    printf("  mean |energy error step| / W_plates: %.3g at t_c/50, %.3g at t_c/100 (ratio %.2f); "
           "totals %.3g, %.3g\n", ra, rb, ra / rb, a.dissipated / a.w_plates,
           b.dissipated / b.w_plates);
    assert_true(fabs(a.dissipated) < 1e-3 * a.w_plates);
    assert_true(ra / rb > 3.0 && ra / rb < 5.3);
}

/* The energy balance takes the full terms only of spheres the force pass
 * marked (a plate, a contact, the drag); every other sphere adds its
 * species' |F|^2/m. Here every sphere's full terms are formed after each
 * step (the closing kick leaves the full-step velocities v_n the balance
 * used, and the body forces are still in the scratch): the sums must be the
 * same to the bit. */
static void full_power_sums(const vl_world *w, double half[4], double *q_J)
{
    const vl_arrays *a = &w->a;
    const double h = 0.5 * w->dt, g = w->gravity;
    const double drag = w->param[VL_PARAM_DRAG_FORCE];
    const int64_t ndrag = drag != 0.0 ? w->scene.measure.drag_count : 0;
    const double *body = w->a.scratch;
    double zb, vzb;
    vl__plate(w, w->step, &zb, &vzb);
    double p[4] = { 0.0, 0.0, 0.0, 0.0 }, q = 0.0; /* pairs, plates relative, drive, drag */
    for (size_t i = 0; i < w->n; i++) {
        const double *bo = body + 6 * i;
        const double vx = a->vx[i], vy = a->vy[i], vz = a->vz[i];
        const double fd =
            ndrag > 0 && a->species[i] == 0 && (int64_t)(a->id[i] - w->drag_id_base) < ndrag
                ? drag : 0.0;
        const double px = bo[0] - fd, py = bo[1], pz = bo[2] + a->mass[i] * g;
        double pp = px * vx + py * vy + pz * vz;
        double pc = (a->fx[i] - bo[0]) * vx + (a->fy[i] - bo[1]) * vy + (a->fz[i] - bo[2]) * vz;
        q += (a->fx[i] * a->fx[i] + a->fy[i] * a->fy[i] + a->fz[i] * a->fz[i]) * a->inv_mass[i];
        const double wx = a->wx[i], wy = a->wy[i], wz = a->wz[i];
        pp += bo[3] * wx + bo[4] * wy + bo[5] * wz;
        pc += (a->tx[i] - bo[3]) * wx + (a->ty[i] - bo[4]) * wy + (a->tz[i] - bo[5]) * wz;
        q += (a->tx[i] * a->tx[i] + a->ty[i] * a->ty[i] + a->tz[i] * a->tz[i]) *
             w->species_inv_inertia[a->species[i]];
        p[2] += pz * vzb;
        p[1] += pp - pz * vzb;
        p[0] += pc;
        p[3] += fd * vx;
    }
    for (int c = 0; c < 4; c++) half[c] = h * p[c];
    *q_J = 0.5 * h * h * q;
}

static void test_energy_shortcut_for_free_spheres_keeps_every_bit(void **state)
{
    (void)state;
    vl_scene s = vt_scene_counts(12, 120);
    s.lx_m = s.ly_m = 0.04;
    s.measure.energy = 1;
    s.measure.sample_every = 1000000; /* no sample: the scratch keeps the body forces */
    s.measure.drag_count = 2;
    s.measure.drag_force_N = 1e-4;
    s.initial_speed_m_s = 0.2;
    vt_world t = vt_world_must(&s);
    assert_non_null(t.w->a.tx);
    uint64_t contacts = 0, plate_steps = 0;
    for (int k = 0; k < 3000; k++) {
        assert_int_equal(vl_world_step(t.w, 1), VL_OK);
        contacts += vl_world_counters(t.w).contacts;
        double half[4], q, ref[4], q_ref;
        vl__obs_power_sums(t.w, half, &q);
        full_power_sums(t.w, ref, &q_ref);
        plate_steps += ref[1] != 0.0;
        assert_memory_equal(half, ref, sizeof half);
        assert_memory_equal(&q, &q_ref, sizeof q);
    }
    printf("  3000 steps, %llu sphere contacts, %llu steps with plate work: the same bits\n",
           (unsigned long long)contacts, (unsigned long long)plate_steps);
    assert_true(contacts > 0 && plate_steps > 0);
    vt_world_free(&t);
}

/* The pair searches of a sample (G(r) of every pair type, the clusters)
 * compare neighbouring cells of a grid where the box holds three or more
 * cells of the cutoff a side: the counts, clusters and the whole state keep
 * the bits of the search over every pair (the tests' shortcuts_off), in
 * boxes of 3 x 5 and 6 x 6 cells, with the layer clustering (no drive). */
static void grid_matches_every_pair(double lx, double ly, int64_t nl, int64_t ns)
{
    vl_scene s = vt_scene_counts(nl, ns);
    s.lx_m = lx;
    s.ly_m = ly;
    s.measure.gr = VL_GR_ALL;
    s.measure.segregation = 1;
    s.measure.sample_every = 20;
    s.warmup_s = 0.0;
    s.initial_speed_m_s = 0.3;
    vt_world on = vt_world_must(&s), off = vt_world_must(&s);
    off.w->shortcuts_off = true;
    for (int k = 0; k < 10; k++) {
        assert_int_equal(vl_world_step(on.w, 200), VL_OK);
        assert_int_equal(vl_world_step(off.w, 200), VL_OK);
        vl_obs_segregation a, b;
        assert_int_equal(vl_obs_get_segregation(on.w, &a), VL_OK);
        assert_int_equal(vl_obs_get_segregation(off.w, &b), VL_OK);
        assert_memory_equal(&a, &b, sizeof a);
        assert_true(vl__obs_hash(on.w, 0) == vl__obs_hash(off.w, 0));
    }
    /* G(r) of the unlike pairs: counted, to the last bin */
    enum { BINS = 200 }; /* gr_rmax / gr_bin of the default scene */
    double r[BINS], G[BINS], G_err[BINS];
    assert_int_equal(vl_obs_get_gr(on.w, 0, 1, r, G, G_err, BINS), VL_OK);
    assert_true(G[BINS - 1] > 0.0);
    vl_obs_segregation seg;
    assert_int_equal(vl_obs_get_segregation(on.w, &seg), VL_OK);
    printf("  %.0f x %.0f mm, %lld + %lld spheres, %llu samples: L-L neighbours %.3f, the same bits\n",
           lx * 1e3, ly * 1e3, (long long)nl, (long long)ns,
           (unsigned long long)vl_obs_samples(on.w), seg.neighbours_avg.mean);
    assert_true(seg.neighbours_avg.mean > 0.0);
    assert_true(vl_world_hash(on.w) == vl_world_hash(off.w));
    vt_world_free(&on);
    vt_world_free(&off);
}

static void test_gr_and_clusters_by_grid_keep_the_bits_of_every_pair(void **state)
{
    (void)state;
    grid_matches_every_pair(0.064, 0.105, 40, 300);
    grid_matches_every_pair(0.125, 0.125, 120, 800);
}

/* The series keeps its capacity by dropping every other row: times stay
 * evenly spaced and the last row is recent. */
static void test_series_coarsens_when_full(void **state)
{
    (void)state;
    vl_scene s = points_scene(10, 0.04, 0.04);
    s.measure.series_points = 8;
    s.measure.sample_every = 1;
    vt_world t = vt_world_must(&s);
    for (int k = 0; k < 37; k++) vl__obs_sample(t.w), t.w->step++;
    size_t len = vl_obs_series_len(t.w);
    double tt[8];
    vl_obs_get_series(t.w, VL_COL_TIME, tt, 8);
    assert_true(len >= 4 && len <= 8);
    double spacing = tt[1] - tt[0];
    for (size_t r = 1; r < len; r++) assert_true(fabs(tt[r] - tt[r - 1] - spacing) < 1e-15);
    assert_true(tt[len - 1] > 36 * t.w->dt - 8 * spacing); /* recent */
    vt_world_free(&t);
}

/* measure.block_samples is gone: an old preset or --set that gives it is
 * refused with the reason, not as an unknown key. */
static void test_removed_block_samples_key_is_refused_with_its_reason(void **state)
{
    (void)state;
    vl_scene s = vl_scene_default();
    char msg[VL_MSG_LEN];
    assert_int_equal(vl_preset_apply(&s, "[measure]\nblock_samples = 20\n", "old.ini", msg,
                                     sizeof msg),
                     VL_ERR_INPUT);
    printf("  %s\n", msg);
    assert_non_null(strstr(msg, "old.ini:2"));
    assert_non_null(strstr(msg, "key removed"));
    assert_non_null(strstr(msg, "blocking"));
    assert_int_equal(vl_preset_set(&s, "measure.block_samples=20", msg, sizeof msg), VL_ERR_INPUT);
    assert_non_null(strstr(msg, "key removed"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_gr_of_uniform_points_is_one_within_errors_chi2),
        cmocka_unit_test(test_gr_of_triangular_lattice_has_peaks_with_lattice_weights),
        cmocka_unit_test(test_depletion_fit_recovers_P_over_T_and_its_pull_has_unit_width),
        cmocka_unit_test(test_virial_pressure_of_dilute_elastic_gas_is_nT),
        cmocka_unit_test(test_msd_of_free_sphere_is_ballistic),
        cmocka_unit_test(test_msd_of_random_walk_gives_D_and_drift),
        cmocka_unit_test(test_snapshot_resumes_averages_and_reset_clears),
        cmocka_unit_test(test_energy_residual_is_gravity_dt2_boundary_term),
        cmocka_unit_test(test_elastic_layer_energy_error_is_second_order),
        cmocka_unit_test(test_energy_shortcut_for_free_spheres_keeps_every_bit),
        cmocka_unit_test(test_gr_and_clusters_by_grid_keep_the_bits_of_every_pair),
        cmocka_unit_test(test_series_coarsens_when_full),
        cmocka_unit_test(test_removed_block_samples_key_is_refused_with_its_reason),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
