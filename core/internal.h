/* internal.h -- the world's memory layout, shared by the core's modules and
 * the tests. Not part of the public interface: fronts include vlayer.h only. */
#ifndef VL_INTERNAL_H
#define VL_INTERNAL_H

#include "vlayer.h"
#include "drive.h"

#include <stdbool.h>

#define VL_MAX_PARTICLES 50000000LL
#define VL_MAX_THREADS 64
#define VL_MAX_GR_BINS 100000
#define VL_MSD_SLOTS 16             /* MSD: positions kept per level (multiple-tau) */
#define VL_MSD_FACTOR 4             /* MSD: sample spacing grows by this from level to level */
#define VL_MSD_MAX_LEVELS 16        /* 31 x 4^15 samples: beyond measure.msd_points' range */
#define VL_CELL_STRIP 4            /* cells: storage order in strips this many cells tall */
#define VL_MIN_CELLS 3             /* cells per side the periodic stencil needs */
#define VL_AUTO_SKIN_OVER_RMIN 0.2 /* automatic neighbour skin, in units of r_min */
#define VL_HUGE_PAGE_BYTES (2u << 20) /* x86-64's transparent huge page */
#define VL_HASH_SEED 0xcbf29ce484222325ull
#define VL_WORLD_MAGIC 0x766c6179657231ull /* "vlayer1" */
#define VL_PLACEMENT_TRIES_PER_SPHERE 20000
#define VL_LATTICE_MARGIN 1e-6     /* lattice placement: site spacing 2r(1 + this) */
#define VL_PAIRS_MEANFIELD_FACTOR 4.0 /* automatic pair capacity: x ideal-gas pairs ... */
#define VL_PAIRS_PER_PARTICLE 8.0     /* ... + this many per sphere */
#define VL_HISTORY_FRACTION 4         /* contacts carried over a rebuild <= pairs / this */
#define VL_SPIN_BEFORE_YIELD 20000  /* threaded step: barrier spins before yielding the core */
#define VL_CONTACT_FRACTION 4         /* threaded step: contacts in one step <= pairs / this */
enum { VL_PASS_DRIFT = 0, VL_PASS_REBUILD, VL_PASS_PLATES, VL_PASS_PAIRS }; /* step passes, in order */
/* contact_mark: the last force pass gave the sphere more than gravity (a
 * plate, a contact, the drag) ... */
#define VL_MARK_FORCES 1u
/* ... or not, but with predictions, those of the last kick came from such
 * forces: the next kick must form them again (vl__forces_reset sets it). A
 * sphere with neither mark has gravity alone and, with predictions, p = v. */
#define VL_MARK_STALE 2u
#define VL_PLATE_BLOCK 8             /* slots per block of the plate pass's skip tests and of
                                        the drift's (move_over) */
#define VL_MOVE_BOUND_OVER_VMAX 0.85 /* move_bound: this times the fastest sphere's move at the
                                        rebuild (faster ones later test their displacement) */
#define VL_MOVE_BOUND_SLACK 1e-6     /* relative margin on half the skin in bound_steps */
#define VL_PLATE_BOUND_SLACK 1e-6    /* relative margin on half the skin in the block bound:
                                        the rounding of the drift's displacement test */
#define VL_PLATE_BOUND_ULPS 8.0      /* ... and of z0 - r and the differences, in ulps of |z| */
#define VL_PAIR_TOUCH 16u           /* pair_flags: the pair's spring is nonzero */
#define VL_PLATE_BOTTOM 0
#define VL_PLATE_TOP 1

double vl_sphere_volume(double r);
uint64_t vl_hash_bytes(uint64_t h, const void *p, size_t n);
/* vsnprintf into a message buffer that may be NULL (scene.c). */
void vl__set_msg(char *msg, size_t len, const char *fmt, ...)
    __attribute__((format(printf, 3, 4)));

/* Contact constants of a pair type, in the form the kernels use. */
typedef struct vl_law {
    double k_n;      /* [N/m] */
    double gamma_n;  /* [kg/s] */
    double k_t;      /* [N/m] */
    double gamma_t;  /* [kg/s] */
    double mu;       /* [1] */
    double delta_max;/* health limit on the overlap [m] */
} vl_law;

typedef struct vl_old_contact {
    uint32_t lo, hi; /* old slots, lo < hi */
    double xi[3];    /* spring, oriented lo -> hi [m] */
} vl_old_contact;

/* Per-particle arrays, in storage order (reordered by cell at rebuilds). */
typedef struct vl_arrays {
    double *x, *y, *z, *vx, *vy, *vz, *wx, *wy, *wz; /* state */
    double *fx, *fy, *fz, *tx, *ty, *tz;             /* force [N], torque [N m] */
    double *px, *py, *pz, *pwx, *pwy, *pwz;          /* predicted velocities (PREDICT only) */
    double *radius, *mass, *inv_mass;                /* [m], [kg], [1/kg] */
    double *free_dvz;       /* half kick of vz with gravity alone, (dt/2)(1/m)(-m g) [m/s]:
                               the free-sphere kick's one read in place of f_z and 1/m */
    double *x0, *y0, *z0;                            /* positions at the last rebuild [m] */
    /* per block of VL_PLATE_BLOCK slots, at the last rebuild: min z0 - r and
       max z0 + r [m]; until the next one every z is within half the skin of
       z0, so a block far enough from both plates cannot touch one */
    double *plate_lo, *plate_hi;
    /* per block of VL_PLATE_BLOCK slots: 1 once some sphere of the block has
       moved more than w->move_bound in one step since the last rebuild (the
       block then takes the displacement test until the next one) */
    uint8_t *move_over;
    double *plate_xi;                                /* history: 2 plates x 3 [m] per particle */
    uint32_t *id;
    uint8_t *species;
    int32_t *image_x, *image_y;
    /* neighbour list: half list, row i holds partners j > i, ascending */
    uint32_t *pair_first;   /* [n + 1] */
    uint32_t *pair_j;       /* [pair_cap] */
    uint32_t *pair_i;       /* [pair_cap] the row of each entry (the pair loop runs flat) */
    uint8_t *pair_flags;    /* periodic shift of j in box lengths, sx and sy, as
                               (sx + 1) | (sy + 1) << 2; with history, VL_PAIR_TOUCH while
                               the pair's spring is nonzero */
    double *pair_xi;        /* history: 3 per pair [m] */
    uint8_t *plate_touch;   /* history: bit 0 bottom, bit 1 top plate spring nonzero */
    /* reverse index: the pairs (k, i), k < i, of sphere i, ascending k */
    uint32_t *rev_first;    /* [n + 1] */
    uint32_t *rev_pair;     /* [pair_cap] entry p in row k */
    /* threaded step: this step's touching pairs, found by the rows' owners */
    uint32_t *contact_slot; /* [pair_cap] slot in contact_f, or UINT32_MAX */
    double *contact_f;      /* [contact_cap x 6] force on j [N], n x F_t [N] */
    uint8_t *contact_mark;  /* [n] VL_MARK_FORCES, VL_MARK_STALE or 0 (see below) */
    /* springs of the pairs in contact before a rebuild, by old slots, ascending
       (shares rev_pair and contact_slot: see vl__layout) */
    struct vl_old_contact *old;
    /* cells and reordering scratch */
    uint32_t *cell_start;   /* [ncells + 1] */
    uint32_t *cell_of;      /* [n] */
    uint32_t *order;        /* [n] new slot -> old slot */
    uint32_t *slot_of_old;  /* [n] old slot -> new slot */
    double *scratch;        /* [6 n] doubles for permuting, a sample's gathered
                               positions and the energy balance's body forces
                               (observe.c): shares contact_f */
    /* observables' workspace (see observe.c) */
    unsigned char *obs;
} vl_arrays;

struct vl_world {
    uint64_t magic;
    size_t bytes;               /* size of the whole block */
    vl_scene scene;
    uint64_t scene_hash;

    /* derived constants */
    size_t n;
    int n_species;
    double dt;                  /* [s] */
    double lx, ly, gap;         /* [m] */
    double gravity;             /* [m/s^2] */
    double species_radius[VL_MAX_SPECIES];
    double species_mass[VL_MAX_SPECIES];
    double species_inv_inertia[VL_MAX_SPECIES]; /* [1/(kg m^2)] */
    vl_law law[VL_MAX_SPECIES][VL_MAX_SPECIES];
    vl_law wall[VL_MAX_SPECIES];
    double skin;                /* [m] */
    /* the drift's displacement test, skipped where it cannot fire: for the
     * first bound_steps steps after the rebuild at rebuild_step, a block
     * whose every move since has been at most move_bound [m] is within half
     * the skin of x0 (move_bound 0: no skipping in this interval) */
    double move_bound;
    uint64_t bound_steps;
    uint64_t rebuild_step;
    double step_limit;          /* health: largest move in one step [m] */
    int ncx, ncy;               /* cells along x and y */
    double cell_wx, cell_wy;    /* cell widths [m] */
    size_t pair_cap;
    size_t old_cap;             /* capacity of a.old */
    size_t contact_cap;         /* capacity of a.contact_f, in contacts */
    size_t obs_bytes;           /* size of a.obs: 0 when nothing is measured */
    uint32_t n_contact_slots;   /* threaded step: contact slots taken this step */
    int kernel;                 /* index of the force kernel chosen at init */
    bool shortcuts_off;         /* tests: every sphere through the full kick and the
                                   plate test, as if every sphere were marked, and every
                                   listed partner's periodic shift found on its own */

    double param[VL_PARAM_COUNT];
    vl_drive drive;             /* the plates' motion (drive.c) */

    /* state */
    uint64_t step;
    uint64_t rng[4];
    size_t n_pairs;
    bool need_rebuild;
    bool stopped;
    vl_status status;
    vl_counters counters;
    /* contact sums the kernels add when `accumulate` is set for the step
     * (a sample step of the pressure, or every step of the energy balance) */
    bool accumulate;
    int fail_pass;              /* the reported failure's pass: failures of an earlier
                                   pass, then of a lower slot, are the ones reported */
    int64_t fail_slot, fail_other;
    double virial[VL_MAX_SPECIES][VL_MAX_SPECIES]; /* sum (x F_x + y F_y) per pair type [J] */
    double work_pairs_J;        /* running: int F . v_rel dt over sphere contacts [J] */
    double work_plate_rel_J;    /* running: int F . (v_c - v_plate) dt at plate contacts [J] */
    double work_drive_J;        /* running: int F . v_plate dt, work done by the plates [J] */
    double work_drag_J;         /* running: int F_drag . v dt [J] */
    double elastic_J;           /* elastic energy stored in contacts now [J] */
    uint32_t drag_id_base;      /* tagged spheres: species 0, id - base < drag_count */
    double obs_scalars[64];     /* observables' accumulated scalars (observe.c) */

    /* pointers into the block: rebuilt by vl__layout, never snapshotted */
    vl_arrays a;
};

/* Sphere i is one of the ndrag tagged spheres that the drag pulls (species 0,
 * the first ids of it). */
static inline bool vl__is_tagged(const vl_world *w, size_t i, int64_t ndrag)
{
    return ndrag > 0 && w->a.species[i] == 0 && (int64_t)(w->a.id[i] - w->drag_id_base) < ndrag;
}

/* layout.c: lays the pointers out from w->scene; returns the bytes used. With w NULL
 * only counts. */
size_t vl__layout(vl_world *w, const vl_scene *s, unsigned char *base);

void vl__rebuild(vl_world *w);        /* neighbour.c: wrap, reorder, list, move history */
vl_code vl__forces(vl_world *w);      /* forces.c: all forces at the current positions */
/* The threaded step's passes (forces.c). Rows [b, e): gravity, drag and
 * plates of those spheres, and every pair of their rows once (springs
 * advanced, touching pairs' forces put in contact_f); returns the contacts
 * and raises *worst_ratio. Then, after a barrier, spheres [b, e) collect
 * their pair forces in the serial order. */
uint64_t vl__forces_rows(vl_world *w, size_t b, size_t e, double *worst_ratio);
void vl__forces_collect(vl_world *w, size_t b, size_t e);
/* After a kick has used the forces: spheres [b, e) marked in contact_mark by
 * the last force pass get gravity alone back (the plate pass adds to it). */
void vl__forces_reset(vl_world *w, size_t b, size_t e);

/* ---- What world.c, step.c and snapshot.c use from the modules below them
 * (no call between core files goes back up: tests/core_layers_test.sh). */

/* status.c. The health checks record the failure the serial loops meet
 * first: an earlier pass of the step, then a lower slot, whichever thread
 * reports. vl__status_of: a status for a call that fails without a world
 * (fmt takes one string, arg). */
void vl__fail_in(vl_world *w, int pass, vl_code code, size_t slot, int64_t other_slot,
                 const char *quantity, double value, double limit);
vl_status vl__status_of(vl_code code, const char *fmt, const char *arg);

/* drive.c: the bottom plate at any step [m, m/s] (the step before the last
 * change, or before 0, too); the drive of (gamma, freq) from w->step, at
 * init and at a change (continuous position and velocity). */
void vl__plate(const vl_world *w, uint64_t step, double *z_bottom, double *vz_bottom);
void vl__drive_init(vl_world *w, double gamma, double freq_Hz);
void vl__drive_set(vl_world *w, double gamma, double freq_Hz);

/* place.c: every sphere placed (positions, radius, species), or
 * VL_ERR_PLACEMENT in *st. */
vl_code vl__place(vl_world *w, vl_status *st);

/* integrate.c. vl__kick_drift: the opening half kick (and, closing, the
 * previous step's closing one) and the drift of spheres [b, e), b a multiple
 * of VL_PLATE_BLOCK; returns VL_DRIFT_FAST and VL_DRIFT_MOVED. vl__kick: the
 * closing half kick of every sphere. */
enum { VL_DRIFT_FAST = 1, VL_DRIFT_MOVED = 2, VL_DRIFT_OVER = 4 };
int vl__kick_drift(vl_world *w, bool spin, bool closing, size_t b, size_t e);
void vl__kick(vl_world *w, bool spin);

/* Observables (observe.c; observe.h shares the workspace between observe*.c). */
size_t vl__obs_size(const vl_scene *s);
void vl__obs_init(vl_world *w);
void vl__obs_sample(vl_world *w);     /* called after a step when a sample is due */
uint64_t vl__obs_hash(const vl_world *w, uint64_t h);
/* Energy balance (measure.energy): per-sphere gravity + drag + plate force and
 * torque [N, N m], 6 per slot, that body_plates stores on accumulating steps
 * (NULL when off); after the pair forces, vl__obs_power adds the step's work
 * of each force class at the full-step velocities v + dt/2 f/m. */
double *vl__obs_body(vl_world *w);
void vl__obs_power(vl_world *w);
/* The last vl__obs_power's sums (for tests): dt/2 times each class's power
 * [J] (pairs, plates relative to their motion, drive, drag) and
 * dt^2/8 sum |F|^2/m + |T|^2/I [J]. */
void vl__obs_power_sums(const vl_world *w, double half_J[4], double *q_J);
/* Ideal-gas expectation of the count in bin k (pair density times ring area). */
double vl__gr_norm(size_t na, size_t nb, bool same, double lx, double ly, double bin, size_t k);
/* The depletion fit on given bins: ln G = c1 V_ov(r), 2 rl < r < 2 rl + 2 rs
 * (fit.c). dc1_dlnG (n entries, or NULL): d c1 / d ln G_k at the final
 * weights, 0 for the bins left out. */
vl_code vl__depletion_fit(const double *r, const double *G, const double *G_err, size_t n,
                          double rl, double rs, int *points, double *c1, double *c1_err,
                          double *chi2_dof, double *dc1_dlnG);
/* Blocking analysis (blocking.c): nq quantities sampled together, per level
 * j < levels (blocks of 2^j samples) their block means' running mean and sum
 * of squared deviations and the pending first half of the next block, each
 * an array [levels][nq]. Optionally the cross sums of m of them (idx), for
 * the error of a linear combination: [levels][m (m + 1) / 2], a <= b. */
#define VL_BLOCK_LEVELS 32      /* 2^31-sample blocks at the top: longer than any run */
#define VL_BLOCK_MIN_BLOCKS 16  /* blocks the plateau level needs (error of the error
                                   <= 1/sqrt(2 (16 - 1)) = 18 %), else a lower bound */
#define VL_BLOCK_COV_MAX 130    /* quantities a covariance may hold */
#define VL_BLOCK_RISE_P 1e-3    /* a longer block's spread beyond this chi^2 tail: no plateau */
typedef struct vl_blocks {
    size_t nq;
    int levels;
    double *mean, *m2, *pend;
} vl_blocks;
typedef struct vl_block_cov {
    size_t m;
    const size_t *idx; /* [m] quantity indices */
    double *c;         /* [levels][m (m + 1) / 2] */
} vl_block_cov;
typedef struct vl_block_est {
    double err;         /* standard error of the mean at the chosen level (unit of x) */
    double tau_samples; /* integrated autocorrelation time [samples]: err^2 = 2 tau s^2 / n */
    int level;          /* the level read, -1 with fewer than two samples */
    uint64_t blocks;    /* blocks at that level */
    bool lower_bound;   /* no plateau: err and tau are lower bounds */
} vl_block_est;
/* Adds sample n (0-based) of every quantity, x[nq]; x is used as scratch. */
void vl__block_push(const vl_blocks *b, uint64_t n, double *x, const vl_block_cov *cov);
/* The estimate from per-level sums of squared deviations m2[j stride]. */
void vl__block_estimate(const double *m2, size_t stride, int levels, uint64_t n,
                        vl_block_est *e);
/* The same with the plateau held at or above level min_level (that of a slower
 * quantity this one depends on), or flagged a lower bound when min_level is
 * VL_BLOCK_FLOOR_NONE (the slower quantity has no plateau yet). */
#define VL_BLOCK_FLOOR_NONE (-1)
void vl__block_estimate_floor(const double *m2, size_t stride, int levels, uint64_t n, int min_level,
                              vl_block_est *e);
/* fit.c: num / den with independent errors; the slope of an unweighted line
 * y = c0 + c1 x through n points, with its standard error from the scatter. */
vl_obs_value vl__fit_ratio(vl_obs_value num, vl_obs_value den);
vl_obs_value vl__fit_line(const double *x, const double *y, size_t n);

/* xoshiro256** seeded by splitmix64: small, fast, state is 4 words we hash. */
void vl__rng_seed(uint64_t s[4], uint64_t seed);
uint64_t vl__rng_next(uint64_t s[4]);
double vl__rng_uniform(uint64_t s[4]);  /* [0, 1) */
double vl__rng_normal(uint64_t s[4]);   /* N(0, 1) */

#endif
