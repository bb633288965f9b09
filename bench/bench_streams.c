/* bench_streams.c -- how this machine streams memory in the pattern of the
 * step's passes: the same bytes per sphere (24 doubles, read and written)
 * laid out as 24 separate arrays (the engine's per-sphere arrays) or as 8
 * arrays of x, y, z triples, swept in blocks of 64 spheres as a fused pass
 * would, and one array at a time as separate passes do. At the size of
 * lammps-parity (3432 spheres) the data sits in cache; at 100x it does not.
 * Prints ns per sphere and the ratio 100x / 1x for each layout.
 *
 *   bench_streams [--reps N]
 *
 * It touches no vlayer code: it is the floor the engine's passes stand on. */
#include "bench.h"

#include <stdint.h>

#define DOUBLES_PER_SPHERE 24
#define SPHERES_1X 3432
#define SPHERES_100X 343200
#define BLOCK 64                    /* spheres per block in the fused sweep */
#define TOUCHED_BYTES_TARGET 4e9    /* bytes swept per measurement */

typedef struct layout {
    const char *name;
    int arrays;     /* separate arrays */
    int per_sphere; /* doubles of one sphere in each array */
    size_t block;   /* spheres per block: BLOCK, or all of them (one array at a time) */
} layout;

/* One sweep: every double of every sphere gets += 1 (read and written). */
static void sweep(double **a, const layout *L, size_t n)
{
    const size_t block = L->block ? L->block : n;
    for (size_t b = 0; b < n; b += block) {
        const size_t e = n - b > block ? b + block : n;
        for (int k = 0; k < L->arrays; k++) {
            double *p = a[k];
            for (size_t i = b * (size_t)L->per_sphere; i < e * (size_t)L->per_sphere; i++) p[i] += 1.0;
        }
    }
}

static double ns_per_sphere(const layout *L, size_t n, int reps)
{
    double *a[DOUBLES_PER_SPHERE];
    for (int k = 0; k < L->arrays; k++) {
        a[k] = aligned_alloc(64, n * (size_t)L->per_sphere * sizeof(double) + 64);
        if (!a[k]) { fprintf(stderr, "bench_streams: out of memory\n"); exit(1); }
        for (size_t i = 0; i < n * (size_t)L->per_sphere; i++) a[k][i] = (double)i;
    }
    const int sweeps = (int)(TOUCHED_BYTES_TARGET / ((double)n * DOUBLES_PER_SPHERE * 8.0)) + 1;
    double v[BENCH_MAX_REPS];
    sweep(a, L, n); /* warm */
    for (int r = 0; r < reps; r++) {
        double t0 = bench_now_s();
        for (int s = 0; s < sweeps; s++) sweep(a, L, n);
        v[r] = (bench_now_s() - t0) / ((double)sweeps * (double)n) * 1e9;
    }
    double check = 0.0;
    for (int k = 0; k < L->arrays; k++) {
        check += a[k][n / 2];
        free(a[k]);
    }
    if (!(check > 0.0)) fprintf(stderr, "bench_streams: bad sweep\n");
    return bench_median(v, reps);
}

int main(int argc, char **argv)
{
    int reps = 3;
    for (int i = 1; i + 1 < argc; i += 2)
        if (!strcmp(argv[i], "--reps")) reps = atoi(argv[i + 1]);
    if (reps < 1 || reps > BENCH_MAX_REPS) {
        fprintf(stderr, "usage: bench_streams [--reps 1..%d]\n", BENCH_MAX_REPS);
        return 2;
    }
    const layout layouts[] = {
        { "24 arrays, blocks of 64", 24, 1, BLOCK },
        { "8 triples, blocks of 64", 8, 3, BLOCK },
        { "24 arrays, one at a time", 24, 1, 0 },
    };
    printf("# bench_streams: %d doubles per sphere read and written, median of %d\n",
           DOUBLES_PER_SPHERE, reps);
    printf("# %-26s %12s %12s %8s\n", "layout", "ns/sphere 1x", "ns/sphere 100x", "100x/1x");
    for (size_t k = 0; k < sizeof layouts / sizeof layouts[0]; k++) {
        double t1 = ns_per_sphere(&layouts[k], SPHERES_1X, reps);
        double t100 = ns_per_sphere(&layouts[k], SPHERES_100X, reps);
        printf("  %-26s %12.3f %12.3f %8.2f\n", layouts[k].name, t1, t100, t100 / t1);
    }
    return 0;
}
