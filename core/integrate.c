/* integrate.c -- the half kicks and the drift of velocity Verlet, in the
 * variants the step chooses from: free spheres (gravity alone), marked ones,
 * with or without spin and predictions, closing the previous step's kick or
 * not. */
#include "internal.h"

#include <assert.h>
#include <string.h>

/* The loops over spheres take their arrays as restrict pointers, parameters
 * or fields of the structs below passed by value: that is what lets the
 * compiler vectorise them (restrict on locals is not used). */

/* The three components of one per-sphere quantity, indexed by slot. */
typedef struct vec3 {
    double *restrict x, *restrict y, *restrict z;
} vec3;
typedef struct cvec3 {
    const double *restrict x, *restrict y, *restrict z;
} cvec3;

/* The species' inverse inertias, copied into locals (the loops then select
 * between values, which gcc 12 vectorises, where a table lookup it does not). */
typedef struct inv_by_species {
    double t[VL_MAX_SPECIES];
} inv_by_species;

/* What a kick or drift reads and writes: the arrays (NULL where the scene has
 * none) and the step's constants. The loops take a range of slots [b, e). */
typedef struct span {
    vec3 pos;                  /* [m] */
    vec3 vel;                  /* [m/s] */
    vec3 spin;                 /* [rad/s] */
    cvec3 force;               /* [N] */
    cvec3 torque;              /* [N m]; NULL without friction */
    vec3 pvel, pspin;          /* predicted velocity and spin; NULL without predictions */
    cvec3 pos0;                /* positions at the last rebuild [m] */
    const double *restrict inv_mass; /* [1/kg] */
    const double *restrict free_dvz; /* the free sphere's half kick of vz [m/s] */
    const uint8_t *restrict species;
    inv_by_species inv_i;      /* [1/(kg m^2)] by species */
    double h, dt;              /* half step, step [s] */
    double lim2;               /* square of the largest move in one step [m^2] */
    double half_skin2;         /* square of half the skin [m^2] */
    double bound2;             /* square of the move bound [m^2] */
} span;

static cvec3 as_const(vec3 v) { return (cvec3){ v.x, v.y, v.z }; }

/* The same pointers without restrict, for a helper inlined into a loop
 * (free_kick_drift): restrict on its parameters stops gcc 12 vectorising the
 * loop; the caller's restrict says the arrays do not overlap. */
typedef struct ptr3 {
    double *x, *y, *z;
} ptr3;

static inline __attribute__((always_inline)) ptr3 plain(vec3 v) { return (ptr3){ v.x, v.y, v.z }; }

/* The span of the world's arrays and constants for this step. */
static span span_of(const vl_world *w)
{
    const vl_arrays *a = &w->a;
    span s;
    s.pos = (vec3){ a->x, a->y, a->z };
    s.vel = (vec3){ a->vx, a->vy, a->vz };
    s.spin = (vec3){ a->wx, a->wy, a->wz };
    s.force = (cvec3){ a->fx, a->fy, a->fz };
    s.torque = (cvec3){ a->tx, a->ty, a->tz };
    s.pvel = (vec3){ a->px, a->py, a->pz };
    s.pspin = (vec3){ a->pwx, a->pwy, a->pwz };
    s.pos0 = (cvec3){ a->x0, a->y0, a->z0 };
    s.inv_mass = a->inv_mass;
    s.free_dvz = a->free_dvz;
    s.species = a->species;
    memcpy(s.inv_i.t, w->species_inv_inertia, sizeof s.inv_i.t);
    s.h = 0.5 * w->dt;
    s.dt = w->dt;
    s.lim2 = w->step_limit * w->step_limit;
    s.half_skin2 = 0.25 * w->skin * w->skin;
    s.bound2 = w->move_bound * w->move_bound;
    return s;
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

/* One component's opening half kick v + s f, after the previous step's
 * closing one when `closing` (the same two roundings as two passes, so the
 * same bits); with neither, the closing half kick alone. */
static inline __attribute__((always_inline)) double
kick_open(double v, double s, double f, const bool closing)
{
    if (closing) v += s * f;
    return v + s * f;
}

/* The half kick of three components v by f (kick_open), with inverse masses
 * inv_m or, NULL, the species' inverse inertias, and, with `predict`, the
 * prediction p = v(t+dt/2) + dt/2 a(t) of v(t+dt) from the same forces. */
static inline __attribute__((always_inline)) void
kick3_open(size_t b, size_t e, double h, vec3 v, cvec3 f, const double *restrict inv_m,
           const uint8_t *restrict species, inv_by_species tab, vec3 p, const bool closing,
           const bool predict)
{
    for (size_t i = b; i < e; i++) {
        double s = h * inverse_of(inv_m, species, tab, i);
        double ux = kick_open(v.x[i], s, f.x[i], closing), uy = kick_open(v.y[i], s, f.y[i], closing),
               uz = kick_open(v.z[i], s, f.z[i], closing);
        v.x[i] = ux; v.y[i] = uy; v.z[i] = uz;
        if (predict) { p.x[i] = ux + s * f.x[i]; p.y[i] = uy + s * f.y[i]; p.z[i] = uz + s * f.z[i]; }
    }
}

/* The closing half kick of velocities (and spins) of every sphere. */
void vl__kick(vl_world *w, bool spin)
{
    const span s = span_of(w);
    kick3_open(0, w->n, s.h, s.vel, s.force, s.inv_mass, s.species, s.inv_i, s.pvel, false,
               false);
    if (spin)
        kick3_open(0, w->n, s.h, s.spin, s.torque, NULL, s.species, s.inv_i, s.pspin, false,
                   false);
}

/* Velocities and spins in one loop (the same arithmetic as two kick3_open
 * without prediction): one sweep of memory instead of two where the arrays
 * do not fit in cache (lammps-parity at 100x N: 4 % faster). With the
 * predictions too, a loop over 22 arrays is slower than two over 10. */
static inline __attribute__((always_inline)) void
kick6_open(size_t b, size_t e, double h, vec3 v, cvec3 f, const double *restrict inv_m, vec3 w,
           cvec3 t, const uint8_t *restrict species, inv_by_species inv_i, const bool closing)
{
    for (size_t i = b; i < e; i++) {
        const double s = h * inv_m[i], q = h * inverse_of(NULL, species, inv_i, i);
        v.x[i] = kick_open(v.x[i], s, f.x[i], closing);
        v.y[i] = kick_open(v.y[i], s, f.y[i], closing);
        v.z[i] = kick_open(v.z[i], s, f.z[i], closing);
        w.x[i] = kick_open(w.x[i], q, t.x[i], closing);
        w.y[i] = kick_open(w.y[i], q, t.y[i], closing);
        w.z[i] = kick_open(w.z[i], q, t.z[i], closing);
    }
}

/* Drift by dt. Returns VL_DRIFT_FAST: some move above the health limit (or
 * NaN); VL_DRIFT_MOVED: some displacement since the last rebuild above half the
 * skin; VL_DRIFT_OVER: some move above the move bound (bound2 its square). */
static inline __attribute__((always_inline)) int
drift3(size_t b, size_t e, double dt, double lim2, double half_skin2, double bound2, vec3 x,
       cvec3 v, cvec3 x0)
{
    /* flags kept as selects between doubles: that form vectorises (gcc 12
     * leaves an integer OR scalar) and, unlike a count, carries no chain of
     * in-order floating-point additions from one sphere to the next */
    double fast = 0.0, moved = 0.0, over = 0.0;
    for (size_t i = b; i < e; i++) {
        double dx = dt * v.x[i], dy = dt * v.y[i], dz = dt * v.z[i];
        const double d2 = dx * dx + dy * dy + dz * dz;
        fast = d2 <= lim2 ? fast : 1.0; /* NaN counts too */
        over = d2 <= bound2 ? over : 1.0;
        double nx = x.x[i] + dx, ny = x.y[i] + dy, nz = x.z[i] + dz;
        x.x[i] = nx;
        x.y[i] = ny;
        x.z[i] = nz;
        double ex = nx - x0.x[i], ey = ny - x0.y[i], ez = nz - x0.z[i];
        moved = ex * ex + ey * ey + ez * ez > half_skin2 ? 1.0 : moved;
    }
    return (fast != 0.0 ? VL_DRIFT_FAST : 0) | (moved != 0.0 ? VL_DRIFT_MOVED : 0) |
           (over != 0.0 ? VL_DRIFT_OVER : 0);
}

/* Kick and drift of spheres that the last force pass left with gravity
 * alone (unmarked): f = (0, 0, fz) and no torque, so the kicks add +0 to
 * vx, vy and the spin, which leaves them as they are (no velocity or spin is
 * ever -0: see canonical_zero, world.c), and only vz moves. With predictions,
 * p = v + (h/m) f is vx, vy and vz + (h/m) fz, and the predicted spin
 * is the spin already (VL_MARK_STALE). The same arithmetic as
 * kick6_open/kick3_open then drift3 for those spheres, so the same bits,
 * from about half the memory traffic: f, the torque, the spin and the
 * inverse inertia are not read, and vx, vy, the spin not written. This is
 * one such sphere's (for kick_drift_free and kick_drift_untested); it
 * returns the square of its move [m^2]. Plain pointers (ptr3): see plain. */
static inline __attribute__((always_inline)) double
free_kick_drift(size_t i, double dt, ptr3 x, ptr3 v, const double *dvz, ptr3 p,
                const bool closing, const bool predict)
{
    double uz = v.z[i];
    if (closing) uz += dvz[i];
    uz += dvz[i];
    v.z[i] = uz;
    if (predict) { p.x[i] = v.x[i]; p.y[i] = v.y[i]; p.z[i] = uz + dvz[i]; }
    const double dx = dt * v.x[i], dy = dt * v.y[i], dz = dt * uz;
    x.x[i] += dx;
    x.y[i] += dy;
    x.z[i] += dz;
    return dx * dx + dy * dy + dz * dz;
}

/* free_kick_drift over spheres [b, e), with drift3's speed and displacement tests. */
static inline __attribute__((always_inline)) int
kick_drift_free(size_t b, size_t e, const span s, const bool closing, const bool predict)
{
    double fast = 0.0, moved = 0.0; /* as in drift3 */
    for (size_t i = b; i < e; i++) {
        const double d2 = free_kick_drift(i, s.dt, plain(s.pos), plain(s.vel), s.free_dvz,
                                          plain(s.pvel), closing, predict);
        fast = d2 <= s.lim2 ? fast : 1.0;
        double ex = s.pos.x[i] - s.pos0.x[i], ey = s.pos.y[i] - s.pos0.y[i], ez = s.pos.z[i] - s.pos0.z[i];
        moved = ex * ex + ey * ey + ez * ez > s.half_skin2 ? 1.0 : moved;
    }
    return (fast != 0.0 ? VL_DRIFT_FAST : 0) | (moved != 0.0 ? VL_DRIFT_MOVED : 0);
}

/* The displacement test alone, for spheres [b, e) already drifted. */
static int displaced(size_t b, size_t e, double half_skin2, cvec3 x, cvec3 x0)
{
    double moved = 0.0;
    for (size_t i = b; i < e; i++) {
        double ex = x.x[i] - x0.x[i], ey = x.y[i] - x0.y[i], ez = x.z[i] - x0.z[i];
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

/* kick_drift_free without the displacement test, block by block from block
 * b to at most block e: it stops before a block already marked in `over`, or
 * after one that moved more than the bound in this step (*hit; drifted, and
 * its test is the caller's). Returns the block it stopped before. */
static inline __attribute__((always_inline)) size_t
kick_drift_untested(size_t b, size_t e, const span s, const uint8_t *restrict over, int *flags,
                    bool *hit, const bool closing, const bool predict)
{
    double fast = 0.0, o = 0.0;
    while (b < e && !over[b]) {
        /* unrolled at most 4 times: gcc 12 would otherwise unroll the 8
         * iterations completely before vectorising (in the variant without
         * predictions or closing kick), leaving them scalar; vectorised by
         * 2, the 4 that remain are unrolled */
#pragma GCC unroll 4
        for (size_t k = 0; k < FREE_BLOCK; k++) {
            const double d2 = free_kick_drift(b * FREE_BLOCK + k, s.dt, plain(s.pos),
                                              plain(s.vel), s.free_dvz, plain(s.pvel), closing,
                                              predict);
            fast = d2 <= s.lim2 ? fast : 1.0;
            o = d2 <= s.bound2 ? o : 1.0;
        }
        b++;
        if (o != 0.0) break;
    }
    *hit = o != 0.0;
    if (fast != 0.0) *flags |= VL_DRIFT_FAST;
    return b;
}

/* Every sphere of [b, e), marked or not: the kicks by the forces
 * (spin and velocity in one loop where there are no predictions), then
 * drift3. */
static inline __attribute__((always_inline)) int
kick_drift_all(size_t b, size_t e, const span *s, bool spin, const bool closing,
               const bool predict)
{
    if (spin && !predict) {
        kick6_open(b, e, s->h, s->vel, s->force, s->inv_mass, s->spin, s->torque, s->species,
                   s->inv_i, closing);
    } else {
        kick3_open(b, e, s->h, s->vel, s->force, s->inv_mass, s->species, s->inv_i, s->pvel,
                   closing, predict);
        if (spin)
            kick3_open(b, e, s->h, s->spin, s->torque, NULL, s->species, s->inv_i, s->pspin,
                       closing, predict);
    }
    return drift3(b, e, s->dt, s->lim2, s->half_skin2, s->bound2, s->pos, as_const(s->vel),
                  s->pos0);
}

/* The variants, generated once from their flags (predictions kept; the
 * previous step's closing half kick due), each with the flags constant. */
typedef struct variant {
    int (*free)(const span *s, size_t b, size_t e);
    size_t (*untested)(const span *s, size_t b, size_t e, const uint8_t *over, int *flags,
                       bool *hit);
    int (*all)(const span *s, size_t b, size_t e, bool spin);
} variant;

#define VARIANT(name, PREDICT, CLOSING)                                                      \
    static int free_##name(const span *s, size_t b, size_t e)                                \
    {                                                                                        \
        return kick_drift_free(b, e, *s, CLOSING, PREDICT);                                  \
    }                                                                                        \
    static size_t untested_##name(const span *s, size_t b, size_t e, const uint8_t *over,    \
                                  int *flags, bool *hit)                                     \
    {                                                                                        \
        return kick_drift_untested(b, e, *s, over, flags, hit, CLOSING, PREDICT);            \
    }                                                                                        \
    static int all_##name(const span *s, size_t b, size_t e, bool spin)                      \
    {                                                                                        \
        return kick_drift_all(b, e, s, spin, CLOSING, PREDICT);                              \
    }
VARIANT(open, false, false)
VARIANT(close_open, false, true)
VARIANT(open_predict, true, false)
VARIANT(close_open_predict, true, true)
#undef VARIANT

#define V(name) { free_##name, untested_##name, all_##name }
/* [predictions][closing] */
static const variant variants[2][2] = { { V(open), V(close_open) },
                                        { V(open_predict), V(close_open_predict) } };
#undef V

/* Unmarked blocks [i, j) (from a multiple of FREE_BLOCK) in the first
 * bound_steps steps after a rebuild: a block none of whose moves since has
 * been above move_bound skips the displacement test, which cannot fire (see
 * set_move_bound, neighbour.c), and so does not read x0 (a quarter of the
 * free sphere's traffic); a block moving more than that in this step takes
 * the test after all, and every step until the next rebuild. Same flags,
 * so the same rebuilds and bits, as the test everywhere. */
static int free_run_bounded(vl_world *w, const span *s, const variant *var, size_t i, size_t j)
{
    uint8_t *over = w->a.move_over;
    int flags = 0;
    while (i < j) {
        bool hit = false;
        i = var->untested(s, i / FREE_BLOCK, j / FREE_BLOCK, over, &flags, &hit) * FREE_BLOCK;
        if (hit) {
            const size_t k = i - FREE_BLOCK;
            over[k / FREE_BLOCK] = 1;
            flags |= displaced(k, i, s->half_skin2, as_const(s->pos), s->pos0);
        }
        size_t m = i;
        while (m < j && over[m / FREE_BLOCK]) m += FREE_BLOCK;
        if (m > i) flags |= var->free(s, i, m);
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
    assert(b % FREE_BLOCK == 0 && b <= e && e <= w->n); /* ranges own whole move_over blocks */
    const variant *var = &variants[a->px != NULL][closing];
    const span s = span_of(w);
    if (w->shortcuts_off) {
        const int flags = var->all(&s, b, e, spin);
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
            flags |= bounded ? free_run_bounded(w, &s, var, i, j) : var->free(&s, i, j);
            i = j;
        }
        /* then marked blocks up to the next free one (or the end) */
        while (j < e && !(j + FREE_BLOCK <= e && block_free(&a->contact_mark[j])))
            j = j + FREE_BLOCK < e ? j + FREE_BLOCK : e;
        if (j > i) {
            const int f = var->all(&s, i, j, spin);
            if (bounded && (f & VL_DRIFT_OVER))
                for (size_t k = i; k < j; k += FREE_BLOCK) a->move_over[k / FREE_BLOCK] = 1;
            flags |= f & ~VL_DRIFT_OVER;
            vl__forces_reset(w, i, j);
            i = j;
        }
    }
    return flags;
}
