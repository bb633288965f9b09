/* bench_stress.c -- the stability stress map (docs/accuracy.md).
 *
 *   bench_stress [--list] [NAME ...]
 *
 * Sweeps dt/t_c (1/100 .. 1/2), Gamma (up to 10), densities (rho_s up to
 * 0.3, rho_L up to 0.4) and the size ratio (1 .. 10), one at a time around
 * the paper's scene and at a few corners, in a small box for STRESS_PERIODS
 * drive periods each. After every single step the state is scanned: a NaN or
 * Inf anywhere, or a centre outside the plates, in a state the core reported
 * as good, is "broken" (a core bug: the health check should have fired);
 * a step that returns an error is "stopped" (the code and message are
 * printed, and the state it leaves is scanned too: it must be finite and
 * inside); otherwise "healthy". A scene the core refuses at init (placement
 * or input) is "refused". One TSV row per case on stdout:
 *
 *   case spc gamma rho_s rho_L ratio tangential N steps outcome code message wall_s
 */
#include "bench.h"

#define STRESS_BOX_M 0.060     /* box side [m]: 16 large, 365 small at the paper's densities */
#define STRESS_PERIODS 2.0     /* drive periods per case [1] */

typedef struct stress_case {
    const char *name;
    double spc;       /* t_c / dt [1] */
    double gamma;     /* [1] */
    double rho_s, rho_L; /* volume fractions [1] */
    double ratio;     /* r_L / r_s [1] */
    int history;      /* 1: Cundall-Strack spring */
} stress_case;

static const stress_case cases[] = {
    /* dt sweep at the paper's scene */
    { "dt-1/100", 100, 3.5, 0.08, 0.132, 3.33, 0 },
    { "dt-1/50", 50, 3.5, 0.08, 0.132, 3.33, 0 },
    { "dt-1/20", 20, 3.5, 0.08, 0.132, 3.33, 0 },
    { "dt-1/10", 10, 3.5, 0.08, 0.132, 3.33, 0 },
    { "dt-1/5", 5, 3.5, 0.08, 0.132, 3.33, 0 },
    { "dt-1/3", 3, 3.5, 0.08, 0.132, 3.33, 0 },
    { "dt-1/2", 2, 3.5, 0.08, 0.132, 3.33, 0 },
    { "dt-1/10-history", 10, 3.5, 0.08, 0.132, 3.33, 1 },
    { "dt-1/5-history", 5, 3.5, 0.08, 0.132, 3.33, 1 },
    { "dt-1/2-history", 2, 3.5, 0.08, 0.132, 3.33, 1 },
    /* drive */
    { "gamma-1", 50, 1.0, 0.08, 0.132, 3.33, 0 },
    { "gamma-2", 50, 2.0, 0.08, 0.132, 3.33, 0 },
    { "gamma-5", 50, 5.0, 0.08, 0.132, 3.33, 0 },
    { "gamma-7", 50, 7.0, 0.08, 0.132, 3.33, 0 },
    { "gamma-10", 50, 10.0, 0.08, 0.132, 3.33, 0 },
    { "gamma-10-history", 50, 10.0, 0.08, 0.132, 3.33, 1 },
    /* densities */
    { "rhos-0.15", 50, 3.5, 0.15, 0.132, 3.33, 0 },
    { "rhos-0.2", 50, 3.5, 0.20, 0.132, 3.33, 0 },
    { "rhos-0.25", 50, 3.5, 0.25, 0.132, 3.33, 0 },
    { "rhos-0.3", 50, 3.5, 0.30, 0.132, 3.33, 0 },
    { "rhoL-0.2", 50, 3.5, 0.08, 0.20, 3.33, 0 },
    { "rhoL-0.3", 50, 3.5, 0.08, 0.30, 3.33, 0 },
    { "rhoL-0.35", 50, 3.5, 0.08, 0.35, 3.33, 0 },
    { "rhoL-0.4", 50, 3.5, 0.08, 0.40, 3.33, 0 },
    { "rhos-0.2-rhoL-0.3", 50, 3.5, 0.20, 0.30, 3.33, 0 },
    { "rhos-0.3-rhoL-0.4", 50, 3.5, 0.30, 0.40, 3.33, 0 },
    { "rhos-0.3-history", 50, 3.5, 0.30, 0.132, 3.33, 1 },
    /* size ratio */
    { "ratio-1", 50, 3.5, 0.08, 0.132, 1.0, 0 },
    { "ratio-2", 50, 3.5, 0.08, 0.132, 2.0, 0 },
    { "ratio-5", 50, 3.5, 0.08, 0.132, 5.0, 0 },
    { "ratio-7", 50, 3.5, 0.08, 0.132, 7.0, 0 },
    { "ratio-10", 50, 3.5, 0.08, 0.132, 10.0, 0 },
    { "ratio-10-history", 50, 3.5, 0.08, 0.132, 10.0, 1 },
    /* corners */
    { "gamma-10-dt-1/10", 10, 10.0, 0.08, 0.132, 3.33, 0 },
    { "gamma-10-dt-1/5", 5, 10.0, 0.08, 0.132, 3.33, 0 },
    { "gamma-10-dt-1/2", 2, 10.0, 0.08, 0.132, 3.33, 0 },
    { "gamma-10-rhos-0.2", 50, 10.0, 0.20, 0.132, 3.33, 0 },
    { "gamma-10-rhos-0.2-dt-1/5", 5, 10.0, 0.20, 0.132, 3.33, 1 },
    { "gamma-10-rhos-0.2-rhoL-0.3", 50, 10.0, 0.20, 0.30, 3.33, 1 },
    { "gamma-10-ratio-10", 50, 10.0, 0.08, 0.132, 10.0, 0 },
    { "ratio-10-dt-1/5", 5, 3.5, 0.08, 0.132, 10.0, 0 },
    { "ratio-10-dt-1/2-history", 2, 3.5, 0.08, 0.132, 10.0, 1 },
};
#define N_CASES (sizeof cases / sizeof cases[0])

static vl_scene scene_of(const stress_case *c)
{
    vl_scene s = vl_scene_default();
    s.lx_m = s.ly_m = STRESS_BOX_M;
    s.steps_per_contact = c->spc;
    s.gamma = c->gamma;
    s.species[0].count = -1;
    s.species[0].volume_fraction = c->rho_L;
    s.species[1].count = -1;
    s.species[1].volume_fraction = c->rho_s;
    s.species[1].radius_m = s.species[0].radius_m / c->ratio;
    s.tangential = c->history ? VL_TANGENTIAL_HISTORY : VL_TANGENTIAL_COULOMB;
    return s;
}

/* A state the core reported: every number finite and every centre between
 * the plates. Returns the first bad particle slot, or -1; *what names it. */
static long scan(const vl_world *w, const char **what)
{
    vl_particles p = vl_world_particles(w);
    double zb, vzb;
    vl_world_plates(w, &zb, &vzb);
    const double zt = zb + vl_world_scene(w)->gap_m;
    for (size_t i = 0; i < p.n; i++) {
        const double v[9] = { p.x[i], p.y[i], p.z[i], p.vx[i], p.vy[i], p.vz[i],
                              p.wx[i], p.wy[i], p.wz[i] };
        for (int k = 0; k < 9; k++)
            if (!isfinite(v[k])) {
                *what = "not finite";
                return (long)i;
            }
        if (!(p.z[i] > zb && p.z[i] < zt)) {
            *what = "centre outside the plates";
            return (long)i;
        }
    }
    return -1;
}

static int run_case(const stress_case *c)
{
    vl_scene s = scene_of(c);
    printf("%s\t%g\t%g\t%g\t%g\t%g\t%s\t", c->name, c->spc, c->gamma, c->rho_s, c->rho_L,
           c->ratio, c->history ? "history" : "coulomb");
    fflush(stdout);
    bench_world b;
    vl_status st;
    double t0 = bench_now_s();
    if (bench_world_open(&b, &s, &st) != 0) {
        printf("%lld\t0\trefused\t%s\t%s\t%.2f\n",
               (long long)(vl_scene_count(&s, 0) + vl_scene_count(&s, 1)), vl_code_name(st.code),
               st.message, bench_now_s() - t0);
        return 0;
    }
    vl_world *w = b.w;
    size_t n = vl_world_particles(w).n;
    uint64_t steps = (uint64_t)llround(STRESS_PERIODS / (s.frequency_Hz * vl_world_dt(w)));
    const char *outcome = "healthy", *what = "";
    char msg[VL_MSG_LEN + 96] = "";
    vl_code code = VL_OK;
    for (uint64_t k = 0; k < steps; k++) {
        code = vl_world_step(w, 1);
        long bad = scan(w, &what);
        if (bad >= 0) {
            vl_particles p = vl_world_particles(w);
            outcome = "BROKEN";
            snprintf(msg, sizeof msg,
                     "state after step %llu (core said %s): particle %u %s (z = %g m)",
                     (unsigned long long)vl_world_steps(w), vl_code_name(code), p.id[bad], what,
                     p.z[bad]);
            break;
        }
        if (code != VL_OK) {
            outcome = "stopped";
            snprintf(msg, sizeof msg, "%s", vl_world_status(w)->message);
            break;
        }
    }
    printf("%zu\t%llu\t%s\t%s\t%s\t%.2f\n", n, (unsigned long long)vl_world_steps(w), outcome,
           vl_code_name(code), msg[0] ? msg : "-", bench_now_s() - t0);
    fflush(stdout);
    bench_world_close(&b);
    return outcome[0] == 'B';
}

int main(int argc, char **argv)
{
    if (argc > 1 && !strcmp(argv[1], "--list")) {
        for (size_t i = 0; i < N_CASES; i++) printf("%s\n", cases[i].name);
        return 0;
    }
    printf("# case\tsteps_per_contact\tgamma\trho_s\trho_L\tsize_ratio\ttangential\tN\tsteps\toutcome\tcode\tmessage\twall_s\n");
    int broken = 0;
    for (size_t i = 0; i < N_CASES; i++) {
        int want = argc == 1;
        for (int a = 1; a < argc; a++)
            if (!strcmp(argv[a], cases[i].name)) want = 1;
        if (!want) continue;
        broken += run_case(&cases[i]);
    }
    if (broken) fprintf(stderr, "bench_stress: %d case(s) BROKEN: a NaN or an escaped particle passed the health check\n", broken);
    return broken ? 1 : 0;
}
