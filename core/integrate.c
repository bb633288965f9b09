/* integrate.c -- the half kicks and the drift of velocity Verlet, in the
 * variants the step chooses from: free spheres (gravity alone), marked ones,
 * with or without spin and predictions, closing the previous step's kick or
 * not. */
#include "internal.h"

#include <string.h>

/* The loops over spheres take their arrays as restrict parameters: that is
 * what lets the compiler vectorise them (restrict on locals is not used). */

/* The species' inverse inertias, copied into locals (the loops then select
 * between values, which gcc 12 vectorises, where a table lookup it does not). */
typedef struct inv_by_species {
    double t[VL_MAX_SPECIES];
} inv_by_species;

static inv_by_species inertia_table(const vl_world *w)
{
    inv_by_species t;
    memcpy(t.t, w->species_inv_inertia, sizeof t.t);
    return t;
}

/* The inverse mass of sphere i from inv, or, inv NULL, its species'
 * inverse inertia from tab (the inertia is not kept per sphere). */
static inline __attribute__((always_inline)) double
inverse_of(const double *restrict inv, const uint8_t *restrict species, inv_by_species tab,
           size_t i)
{
    if (inv) return inv[i];
    const int k = species[i];
    return k == 0 ? tab.t[0] : k == 1 ? tab.t[1] : k == 2 ? tab.t[2] : tab.t[3];
}

/* v += (dt/2) f / m over one set of three components. */
static void kick3(size_t n, double h, double *restrict vx, double *restrict vy,
                  double *restrict vz, const double *restrict fx, const double *restrict fy,
                  const double *restrict fz, const double *restrict inv_m,
                  const uint8_t *restrict species, inv_by_species tab)
{
    for (size_t i = 0; i < n; i++) {
        double s = h * inverse_of(inv_m, species, tab, i);
        vx[i] += s * fx[i];
        vy[i] += s * fy[i];
        vz[i] += s * fz[i];
    }
}

/* Half kick of velocities (and spins) of spheres [b, e) by the current forces. */
static void kick_range(vl_world *w, bool spin, size_t b, size_t e)
{
    vl_arrays *a = &w->a;
    const double h = 0.5 * w->dt;
    kick3(e - b, h, a->vx + b, a->vy + b, a->vz + b, a->fx + b, a->fy + b, a->fz + b,
          a->inv_mass + b, a->species + b, inertia_table(w));
    if (spin)
        kick3(e - b, h, a->wx + b, a->wy + b, a->wz + b, a->tx + b, a->ty + b, a->tz + b, NULL,
              a->species + b, inertia_table(w));
}

void vl__kick(vl_world *w, bool spin) { kick_range(w, spin, 0, w->n); }

/* One component's opening half kick v + s f, after the previous step's
 * closing one when `closing` (the same two roundings as two passes, so the
 * same bits). */
static inline __attribute__((always_inline)) double
kick_open(double v, double s, double f, const bool closing)
{
    if (closing) v += s * f;
    return v + s * f;
}

/* The opening half kick of three components (kick_open) and,
 * given p, the prediction p = v(t+dt/2) + dt/2 a(t) of v(t+dt) from the same
 * forces. */
static inline __attribute__((always_inline)) void
kick3_open(size_t n, double h, double *restrict vx, double *restrict vy, double *restrict vz,
           const double *restrict fx, const double *restrict fy, const double *restrict fz,
           const double *restrict inv_m, const uint8_t *restrict species, inv_by_species tab,
           double *restrict px, double *restrict py, double *restrict pz, const bool closing,
           const bool predict)
{
    for (size_t i = 0; i < n; i++) {
        double s = h * inverse_of(inv_m, species, tab, i);
        double ux = kick_open(vx[i], s, fx[i], closing), uy = kick_open(vy[i], s, fy[i], closing),
               uz = kick_open(vz[i], s, fz[i], closing);
        vx[i] = ux; vy[i] = uy; vz[i] = uz;
        if (predict) { px[i] = ux + s * fx[i]; py[i] = uy + s * fy[i]; pz[i] = uz + s * fz[i]; }
    }
}

static void kick3_any(size_t n, double h, double *vx, double *vy, double *vz, const double *fx,
                      const double *fy, const double *fz, const double *inv_m,
                      const uint8_t *species, inv_by_species tab, double *px, double *py,
                      double *pz, bool closing)
{
#define OPEN(c, p) kick3_open(n, h, vx, vy, vz, fx, fy, fz, inv_m, species, tab, px, py, pz, c, p)
    if (px) {
        if (closing) OPEN(true, true);
        else OPEN(false, true);
    } else {
        if (closing) OPEN(true, false);
        else OPEN(false, false);
    }
#undef OPEN
}

/* Velocities and spins in one loop (the same arithmetic as two kick3_open
 * without prediction): one sweep of memory instead of two where the arrays
 * do not fit in cache (lammps-parity at 100x N: 4 % faster). With the
 * predictions too, a loop over 22 arrays is slower than two over 10. */
static inline __attribute__((always_inline)) void
kick6_open(size_t n, double h, double *restrict vx, double *restrict vy, double *restrict vz,
           const double *restrict fx, const double *restrict fy, const double *restrict fz,
           const double *restrict inv_m, double *restrict wx, double *restrict wy,
           double *restrict wz, const double *restrict tx, const double *restrict ty,
           const double *restrict tz, const uint8_t *restrict species, inv_by_species inv_i,
           const bool closing)
{
    for (size_t i = 0; i < n; i++) {
        const double s = h * inv_m[i], q = h * inverse_of(NULL, species, inv_i, i);
        vx[i] = kick_open(vx[i], s, fx[i], closing);
        vy[i] = kick_open(vy[i], s, fy[i], closing);
        vz[i] = kick_open(vz[i], s, fz[i], closing);
        wx[i] = kick_open(wx[i], q, tx[i], closing);
        wy[i] = kick_open(wy[i], q, ty[i], closing);
        wz[i] = kick_open(wz[i], q, tz[i], closing);
    }
}

/* Drift by dt. Returns VL_DRIFT_FAST: some move above the health limit (or
 * NaN); VL_DRIFT_MOVED: some displacement since the last rebuild above half the
 * skin; VL_DRIFT_OVER: some move above the move bound (bound2 its square). */
static int drift3(size_t n, double dt, double lim2, double half_skin2, double bound2,
                  double *restrict x, double *restrict y, double *restrict z,
                  const double *restrict vx, const double *restrict vy,
                  const double *restrict vz, const double *restrict x0,
                  const double *restrict y0, const double *restrict z0)
{
    /* flags kept as selects between doubles: that form vectorises (gcc 12
     * leaves an integer OR scalar) and, unlike a count, carries no chain of
     * in-order floating-point additions from one sphere to the next */
    double fast = 0.0, moved = 0.0, over = 0.0;
    for (size_t i = 0; i < n; i++) {
        double dx = dt * vx[i], dy = dt * vy[i], dz = dt * vz[i];
        const double d2 = dx * dx + dy * dy + dz * dz;
        fast = d2 <= lim2 ? fast : 1.0; /* NaN counts too */
        over = d2 <= bound2 ? over : 1.0;
        double nx = x[i] + dx, ny = y[i] + dy, nz = z[i] + dz;
        x[i] = nx;
        y[i] = ny;
        z[i] = nz;
        double ex = nx - x0[i], ey = ny - y0[i], ez = nz - z0[i];
        moved = ex * ex + ey * ey + ez * ez > half_skin2 ? 1.0 : moved;
    }
    return (fast != 0.0 ? VL_DRIFT_FAST : 0) | (moved != 0.0 ? VL_DRIFT_MOVED : 0) |
           (over != 0.0 ? VL_DRIFT_OVER : 0);
}

/* Kick and drift of spheres that the last force pass left with gravity
 * alone (unmarked): f = (0, 0, fz) and no torque, so the kicks add +0 to
 * vx, vy and the spin, which leaves them as they are (no velocity or spin is
 * ever -0: see canonical_zero, world.c), and only vz moves. With predictions (px, not
 * NULL), p = v + (h/m) f is vx, vy and vz + (h/m) fz, and the predicted spin
 * is the spin already (VL_MARK_STALE). The same arithmetic as
 * kick6_open/kick3_open then drift3 for those spheres, so the same bits,
 * from about half the memory traffic: f, the torque, the spin and the
 * inverse inertia are not read, and vx, vy, the spin not written. This is
 * one such sphere's (for kick_drift_free and kick_drift_untested); it
 * returns the square of its move [m^2]. No restrict here: on an inlined
 * helper's parameters it stops gcc 12 vectorising the callers' loops (their
 * own restrict pointers say the arrays do not overlap). */
static inline __attribute__((always_inline)) double
free_kick_drift(size_t i, double dt, double *x, double *y, double *z, const double *vx,
                const double *vy, double *vz, const double *dvz, double *px, double *py,
                double *pz, const bool closing, const bool predict)
{
    double uz = vz[i];
    if (closing) uz += dvz[i];
    uz += dvz[i];
    vz[i] = uz;
    if (predict) { px[i] = vx[i]; py[i] = vy[i]; pz[i] = uz + dvz[i]; }
    const double dx = dt * vx[i], dy = dt * vy[i], dz = dt * uz;
    x[i] += dx;
    y[i] += dy;
    z[i] += dz;
    return dx * dx + dy * dy + dz * dz;
}

/* free_kick_drift over n spheres, with drift3's speed and displacement tests. */
static inline __attribute__((always_inline)) int
kick_drift_free(size_t n, double dt, double lim2, double half_skin2, double *restrict x,
                double *restrict y, double *restrict z, const double *restrict vx,
                const double *restrict vy, double *restrict vz, const double *restrict dvz,
                double *restrict px, double *restrict py, double *restrict pz,
                const double *restrict x0, const double *restrict y0,
                const double *restrict z0, const bool closing, const bool predict)
{
    double fast = 0.0, moved = 0.0; /* as in drift3 */
    for (size_t i = 0; i < n; i++) {
        const double d2 = free_kick_drift(i, dt, x, y, z, vx, vy, vz, dvz, px, py, pz, closing,
                                          predict);
        fast = d2 <= lim2 ? fast : 1.0;
        double ex = x[i] - x0[i], ey = y[i] - y0[i], ez = z[i] - z0[i];
        moved = ex * ex + ey * ey + ez * ez > half_skin2 ? 1.0 : moved;
    }
    return (fast != 0.0 ? VL_DRIFT_FAST : 0) | (moved != 0.0 ? VL_DRIFT_MOVED : 0);
}

/* The displacement test alone, for n spheres already drifted. */
static int displaced(size_t n, double half_skin2, const double *x, const double *y,
                     const double *z, const double *x0, const double *y0, const double *z0)
{
    double moved = 0.0;
    for (size_t i = 0; i < n; i++) {
        double ex = x[i] - x0[i], ey = y[i] - y0[i], ez = z[i] - z0[i];
        moved = ex * ex + ey * ey + ez * ez > half_skin2 ? 1.0 : moved;
    }
    return moved != 0.0 ? VL_DRIFT_MOVED : 0;
}

/* Spheres per block of the free-sphere test: one cache line of doubles, and
 * one 8-byte word of contact_mark; also the blocks of move_over. */
#define FREE_BLOCK 8
_Static_assert(FREE_BLOCK == VL_PLATE_BLOCK, "move_over is kept per plate block");

/* True when none of the FREE_BLOCK spheres from `mark` is marked. */
static inline bool block_free(const uint8_t *mark)
{
    uint64_t word;
    memcpy(&word, mark, sizeof word);
    return word == 0;
}

static int kick_drift_full(vl_world *w, bool spin, bool closing, size_t b, size_t e);

/* kick_drift_free over the unmarked spheres [i, j), the variant's flags made
 * constants. */
static int free_run(vl_world *w, size_t i, size_t j, bool closing)
{
    vl_arrays *a = &w->a;
    const bool pred = a->px != NULL;
    const double lim2 = w->step_limit * w->step_limit, half_skin2 = 0.25 * w->skin * w->skin;
#define FREE(closing, predict)                                                                 \
    kick_drift_free(j - i, w->dt, lim2, half_skin2, a->x + i, a->y + i, a->z + i, a->vx + i,    \
                    a->vy + i, a->vz + i, a->free_dvz + i, pred ? a->px + i : NULL,             \
                    pred ? a->py + i : NULL, pred ? a->pz + i : NULL, a->x0 + i, a->y0 + i,     \
                    a->z0 + i, closing, predict)
    if (pred) return closing ? FREE(true, true) : FREE(false, true);
    return closing ? FREE(true, false) : FREE(false, false);
#undef FREE
}

/* kick_drift_free without the displacement test, block by block from x (a
 * block start), for at most nblk blocks: it stops before a block already
 * marked in `over`, or after one that moved more than the bound in this step
 * (*hit; drifted, and its test is the caller's). Returns the blocks drifted. */
static inline __attribute__((always_inline)) size_t
kick_drift_untested(size_t nblk, double dt, double lim2, double bound2, double *restrict x,
                    double *restrict y, double *restrict z, const double *restrict vx,
                    const double *restrict vy, double *restrict vz,
                    const double *restrict dvz, double *restrict px, double *restrict py,
                    double *restrict pz, const uint8_t *restrict over, int *flags, bool *hit,
                    const bool closing, const bool predict)
{
    double fast = 0.0, o = 0.0;
    size_t b = 0;
    while (b < nblk && !over[b]) {
        for (size_t k = 0; k < FREE_BLOCK; k++) {
            const double d2 = free_kick_drift(b * FREE_BLOCK + k, dt, x, y, z, vx, vy, vz, dvz,
                                              px, py, pz, closing, predict);
            fast = d2 <= lim2 ? fast : 1.0;
            o = d2 <= bound2 ? o : 1.0;
        }
        b++;
        if (o != 0.0) break;
    }
    *hit = o != 0.0;
    if (fast != 0.0) *flags |= VL_DRIFT_FAST;
    return b;
}

/* Unmarked blocks [i, j) (from a multiple of FREE_BLOCK) in the first
 * bound_steps steps after a rebuild: a block none of whose moves since has
 * been above move_bound skips the displacement test, which cannot fire (see
 * set_move_bound, neighbour.c), and so does not read x0 (a quarter of the
 * free sphere's traffic); a block moving more than that in this step takes
 * the test after all, and every step until the next rebuild. Same flags,
 * so the same rebuilds and bits, as the test everywhere. */
static int free_run_bounded(vl_world *w, size_t i, size_t j, bool closing)
{
    vl_arrays *a = &w->a;
    uint8_t *over = a->move_over;
    const bool pred = a->px != NULL;
    const double dt = w->dt, lim2 = w->step_limit * w->step_limit,
                 half_skin2 = 0.25 * w->skin * w->skin, bound2 = w->move_bound * w->move_bound;
    int flags = 0;
    while (i < j) {
        bool hit = false;
#define UNTESTED(closing, predict)                                                            \
    kick_drift_untested((j - i) / FREE_BLOCK, dt, lim2, bound2, a->x + i, a->y + i, a->z + i,  \
                        a->vx + i, a->vy + i, a->vz + i, a->free_dvz + i,                      \
                        pred ? a->px + i : NULL, pred ? a->py + i : NULL,                      \
                        pred ? a->pz + i : NULL, over + i / FREE_BLOCK, &flags, &hit, closing, \
                        predict)
        size_t done;
        if (pred) done = closing ? UNTESTED(true, true) : UNTESTED(false, true);
        else done = closing ? UNTESTED(true, false) : UNTESTED(false, false);
#undef UNTESTED
        i += done * FREE_BLOCK;
        if (hit) {
            const size_t k = i - FREE_BLOCK;
            over[k / FREE_BLOCK] = 1;
            flags |= displaced(FREE_BLOCK, half_skin2, a->x + k, a->y + k, a->z + k, a->x0 + k,
                               a->y0 + k, a->z0 + k);
        }
        size_t m = i;
        while (m < j && over[m / FREE_BLOCK]) m += FREE_BLOCK;
        if (m > i) flags |= free_run(w, i, m, closing);
        i = m;
    }
    return flags;
}

/* Opening half kick (with `closing`, also the previous step's closing half
 * kick) and drift by dt of spheres [b, e) (b a multiple of FREE_BLOCK), then
 * the marked ones' forces reset (vl__forces_reset) while they are in cache.
 * Returns drift3's VL_DRIFT_FAST and VL_DRIFT_MOVED. Runs of unmarked blocks take
 * kick_drift_free (in a dilute layer almost all of them: lammps-parity has 1 %
 * of its blocks marked); they have nothing to reset. */
int vl__kick_drift(vl_world *w, bool spin, bool closing, size_t b, size_t e)
{
    vl_arrays *a = &w->a;
    if (w->shortcuts_off) {
        const int flags = kick_drift_full(w, spin, closing, b, e);
        vl__forces_reset(w, b, e);
        return flags & ~VL_DRIFT_OVER;
    }
    const bool bounded = w->move_bound > 0.0 && w->step - w->rebuild_step < w->bound_steps;
    int flags = 0;
    size_t i = b;
    while (i < e) {
        size_t j = i;
        while (j + FREE_BLOCK <= e && block_free(&a->contact_mark[j])) j += FREE_BLOCK;
        if (j > i) {
            flags |= bounded ? free_run_bounded(w, i, j, closing) : free_run(w, i, j, closing);
            i = j;
        }
        /* then marked blocks up to the next free one (or the end) */
        while (j < e && !(j + FREE_BLOCK <= e && block_free(&a->contact_mark[j])))
            j = j + FREE_BLOCK < e ? j + FREE_BLOCK : e;
        if (j > i) {
            const int f = kick_drift_full(w, spin, closing, i, j);
            if (bounded && (f & VL_DRIFT_OVER))
                for (size_t k = i; k < j; k += FREE_BLOCK) a->move_over[k / FREE_BLOCK] = 1;
            flags |= f & ~VL_DRIFT_OVER;
            vl__forces_reset(w, i, j);
            i = j;
        }
    }
    return flags;
}

/* vl__kick_drift for every sphere of [b, e), marked or not. */
static int kick_drift_full(vl_world *w, bool spin, bool closing, size_t b, size_t e)
{
    vl_arrays *a = &w->a;
    const double h = 0.5 * w->dt;
    const size_t m = e - b;
    const bool pred = a->px != NULL;
    if (spin && !pred) {
#define KICK6(closing)                                                                       \
    kick6_open(m, h, a->vx + b, a->vy + b, a->vz + b, a->fx + b, a->fy + b, a->fz + b,         \
               a->inv_mass + b, a->wx + b, a->wy + b, a->wz + b, a->tx + b, a->ty + b,         \
               a->tz + b, a->species + b, inertia_table(w), closing)
        if (closing) KICK6(true);
        else KICK6(false);
#undef KICK6
    } else {
        kick3_any(m, h, a->vx + b, a->vy + b, a->vz + b, a->fx + b, a->fy + b, a->fz + b,
                  a->inv_mass + b, a->species + b, inertia_table(w), pred ? a->px + b : NULL,
                  pred ? a->py + b : NULL, pred ? a->pz + b : NULL, closing);
        if (spin)
            kick3_any(m, h, a->wx + b, a->wy + b, a->wz + b, a->tx + b, a->ty + b, a->tz + b,
                      NULL, a->species + b, inertia_table(w), pred ? a->pwx + b : NULL,
                      pred ? a->pwy + b : NULL, pred ? a->pwz + b : NULL, closing);
    }
    return drift3(m, w->dt, w->step_limit * w->step_limit, 0.25 * w->skin * w->skin,
                  w->move_bound * w->move_bound, a->x + b, a->y + b, a->z + b, a->vx + b,
                  a->vy + b, a->vz + b, a->x0 + b, a->y0 + b, a->z0 + b);
}
