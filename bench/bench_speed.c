/* bench_speed.c -- throughput of one scene configuration: one table row.
 *
 *   bench_speed CASE [--reps N] [--warm STEPS] [--timed STEPS] [--scale S]
 *   bench_speed --list
 *
 * Each repetition builds a fresh world (untimed), runs `warm` steps untimed,
 * then times `timed` steps, by the process CPU clock and by the wall clock
 * (CLOCK_MONOTONIC). The row gives the medians over the repetitions of ns per
 * particle-step and particle-steps/s by CPU time (the machine is shared: CPU
 * time does not count time spent descheduled), the wall-clock rate and its
 * spread (min..max), the peak RSS of this process (getrusage: run one
 * case per process), bytes per particle (vl_world_size / N) and the state
 * hash after the last repetition (the same for every repetition: it is
 * printed to show the work is real and repeatable).
 *
 * Case "threads" runs the same scene at threads = 1 and 2 and prints both
 * hashes and rates (they must match bit for bit).
 *
 * Case "scaling" holds lammps-parity at 1x, 10x and 100x N in one process
 * and times them in turn, in --reps rounds of one slice each (the same
 * particle-steps in every slice: --timed / reps steps of 100x, ten times as
 * many of 10x, a hundred times as many of 1x; the order reversed every other
 * round). The host's speed moves by up to 2x over minutes; slices a few
 * seconds apart see the same host, so each round's 100x/1x is a ratio of the
 * code, not of the load. One row per size (reps = slices, wall min..max over
 * the slices), then "scale-paired" with the median of the rounds' 10x/1x
 * and 100x/1x by CPU time and every round's 100x/1x, sorted. */
#include "bench.h"

#include <sys/resource.h>


typedef struct bench_case {
    const char *name;
    const char *what;
    char scene_kind;   /* 'p' lammps-parity, 'f' fig2 */
    int friction;      /* 0: frictionless kernel (mu = 0: no spin) */
    int history;       /* 1: Cundall-Strack spring, 0: regularised Coulomb */
    int observables;   /* 1: every observable on; 2: and sampled every SAMPLE_STEPS_OFTEN steps */
} bench_case;

static const bench_case cases[] = {
    { "parity", "lammps-parity, history friction, observables off (the LAMMPS comparison)", 'p', 1, 1, 0 },
    { "parity-full", "lammps-parity, history friction, every observable on", 'p', 1, 1, 1 },
    { "parity-coulomb", "lammps-parity, no-history (regularised Coulomb) kernel, observables off", 'p', 1, 0, 0 },
    { "parity-frictionless", "lammps-parity, frictionless kernel (no spin), observables off", 'p', 0, 0, 0 },
    { "parity-sampled", "lammps-parity, history friction, every observable on, a sample every 200 steps (the samples' pair searches)", 'p', 1, 1, 2 },
    { "parity-noobs", "lammps-parity, history friction, no observables", 'p', 1, 1, 0 },
    { "fig2", "fig2-segregation, default contact model (t_c = 50 us, dt = t_c/50, Coulomb)", 'f', 1, 0, 0 },
    { "threads", "lammps-parity at threads = 1 and 2", 'p', 1, 1, 0 },
    { "scaling", "lammps-parity at 1x, 10x and 100x N in one process, timed in alternating slices", 'p', 1, 1, 0 },
    { "scaling-sampled", "as scaling, with parity-sampled's observables (slices of 200 steps at 100x: one sample each)", 'p', 1, 1, 2 },
};
#define N_CASES (sizeof cases / sizeof cases[0])

/* Every observable, sampled ten times per drive period (as the presets do);
 * the energy balance accumulates in every step. */
#define SAMPLES_PER_PERIOD 10
#define SAMPLE_STEPS_OFTEN 200
static void observables_on(vl_scene *s)
{
    s->measure.gr = VL_GR_ALL;
    s->measure.temperatures = 1;
    s->measure.vdist = 1;
    s->measure.pressure = 1;
    s->measure.depletion_fit = 1;
    s->measure.msd = 1;
    s->measure.segregation = 1;
    s->measure.energy = 1;
    s->measure.sample_every =
        (int64_t)llround(1.0 / (s->frequency_Hz * vl_scene_dt(s) * SAMPLES_PER_PERIOD));
}

/* The preset when it can be read (the scene users run), else the same
 * numbers built in C; *source says which. Measurements are set per case. */
static vl_scene base_scene(const bench_case *c, double scale, const char **source)
{
    const char *path = c->scene_kind == 'p' ? "presets/lammps-parity.ini" : "presets/fig2-segregation.ini";
    vl_scene s, built = c->scene_kind == 'p' ? bench_scene_parity(1.0) : bench_scene_fig2(1.0);
    char why[VL_MSG_LEN];
    if (bench_scene_preset(path, &s, why, sizeof why) == 0) {
        *source = path;
        /* the C scene must be the preset's physics (seed and measurements aside) */
        built.seed = s.seed;
        built.measure = s.measure;
        built.cycles = s.cycles;
        if (vl_scene_hash(&built) != vl_scene_hash(&s)) {
            double rel = fabs(vl_scene_dt(&built) - vl_scene_dt(&s)) / vl_scene_dt(&s);
            built.dt_s = s.dt_s;
            if (vl_scene_hash(&built) == vl_scene_hash(&s))
                fprintf(stderr, "bench_speed: note: %s: dt differs from the C scene by %.1g relative (rounding)\n", path, rel);
            else
                fprintf(stderr, "bench_speed: note: %s differs from the scene built in C\n", path);
        }
    } else {
        fprintf(stderr, "bench_speed: %s; using the scene built in C\n", why);
        s = built;
        *source = "built in C";
    }
    s.measure = vl_scene_default().measure;
    bench_scene_scale(&s, scale);
    return s;
}

static const char *scene_source = "";

static vl_scene scene_of(const bench_case *c, double scale)
{
    vl_scene s = base_scene(c, scale, &scene_source);
    if (!c->friction) s.friction = s.friction_wall = 0.0;
    s.tangential = c->history ? VL_TANGENTIAL_HISTORY : VL_TANGENTIAL_COULOMB;
    if (c->observables) observables_on(&s);
    if (c->observables == 2) {
        s.measure.sample_every = SAMPLE_STEPS_OFTEN;
        s.warmup_s = 0.0;
    }
    return s;
}

typedef struct run_result {
    double rate;      /* particle-steps per wall-clock second */
    double cpu_rate;  /* particle-steps per CPU second of this process */
    uint64_t hash;
    vl_code code;
    char message[VL_MSG_LEN];
} run_result;

static run_result run_once(const vl_scene *s, uint64_t warm, uint64_t timed)
{
    run_result r;
    memset(&r, 0, sizeof r);
    bench_world b;
    vl_status st;
    if (bench_world_open(&b, s, &st) != 0) {
        r.code = st.code;
        snprintf(r.message, sizeof r.message, "%s", st.message);
        return r;
    }
    size_t n = vl_world_particles(b.w).n;
    r.code = vl_world_step(b.w, warm);
    if (r.code == VL_OK) {
        double t0 = bench_now_s(), c0 = bench_cpu_s();
        r.code = vl_world_step(b.w, timed);
        double t1 = bench_now_s(), c1 = bench_cpu_s();
        r.rate = (double)n * (double)timed / (t1 - t0);
        r.cpu_rate = (double)n * (double)timed / (c1 - c0);
    }
    if (r.code != VL_OK) snprintf(r.message, sizeof r.message, "%s", vl_world_status(b.w)->message);
    r.hash = vl_world_hash(b.w);
    bench_world_close(&b);
    return r;
}

static double peak_rss_mb(void)
{
    struct rusage ru;
    getrusage(RUSAGE_SELF, &ru);
    return (double)ru.ru_maxrss / 1024.0; /* ru_maxrss is in KiB on Linux */
}

/* Case "scaling" (see the top of the file). */
#define SCALING_SIZES 3
static int run_scaling(const bench_case *c, int reps, uint64_t warm, uint64_t timed)
{
    const char *label = c->observables ? "sampled" : "scale"; /* rows: label-1x, ... */
    static const double scale[SCALING_SIZES] = { 1.0, 10.0, 100.0 };
    bench_world b[SCALING_SIZES];
    size_t n[SCALING_SIZES];
    double bytes_per[SCALING_SIZES]; /* vl_world_size over N */
    uint64_t slice[SCALING_SIZES];
    double cpu[SCALING_SIZES][BENCH_MAX_REPS], wall[SCALING_SIZES][BENCH_MAX_REPS];
    const uint64_t big = timed / (uint64_t)reps;
    if (big == 0) {
        fprintf(stderr, "bench_speed: scaling: --timed must be at least --reps\n");
        return 2;
    }
    for (int k = 0; k < SCALING_SIZES; k++) {
        vl_scene s = scene_of(c, scale[k]);
        vl_status st;
        if (bench_world_open(&b[k], &s, &st) != 0) {
            printf("%s-%gx\tFAILED\t%s\n", label, scale[k], st.message);
            return 1;
        }
        n[k] = vl_world_particles(b[k].w).n;
        bytes_per[k] = (double)vl_world_size(&s) / (double)n[k];
        slice[k] = big * (uint64_t)llround(scale[SCALING_SIZES - 1] / scale[k]);
        if (vl_world_step(b[k].w, warm) != VL_OK) {
            printf("%s-%gx\tFAILED\t%s\n", label, scale[k], vl_world_status(b[k].w)->message);
            return 1;
        }
    }
    for (int r = 0; r < reps; r++) {
        for (int q = 0; q < SCALING_SIZES; q++) {
            const int k = r % 2 ? SCALING_SIZES - 1 - q : q;
            double t0 = bench_now_s(), c0 = bench_cpu_s();
            vl_code code = vl_world_step(b[k].w, slice[k]);
            double t1 = bench_now_s(), c1 = bench_cpu_s();
            if (code != VL_OK) {
                printf("%s-%gx\tFAILED\t%s\n", label, scale[k], vl_world_status(b[k].w)->message);
                return 1;
            }
            const double ps = (double)n[k] * (double)slice[k];
            cpu[k][r] = 1e9 * (c1 - c0) / ps; /* ns per particle-step */
            wall[k][r] = ps / (t1 - t0);
        }
    }
    double ratio[SCALING_SIZES][BENCH_MAX_REPS];
    for (int k = 0; k < SCALING_SIZES; k++)
        for (int r = 0; r < reps; r++) ratio[k][r] = cpu[k][r] / cpu[0][r];
    for (int k = 0; k < SCALING_SIZES; k++) {
        double lo = wall[k][0], hi = wall[k][0], ns[BENCH_MAX_REPS];
        for (int r = 0; r < reps; r++) {
            if (wall[k][r] < lo) lo = wall[k][r];
            if (wall[k][r] > hi) hi = wall[k][r];
            ns[r] = cpu[k][r];
        }
        const double med_ns = bench_median(ns, reps), med_wall = bench_median(wall[k], reps);
        printf("%s-%gx\t%zu\t%llu\t%llu\t%d\t%.3f\t%.4g\t%.4g\t%.4g\t%.4g\t%.1f\t%.0f\t%016llx\n",
               label, scale[k], n[k], (unsigned long long)warm, (unsigned long long)(slice[k] * (uint64_t)reps),
               reps, med_ns, 1e9 / med_ns, med_wall, lo, hi, peak_rss_mb(),
               bytes_per[k], (unsigned long long)vl_world_hash(b[k].w));
    }
    /* bench_median sorts: the rounds' 100x/1x come out in order */
    printf("%s-paired\t%.4f\t%.4f\t", label, bench_median(ratio[1], reps), bench_median(ratio[2], reps));
    for (int r = 0; r < reps; r++) printf("%s%.2f", r ? " " : "", ratio[2][r]);
    printf("\n");
    for (int k = 0; k < SCALING_SIZES; k++) bench_world_close(&b[k]);
    return 0;
}

static void usage(void)
{
    fprintf(stderr, "usage: bench_speed CASE [--reps N] [--warm STEPS] [--timed STEPS] [--scale S]\n"
                    "       bench_speed --list\n");
    exit(2);
}

int main(int argc, char **argv)
{
    if (argc < 2) usage();
    if (!strcmp(argv[1], "--list")) {
        for (size_t i = 0; i < N_CASES; i++) printf("%-20s %s\n", cases[i].name, cases[i].what);
        return 0;
    }
    const bench_case *c = NULL;
    for (size_t i = 0; i < N_CASES; i++)
        if (!strcmp(argv[1], cases[i].name)) c = &cases[i];
    if (!c) usage();
    int reps = 5;
    double scale = 1.0;
    int64_t warm = -1, timed = -1;
    for (int i = 2; i + 1 < argc; i += 2) {
        if (!strcmp(argv[i], "--reps")) reps = atoi(argv[i + 1]);
        else if (!strcmp(argv[i], "--warm")) warm = atoll(argv[i + 1]);
        else if (!strcmp(argv[i], "--timed")) timed = atoll(argv[i + 1]);
        else if (!strcmp(argv[i], "--scale")) scale = atof(argv[i + 1]);
        else usage();
    }
    if (reps < 1 || reps > BENCH_MAX_REPS || scale <= 0.0) usage();
    vl_scene s = scene_of(c, scale);
    /* the LAMMPS protocol by default: one vibration period untimed, two timed */
    uint64_t period = (uint64_t)llround(1.0 / (s.frequency_Hz * vl_scene_dt(&s)));
    if (warm < 0) warm = (int64_t)period;
    if (timed < 0) timed = 2 * (int64_t)period;
    int64_t n = vl_scene_count(&s, 0) + vl_scene_count(&s, 1);
    double bytes_per = (double)vl_world_size(&s) / (double)n;

    if (!strncmp(c->name, "scaling", strlen("scaling"))) {
        if (scale != 1.0) usage();
        return run_scaling(c, reps, (uint64_t)warm, (uint64_t)timed);
    }
    if (!strcmp(c->name, "threads")) {
        double rate[2];
        uint64_t hash[2];
        for (int t = 0; t < 2; t++) {
            s.threads = t + 1;
            double v[BENCH_MAX_REPS];
            run_result r;
            for (int k = 0; k < reps; k++) {
                r = run_once(&s, (uint64_t)warm, (uint64_t)timed);
                if (r.code != VL_OK) {
                    printf("threads\tFAILED\t%s\n", r.message);
                    return 1;
                }
                v[k] = r.rate;
            }
            rate[t] = bench_median(v, reps);
            hash[t] = r.hash;
        }
        printf("threads\t%lld\t%lld\t%d\t%.3f\t%.4g\t%.4g\t%016llx\t%016llx\t%s\n", (long long)n,
               (long long)timed, reps, 1e9 / rate[1], rate[0], rate[1],
               (unsigned long long)hash[0], (unsigned long long)hash[1],
               hash[0] == hash[1] ? "equal" : "DIFFER");
        return hash[0] == hash[1] ? 0 : 1;
    }

    double v[BENCH_MAX_REPS], vc[BENCH_MAX_REPS];
    run_result r;
    uint64_t first_hash = 0;
    int same = 1;
    for (int k = 0; k < reps; k++) {
        r = run_once(&s, (uint64_t)warm, (uint64_t)timed);
        if (r.code != VL_OK) {
            printf("%s\tFAILED\t%s\n", c->name, r.message);
            return 1;
        }
        v[k] = r.rate;
        vc[k] = r.cpu_rate;
        if (k == 0) first_hash = r.hash;
        else if (r.hash != first_hash) same = 0;
    }
    double lo = v[0], hi = v[0];
    for (int k = 1; k < reps; k++) {
        if (v[k] < lo) lo = v[k];
        if (v[k] > hi) hi = v[k];
    }
    double med = bench_median(v, reps), med_cpu = bench_median(vc, reps);
    fprintf(stderr, "bench_speed: %s: scene %s, scene hash %016llx\n", c->name, scene_source,
            (unsigned long long)vl_scene_hash(&s));
    /* case N warm timed reps ns/ps(cpu) ps/s(cpu) ps/s(wall) min max rss_MB bytes/particle hash */
    printf("%s\t%lld\t%lld\t%lld\t%d\t%.3f\t%.4g\t%.4g\t%.4g\t%.4g\t%.1f\t%.0f\t%016llx%s\n", c->name,
           (long long)n, (long long)warm, (long long)timed, reps, 1e9 / med_cpu, med_cpu, med, lo, hi,
           peak_rss_mb(), bytes_per, (unsigned long long)r.hash, same ? "" : " (hash varied!)");
    return same ? 0 : 1;
}
