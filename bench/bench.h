/* bench.h -- scenes and helpers shared by the benchmark programs
 * (bench_speed.c, bench_accuracy.c, bench_stress.c). Header-only: each
 * benchmark is one translation unit linked against libvlayer. */
#ifndef VL_BENCH_H
#define VL_BENCH_H

#include "vlayer.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

/* The paper's common parameters (docs/presets.md). */
#define BENCH_R_LARGE_M 4.0e-3          /* large radius [m] */
#define BENCH_SIZE_RATIO 3.33           /* r_L / r_s [1] */
#define BENCH_GAP_M 9.2e-3              /* plate gap h = 2.3 r_L [m] */
#define BENCH_STEEL_KG_M3 7800.0        /* steel density [kg/m^3] */
#define BENCH_NU_HZ 30.0                /* drive frequency [Hz] */
#define BENCH_GAMMA 3.5                 /* drive strength [1] */

/* The LAMMPS parity scene (bench/lammps/in.parity, presets/lammps-parity.ini). */
#define PARITY_BOX_M 0.180              /* L = 45 r_L [m] */
#define PARITY_N_LARGE 147
#define PARITY_N_SMALL 3285
#define PARITY_STIFFNESS_N_M 4.0e6      /* one k_n for every contact [N/m] */
#define PARITY_STEPS_PER_PERIOD 79760   /* dt = 1 / (30 Hz * 79760) */

/* The fig2 scene (docs/presets.md): L = 160 mm, 116 large + 2595 small. */
#define FIG2_BOX_M 0.160
#define FIG2_N_LARGE 116
#define FIG2_N_SMALL 2595

/* Wall clock [s]. */
static inline double bench_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* CPU time of this process [s]: the machine is shared, and time spent
 * descheduled is not the program's cost. Equals the wall time on an idle
 * core for a single-threaded run. */
static inline double bench_cpu_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

/* lammps-parity, built in C (same numbers as presets/lammps-parity.ini).
 * `scale` multiplies the box area (and the counts) at the same densities. */
static inline vl_scene bench_scene_parity(double scale)
{
    vl_scene s = vl_scene_default();
    double side = sqrt(scale);
    s.lx_m = s.ly_m = PARITY_BOX_M * side;
    s.gap_m = BENCH_GAP_M;
    s.frequency_Hz = BENCH_NU_HZ;
    s.gamma = BENCH_GAMMA;
    s.species[0] = (vl_species){ BENCH_R_LARGE_M, BENCH_STEEL_KG_M3,
                                 (int64_t)llround(PARITY_N_LARGE * scale), 0.0 };
    s.species[1] = (vl_species){ BENCH_R_LARGE_M / BENCH_SIZE_RATIO, BENCH_STEEL_KG_M3,
                                 (int64_t)llround(PARITY_N_SMALL * scale), 0.0 };
    s.stiffness_N_m = PARITY_STIFFNESS_N_M;
    s.restitution = s.restitution_wall = 0.9;
    s.tangential = VL_TANGENTIAL_HISTORY;
    s.tangential_stiffness = 2.0 / 7.0;
    s.tangential_damping = 0.5;
    s.friction = s.friction_wall = 0.2;
    s.dt_s = 1.0 / (BENCH_NU_HZ * PARITY_STEPS_PER_PERIOD);
    s.integrator = VL_INTEGRATOR_VERLET; /* LAMMPS's scheme, as the preset says */
    return s;
}

/* fig2-segregation, default contact model (t_c = 50 us for every pair type,
 * dt = t_c/50, regularised Coulomb friction). */
static inline vl_scene bench_scene_fig2(double scale)
{
    vl_scene s = vl_scene_default();
    double side = sqrt(scale);
    s.lx_m = s.ly_m = FIG2_BOX_M * side;
    s.species[0].count = (int64_t)llround(FIG2_N_LARGE * scale);
    s.species[1].count = (int64_t)llround(FIG2_N_SMALL * scale);
    return s;
}

/* Scales a scene's box area (and counts) by `scale` at the same densities. */
static inline void bench_scene_scale(vl_scene *s, double scale)
{
    double side = sqrt(scale);
    s->lx_m *= side;
    s->ly_m *= side;
    for (int k = 0; k < s->n_species; k++)
        if (s->species[k].count >= 0) s->species[k].count = (int64_t)llround(s->species[k].count * scale);
}

/* The scene of a preset file read through the one preset reader; returns 0,
 * or -1 (with *why) when the file cannot be read or is refused. */
static inline int bench_scene_preset(const char *path, vl_scene *out, char *why, size_t why_len)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        snprintf(why, why_len, "%s: cannot be read", path);
        return -1;
    }
    static char text[1 << 16];
    size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = '\0';
    vl_scene s = vl_scene_default();
    if (vl_preset_apply(&s, text, path, why, why_len) != VL_OK) return -1;
    *out = s;
    return 0;
}

/* A world in its own aligned block; exits with the core's message on error. */
typedef struct bench_world {
    vl_world *w;
    void *mem;
    size_t bytes;
} bench_world;

static inline int bench_world_open(bench_world *b, const vl_scene *s, vl_status *st_out)
{
    char msg[VL_MSG_LEN];
    vl_status st;
    memset(b, 0, sizeof *b);
    if (vl_scene_check(s, msg, sizeof msg) != VL_OK) {
        memset(&st, 0, sizeof st);
        st.code = VL_ERR_INPUT;
        snprintf(st.message, sizeof st.message, "%s", msg);
        if (st_out) *st_out = st;
        return -1;
    }
    b->bytes = vl_world_size(s);
    size_t rounded = (b->bytes + VL_WORLD_ALIGN - 1) / VL_WORLD_ALIGN * VL_WORLD_ALIGN;
    b->mem = aligned_alloc(VL_WORLD_ALIGN, rounded);
    if (!b->mem) {
        fprintf(stderr, "bench: out of memory (%zu bytes)\n", rounded);
        exit(1);
    }
    b->w = vl_world_init(b->mem, b->bytes, s, &st);
    if (!b->w) {
        free(b->mem);
        b->mem = NULL;
        if (st_out) *st_out = st;
        return -1;
    }
    return 0;
}

static inline void bench_world_close(bench_world *b)
{
    if (b->w) vl_world_destroy(b->w);
    free(b->mem);
    memset(b, 0, sizeof *b);
}

static inline int bench_cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

#define BENCH_MAX_REPS 64 /* repetitions a benchmark row may ask for */

static inline double bench_median(double *v, int n)
{
    qsort(v, (size_t)n, sizeof *v, bench_cmp_double);
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

#endif
