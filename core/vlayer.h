/* vlayer.h -- the whole public interface of the vlayer core.
 *
 * A vertically vibrated layer of large and small spheres between two plates
 * (Melby, Prevost, Egolf, Urbach, "The depletion force in a bi-disperse
 * granular layer").  SI units everywhere (m, kg, s, N, J); k_B = 1, so
 * temperatures are energies in J.
 *
 * Use (the body of a function returning int; tests/test_header.c compiles
 * and runs these very lines, cut from this comment by the Makefile):
 *     vl_scene s = vl_scene_default();             // then change fields
 *     s.seed = 42;
 *     char msg[VL_MSG_LEN];
 *     if (vl_scene_check(&s, msg, sizeof msg) != VL_OK) {
 *         fprintf(stderr, "%s\n", msg);
 *         return 1;
 *     }
 *     size_t bytes = vl_world_size(&s);
 *     size_t whole = (bytes + VL_WORLD_ALIGN - 1) / VL_WORLD_ALIGN * VL_WORLD_ALIGN;
 *     void *mem = aligned_alloc(VL_WORLD_ALIGN, whole); // the caller owns the memory
 *     vl_status st;
 *     vl_world *w = mem ? vl_world_init(mem, bytes, &s, &st) : NULL;
 *     if (!w) {
 *         fprintf(stderr, "%s\n", mem ? st.message : "out of memory");
 *         free(mem);
 *         return 1;
 *     }
 *     vl_code c = vl_world_step(w, 100);           // fixed dt, no allocation
 *     vl_particles p = vl_world_particles(w);      // then pull the results
 *     printf("t = %g s, %zu spheres, state hash %016llx: %s\n", vl_world_time(w), p.n,
 *            (unsigned long long)vl_world_hash(w), vl_code_name(c));
 *     vl_world_destroy(w);
 *     free(mem);
 *     return c == VL_OK ? 0 : 1;
 *
 * The core does no I/O, knows no terminals or files, and never allocates
 * after vl_world_init().
 */
#ifndef VLAYER_H
#define VLAYER_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define VL_VERSION "0.1.0"
/* Bumped whenever the world memory layout, the snapshot format or what the
 * state hash covers changes (recordings carry hashes). */
#define VL_LAYOUT_VERSION 11u

/* The compiler flags that decide the core's arithmetic, as the core was
 * built (same binary, scene and seed give the same bits; other flags may not). */
const char *vl_build_flags(void);
/* VL_VERSION as the library was built (a front may have been compiled
 * against another vlayer.h). */
const char *vl_version(void);

#define VL_MAX_SPECIES 4   /* presets use two: 0 = large, 1 = small */
#define VL_MSG_LEN 256

/* ------------------------------------------------------------------ status */

typedef enum vl_code {
    VL_OK = 0,
    VL_ERR_INPUT,      /* a scene field or argument is out of range */
    VL_ERR_PLACEMENT,  /* the requested counts cannot be placed without overlap */
    VL_ERR_MEMORY,     /* the caller's block is too small or misaligned */
    VL_ERR_NUMERIC,    /* NaN/Inf, or an overlap beyond the health limit */
    VL_ERR_ESCAPE,     /* a particle centre left the space between the plates */
    VL_ERR_OVERFLOW,   /* a fixed-capacity table (neighbour pairs) is full */
    VL_ERR_SNAPSHOT    /* a snapshot of another version, layout or scene */
} vl_code;

/* What stopped a step: filled by the core, turned into words by the fronts. */
typedef struct vl_status {
    vl_code code;
    uint64_t step;            /* step count at which it was detected */
    int64_t particle;         /* particle id, -1 if none */
    int64_t other;            /* second particle id (pair), -1 if none */
    char quantity[32];        /* e.g. "overlap", "z", "vx", "pair table" */
    double value;             /* offending value (SI) */
    double limit;             /* the limit it broke (SI) */
    char message[VL_MSG_LEN]; /* one human-readable line */
} vl_status;

/* A short name of a code ("numerical failure", ...). */
const char *vl_code_name(vl_code code);

/* ------------------------------------------------------------------- scene */

typedef enum vl_tangential {
    VL_TANGENTIAL_COULOMB = 0, /* regularised Coulomb: F_t = -min(g_t|v_t|, mu|F_n|) t */
    VL_TANGENTIAL_HISTORY = 1  /* Cundall-Strack spring with Coulomb cap */
} vl_tangential;

/* Velocity Verlet, in four variants (bit 0: predicted velocities in the
 * dashpots; bit 1: contact-edge correction). The dashpot force jumps when a
 * contact starts and ends; sampled once per step, that jump costs an O(dt)
 * impulse error that depends on where the contact starts on the step grid
 * (up to 2 |ln e| dt/t_c in e). The edge correction weights the damping of a
 * contact's first and last step by the fraction of the step's time cell the
 * contact covers (first step: from the overlap one step back; last: from the
 * overlap extrapolated one step ahead), leaving an O(dt^2) error. */
typedef enum vl_integrator {
    VL_INTEGRATOR_VERLET = 0,              /* forces from half-step velocities */
    VL_INTEGRATOR_VERLET_PREDICT = 1,      /* dashpots see v(t) + dt a(t) */
    VL_INTEGRATOR_VERLET_EDGE = 2,         /* half-step velocities, edge correction */
    VL_INTEGRATOR_VERLET_PREDICT_EDGE = 3  /* predicted velocities, edge correction */
} vl_integrator;
#define VL_INTEGRATOR_PREDICT_BIT 1
#define VL_INTEGRATOR_EDGE_BIT 2

typedef enum vl_gr_pairs {
    VL_GR_NONE = 0,
    VL_GR_LL = 1,      /* large-large only */
    VL_GR_LL_LS = 2,   /* large-large and large-small */
    VL_GR_ALL = 3      /* every species pair */
} vl_gr_pairs;

typedef struct vl_species {
    double radius_m;        /* sphere radius [m] */
    double density_kg_m3;   /* material density [kg/m^3] */
    int64_t count;          /* number of spheres; < 0: use volume_fraction */
    double volume_fraction; /* rho = N V_sphere / (lx ly gap) [1], used when count < 0 */
} vl_species;

typedef struct vl_measure {
    vl_gr_pairs gr;          /* which pair correlations to accumulate */
    double gr_bin_m;         /* G(r) bin width [m] */
    double gr_rmax_m;        /* G(r) range [m] */
    int temperatures;        /* 1: per-species horizontal and vertical T */
    int vdist;               /* 1: horizontal velocity distributions */
    int vdist_bins;          /* histogram bins over [-vdist_range, vdist_range] v0 */
    double vdist_range;      /* half-width of the histogram in units of v0 [1] */
    int pressure;            /* 1: in-plane virial pressure, total and small */
    int depletion_fit;       /* 1: fit ln G_LL = (P/T) V_ov (needs gr, pressure) */
    int msd;                 /* 1: unwrapped mean-squared displacement of large spheres */
    int msd_points;          /* longest MSD / drag lag, in samples [1] (lags log-spaced) */
    int segregation;         /* 1: largest-cluster fraction and neighbour count */
    int energy;              /* 1: energy balance (kinetic, potential, work, dissipation) */
    int64_t sample_every;    /* steps between samples [steps] */
    double drag_force_N;     /* constant force along +x on tagged large spheres [N] */
    int64_t drag_count;      /* number of tagged large spheres (first ids of species 0) */
    int series_points;       /* capacity of the time series; when full, every other point
                                is dropped and the spacing doubles [1] */
    double fit_after_s;      /* D and v_term are fitted over lags >= this [s];
                                0: over the later half of the lags */
} vl_measure;

typedef struct vl_scene {
    /* box: periodic in x and y, plates a gap apart in z */
    double lx_m, ly_m;       /* box side lengths [m] */
    double gap_m;            /* plate separation h [m] */

    /* drive: z_bottom(t) = A sin(w t), A = gamma g / w^2, top = bottom + gap */
    double frequency_Hz;     /* nu [Hz] */
    double gamma;            /* Gamma = A w^2 / g [1] */
    double gravity_m_s2;     /* g, acting along -z [m/s^2] */

    int n_species;           /* 1..VL_MAX_SPECIES */
    vl_species species[VL_MAX_SPECIES];

    /* contacts: linear spring-dashpot normal force, tangential per model */
    double restitution;      /* e for sphere-sphere contacts [1], 0 < e <= 1 */
    double restitution_wall; /* e for sphere-plate contacts [1] */
    double contact_time_s;   /* t_c for every pair type [s]; used when stiffness_N_m == 0 */
    double stiffness_N_m;    /* > 0: one k_n for every pair type [N/m], damping per type */
    double friction;         /* Coulomb mu, sphere-sphere [1] */
    double friction_wall;    /* Coulomb mu, sphere-plate [1] */
    vl_tangential tangential;
    double tangential_stiffness; /* k_t / k_n [1] (history only) */
    double tangential_damping;   /* gamma_t / gamma_n [1] */

    /* run */
    uint64_t seed;           /* initial placement; same seed, same bits */
    double dt_s;             /* time step [s]; 0: contact_time / steps_per_contact */
    double steps_per_contact;/* dt = t_c / this, when dt_s == 0 [1] */
    double duration_s;       /* run length [s] for the fronts; 0: use cycles */
    double cycles;           /* run length in drive periods for the fronts [1] */
    double warmup_s;         /* observables start after this [s] */
    vl_integrator integrator;
    double initial_speed_m_s;/* rms speed of random initial velocities [m/s]; 0: at rest */

    /* numerics and health */
    double skin_m;               /* neighbour-list skin [m]; 0: automatic */
    double max_overlap_fraction; /* health: overlap / smaller radius above this stops [1] */
    int64_t pair_capacity;       /* neighbour-pair table size; 0: automatic (docs/model.md) */
    int threads;                 /* worker threads in the step (same bits at any count) */

    vl_measure measure;
} vl_scene;

/* The defaults: the paper's common parameters (nu = 30 Hz, Gamma = 3.5,
 * r_L = 4 mm, r_L/r_s = 3.33, h = 2.3 r_L, steel, e = 0.9, t_c = 50 us,
 * dt = t_c/50) in a 80 mm box at rho_s = 0.080, rho_L = 0.132. */
vl_scene vl_scene_default(void);

/* Validates every field. On error returns VL_ERR_INPUT and writes a message
 * naming the field, its value and the allowed range. */
vl_code vl_scene_check(const vl_scene *s, char *msg, size_t msg_len);

/* Counts after resolving volume fractions: round(rho lx ly h / V_sphere). */
int64_t vl_scene_count(const vl_scene *s, int species);
/* dt actually used [s]. */
double vl_scene_dt(const vl_scene *s);
/* Neighbour skin actually used [m]: numerics.skin, or the automatic one. */
double vl_scene_skin(const vl_scene *s);
/* A 64-bit hash of every field that affects the physics. */
uint64_t vl_scene_hash(const vl_scene *s);

/* Contact constants of one pair type, as the core derives them.
 * Species a, b in [0, n_species); b = -1 means the plate. */
typedef struct vl_contact_law {
    double m_eff_kg;     /* effective mass [kg] */
    double k_n_N_m;      /* normal stiffness [N/m] */
    double gamma_n_kg_s; /* normal damping [kg/s] */
    double k_t_N_m;      /* tangential stiffness [N/m] (history) */
    double gamma_t_kg_s; /* tangential damping [kg/s] */
    double mu;           /* Coulomb coefficient [1] */
    double t_c_s;        /* contact duration of the linear model [s] */
    double e;            /* restitution of the linear model [1] */
} vl_contact_law;
vl_contact_law vl_scene_contact_law(const vl_scene *s, int a, int b);

/* ------------------------------------------------------- preset (INI) text */

/* Applies INI text (sections [box] [drive] [large] [small] [contact] [run]
 * [measure]) onto *s.  `name` is used in messages only.  Unknown sections and
 * keys are errors.  Values are SI; suffixes mm, um, cm, Hz, us, ms, s, g/cm3
 * are accepted.  On error returns VL_ERR_INPUT with a message
 * "name:line: [section] key = value: why (allowed range)". No I/O. */
vl_code vl_preset_apply(vl_scene *s, const char *text, const char *name,
                        char *msg, size_t msg_len);
/* One override "section.key=value". */
vl_code vl_preset_set(vl_scene *s, const char *assignment, char *msg, size_t msg_len);
/* A value as the preset reader sees it: leading and trailing blanks removed
 * and a " # comment" tail dropped, in place (returns a pointer into v). For
 * files that follow the preset syntax, such as vlayer-headless's sweep files. */
char *vl_preset_trim(char *v);
/* Writes the scene as INI text that vl_preset_apply reads back to the same
 * scene. Returns the length it needed (like snprintf). */
size_t vl_preset_write(const vl_scene *s, char *buf, size_t len);
/* The keys, one per line "section.key  unit  description", for --help. */
const char *vl_preset_keys(void);

/* What a front was given for its scene; vl_scene_assemble turns it into one:
 * defaults, the preset text, the overrides in order, the seed, the threads,
 * then vl_scene_check. Both fronts build their scenes this way. */
typedef struct vl_setup {
    const char *text;         /* preset INI text; NULL: start from *s instead */
    const char *name;         /* where text came from (a file name), for messages */
    const char *const *sets;  /* "section.key=value" overrides, applied in order */
    int n_sets;
    int have_seed;            /* 1: seed replaces run.seed */
    uint64_t seed;
    int threads;              /* > 0: replaces run.threads */
} vl_setup;
/* *s changes only on success. A check error names the --set or the
 * "name:line" the bad value came from. No I/O. */
vl_code vl_scene_assemble(vl_scene *s, const vl_setup *u, char *msg, size_t msg_len);
/* The i-th file (from 0) where a preset named `name` is looked for: the name
 * as given; then, for a name without '/', ./presets, data_dir/presets (e.g.
 * $VLAYER_DATA) and installed_dir/presets (the installed share/vlayer),
 * each as NAME.ini and as NAME (NAME.ini only once). NULL or empty
 * directories are left out. Returns 1 with the path in buf, 0 past the last,
 * -1 when buf is too short. No I/O: the front tries them in order. */
int vl_preset_candidate(const char *name, const char *data_dir, const char *installed_dir,
                        int i, char *buf, size_t len);

/* ------------------------------------------------------------------- world */

typedef struct vl_world vl_world;

/* Bytes the world of this scene needs (all of it; 0 if the scene is invalid). */
size_t vl_world_size(const vl_scene *s);
/* Alignment the block must have. */
#define VL_WORLD_ALIGN 64

/* Lays the world out in `mem` and places the spheres from the seed.
 * Returns NULL and fills *st on failure. */
vl_world *vl_world_init(void *mem, size_t bytes, const vl_scene *s, vl_status *st);
/* Releases nothing the caller owns; after it the block may be freed. */
void vl_world_destroy(vl_world *w);

/* Advances n steps of dt. Returns VL_OK or the code of the health check that
 * stopped it; the state is then the one at the end of the last good step. */
vl_code vl_world_step(vl_world *w, uint64_t n);
const vl_status *vl_world_status(const vl_world *w);

/* Live parameters: take effect at the next step boundary. */
typedef enum vl_param {
    VL_PARAM_GAMMA = 0,      /* [1] } the plates' position and velocity stay continuous: */
    VL_PARAM_FREQUENCY,      /* [Hz] } the change settles over one period (docs/replay.md) */
    VL_PARAM_FRICTION,       /* [1] sphere-sphere mu */
    VL_PARAM_FRICTION_WALL,  /* [1] sphere-plate mu */
    VL_PARAM_DRAG_FORCE,     /* [N] */
    VL_PARAM_COUNT
} vl_param;
vl_code vl_world_set_param(vl_world *w, vl_param p, double value);
double vl_world_param(const vl_world *w, vl_param p);
const char *vl_param_name(vl_param p);

const vl_scene *vl_world_scene(const vl_world *w);
uint64_t vl_world_steps(const vl_world *w);   /* n */
double vl_world_time(const vl_world *w);      /* t = n dt [s] */
double vl_world_dt(const vl_world *w);        /* [s] */

/* Plates at the current step: bottom z [m], bottom velocity [m/s]. */
void vl_world_plates(const vl_world *w, double *z_bottom_m, double *vz_bottom_m_s);

/* Read-only views of the particle arrays (current storage order). Positions
 * are in the lab frame; x, y may lie outside [0, l) between neighbour-list
 * rebuilds (x - floor(x / lx) lx wraps them; x + image_x lx unwraps them). */
typedef struct vl_particles {
    size_t n;
    const double *x, *y, *z;       /* [m] */
    const double *vx, *vy, *vz;    /* [m/s] */
    const double *wx, *wy, *wz;    /* [rad/s] */
    const double *radius;          /* [m] */
    const double *mass;            /* [kg] */
    const uint8_t *species;
    const uint32_t *id;            /* stable identity across reordering */
    const int32_t *image_x, *image_y; /* periodic images: unwrapped x = x + image_x lx */
} vl_particles;
vl_particles vl_world_particles(const vl_world *w);

/* Counters for benchmarks and tests. */
typedef struct vl_counters {
    uint64_t rebuilds;        /* neighbour-list rebuilds */
    uint64_t pairs;           /* pairs in the current list */
    uint64_t pair_capacity;   /* fixed capacity of the pair list */
    uint64_t contacts;        /* sphere-sphere contacts in the last step */
    double max_overlap_ratio; /* largest overlap / smaller radius seen [1] */
} vl_counters;
vl_counters vl_world_counters(const vl_world *w);

/* 64-bit hash of the whole state: positions, velocities, spins, step,
 * drive parameters, RNG state, contact history, observables. */
uint64_t vl_world_hash(const vl_world *w);

/* Exact snapshot into caller memory; restore into a world of the same scene. */
size_t vl_world_snapshot_size(const vl_world *w);
vl_code vl_world_snapshot(const vl_world *w, void *buf, size_t len);
/* Refuses (VL_ERR_SNAPSHOT, message in *st) a snapshot of another version,
 * layout or scene. */
vl_code vl_world_restore(vl_world *w, const void *buf, size_t len, vl_status *st);

/* Sets one particle's state at the current step (for tests and scripted
 * set-ups); id is the stable id. Its contacts start afresh; no force pass
 * runs again at this step (the spheres keep this step's forces, the set
 * one has gravity and drag alone), the next step's sees the new state
 * after a rebuild of the neighbour list. */
vl_code vl_world_set_particle(vl_world *w, uint32_t id, const double pos_m[3],
                              const double vel_m_s[3], const double spin_rad_s[3]);

/* Energy of the current state [J]: kinetic (translation + rotation) and
 * gravitational potential (z measured from 0). */
void vl_world_energy(const vl_world *w, double *kinetic_J, double *potential_J);

/* ------------------------------------------------------------- observables
 *
 * Accumulated inside vl_world_step at every step n with n % sample_every == 0
 * and n dt >= warmup, for the observables the scene's `measure` turns on;
 * read at any time with the pull functions below, which compute from the
 * accumulators and allocate nothing. An observable that is off has no
 * workspace and costs nothing per step; its pull returns VL_ERR_INPUT.
 * Accumulators are part of the world block: a snapshot resumes them exactly.
 *
 * Error bars come from each quantity's own correlations: a blocking analysis
 * (Flyvbjerg-Petersen, kept while sampling in fixed memory) read at its
 * plateau by a stated rule (docs/errors.md). With the error come the
 * integrated autocorrelation time tau (err^2 = 2 tau s^2 / n for n samples
 * of spread s) and a flag: a run too short for a plateau gives an error and
 * a tau that are lower bounds, and says so. With two or more large spheres,
 * no average's plateau lies below that of the large spheres' configuration
 * (their mean number of large neighbours), and every average is flagged
 * while the configuration has no plateau.
 *
 * Species 0 is "large" (L), species 1 "small" (s). */

#define VL_OBS_FIT_MAX_POINTS 1000 /* G(r) bins the depletion-fit window may hold */

/* A time average, its standard error (same unit) and its correlation time. */
typedef struct vl_obs_value {
    double mean;
    double err;         /* standard error of the mean; NaN with fewer than two samples */
    double tau_s;       /* integrated autocorrelation time [s] (1/2 sample when uncorrelated) */
    double tau_samples; /* the same in samples [1] */
    int lower_bound;    /* 1: too short for a plateau, err and tau are lower bounds */
} vl_obs_value;

/* "Clear statistics": forgets every accumulated sample (G, T, P, vdist, MSD
 * origins, series, energy baseline). The state of the spheres is untouched. */
void vl_obs_reset(vl_world *w);
/* Samples taken since init or the last reset. */
uint64_t vl_obs_samples(const vl_world *w);

/* ---- G(r): pair correlation of the projected (x, y) centres, normalised by
 * the ring area 2 pi r dr and the pair density, so G = 1 for an ideal gas.
 * Bins have width gr_bin from 0 to gr_rmax. Pairs (a, b) present: LL = (0,0);
 * LL+Ls adds (0,1); all adds every a <= b. */
size_t vl_obs_gr_bins(const vl_world *w);             /* 0 when G(r) is off */
/* Fills n = vl_obs_gr_bins() entries: bin centre r [m], G [1], its error [1].
 * Any output pointer may be NULL. VL_ERR_INPUT when the pair is not measured. */
vl_code vl_obs_get_gr(const vl_world *w, int a, int b, double *r_m, double *G, double *G_err, size_t n);
/* One bin k of G_ab with its error, correlation time and flag. */
vl_code vl_obs_get_gr_bin(const vl_world *w, int a, int b, size_t k, vl_obs_value *G);

/* ---- Granular temperatures of one species (lab frame). */
typedef struct vl_obs_temperature {
    vl_obs_value T_J;   /* horizontal: m <v_x^2> averaged over x and y [J] */
    vl_obs_value Tz_J;  /* vertical: m <v_z^2>, lab-frame velocities [J] */
} vl_obs_temperature;
vl_code vl_obs_get_temperature(const vl_world *w, int species, vl_obs_temperature *out);

/* ---- Horizontal velocity distribution of one species: v_x and v_y of every
 * sphere, each sample scaled by that sample's v0 = sqrt(<v_x^2>) (so the
 * scaled variable c has unit variance), histogrammed over
 * [-vdist_range, vdist_range] in vdist_bins bins. */
typedef struct vl_obs_vdist_info {
    size_t bins;            /* vdist_bins */
    double v0_m_s;          /* sqrt(T / m) over all samples [m/s] */
    vl_obs_value kurtosis;  /* <c^4> / <c^2>^2 [1]; 3 for a Gaussian */
    double outside;         /* fraction of values beyond the range [1] */
} vl_obs_vdist_info;
/* Fills n = bins entries: c [1], the density P(c) [1] (integrates to 1 over
 * all c), its Poisson error [1] and the unit Gaussian exp(-c^2/2)/sqrt(2 pi).
 * Any array may be NULL (then n may be 0 and only info is filled). */
vl_code vl_obs_get_vdist(const vl_world *w, int species, double *c, double *P, double *P_err,
                     double *gauss, size_t n, vl_obs_vdist_info *info);

/* ---- In-plane virial pressure, V = lx ly gap:
 * P = (1/2V) < sum m (v_x^2 + v_y^2) + sum_contacts (x_ij F_x + y_ij F_y) >.
 * Forces from the plates and the drag are external and not in the sum. */
typedef struct vl_obs_pressure {
    vl_obs_value P_Pa;        /* all spheres, all contacts [Pa] */
    vl_obs_value P_small_Pa;  /* small kinetic + small-small contacts [Pa] */
} vl_obs_pressure;
vl_code vl_obs_get_pressure(const vl_world *w, vl_obs_pressure *out);

/* ---- Depletion fit: ln G_LL(r) = (P/T) V_ov(r) over 2 r_L < r < 2 r_L + 2 r_s,
 * V_ov(r) = (4 pi/3) R^3 [1 - 3r/(4R) + r^3/(16 R^3)], R = r_L + r_s;
 * weighted least squares through the origin (gsl_fit_wmul, weights G^2/err^2
 * from each bin's own blocking error), bins with G > 0 and a finite error
 * only. T_dep = P_small / (P/T), and with the total pressure. The errors of
 * P/T and T_dep are those of the fit as a linear function of the bins' and
 * the pressures' time averages, blocked with their cross correlations (the
 * bins of one configuration move together); when the window has more bins
 * than that keeps (VL_BLOCK_COV_MAX - 2), the fit's own error, flagged. */
typedef struct vl_obs_fit {
    int points;                 /* bins used */
    double P_over_T_m3;         /* fitted P/T [1/m^3] */
    double P_over_T_err_m3;     /* its standard error [1/m^3] */
    double P_over_T_tau_s;      /* its correlation time [s] */
    int P_over_T_lower_bound;   /* 1: the error is a lower bound */
    double P_over_T_fit_err_m3; /* the fit's error from the weights, bins taken as
                                   independent [1/m^3] */
    double chi2_dof;            /* chi^2 / (points - 1) [1] */
    vl_obs_value T_dep_J;       /* P_small / (P/T) [J] */
    vl_obs_value T_dep_total_J; /* P / (P/T) [J] */
} vl_obs_fit;
vl_code vl_obs_get_depletion(const vl_world *w, vl_obs_fit *out);
/* V_ov(r) [m^3] of the fit, for plotting the fitted curve exp((P/T) V_ov). */
double vl_obs_overlap_volume(double r_m, double r_large_m, double r_small_m);

/* ---- Diffusion and drag. Unwrapped (x, y) of the large spheres, lags up to
 * msd_points samples (tau = lag sample_every dt), spaced logarithmically
 * (multiple-tau): 1..15 samples with origins at every sample, then, level by
 * level, 4..15 times 4^l samples with origins every 4^l samples; 16 stored
 * positions per level and sphere instead of one per lag.
 * msd is per component, ((dx^2) + (dy^2))/2 averaged over spheres and
 * origins, so msd = 2 D tau in the diffusive regime; the tagged spheres'
 * mean drift along x at each lag is removed from their dx^2. drift is the
 * tagged spheres' mean <x(t + tau) - x(t)> [m] (0 without tagged spheres).
 * On when measure.msd or drag_count > 0. */
size_t vl_obs_msd_len(const vl_world *w);             /* lags with data so far */
vl_code vl_obs_get_msd(const vl_world *w, double *tau_s, double *msd_m2, double *drift_m, size_t n);
typedef struct vl_obs_diffusion {
    double fit_from_s, fit_to_s; /* lag window of both fits [s] */
    vl_obs_value D_m2_s;         /* slope of msd / 2 (line with intercept) [m^2/s] */
    vl_obs_value v_term_m_s;     /* mean drift velocity along x [m/s]; NaN without tagged spheres */
    double F_N;                  /* drag force now [N] */
    vl_obs_value k_drag_kg_s;    /* F / v_term [kg/s] */
    vl_obs_value T_FD_J;         /* D F / v_term [J] */
} vl_obs_diffusion;
/* v_term is the time average of the tagged spheres' mean x velocity between
 * samples (net displacement / record), its error from its own blocking. D is
 * the slope of a line fitted to the msd (gsl_fit_linear); its error is the
 * fit's from the scatter about the line, which the lags' shared origins make
 * too small: it is always flagged a lower bound, and so is T_FD's, which
 * contains it. */
vl_code vl_obs_get_diffusion(const vl_world *w, vl_obs_diffusion *out);

/* ---- Energy balance since the first sample after init or reset (lab frame).
 * Each force class's work is velocity Verlet's own: the force of step n times
 * the full-step velocity v_n, trapezoid over the steps, so that
 * change of kinetic = sum of the works - change of dt^2/8 sum |F|^2/m
 * exactly (spins alike). residual = change of (kinetic + potential) + that
 * dt^2 term - (work by the plates + work by the drag + work of the contact
 * forces); what remains is gravity's g dt^2/4 times the change of the total
 * vertical force, plus rounding. dissipated = -(contact work) - change of the
 * elastic energy, so it also holds the integrator's energy error (the whole
 * of it in an elastic layer). */
typedef struct vl_obs_energy {
    double kinetic_J;     /* now: translation + rotation [J] */
    double potential_J;   /* now: gravity, z from 0 [J] */
    double elastic_J;     /* now: stored in the contact springs [J] */
    double work_plates_J; /* done by the plates since the baseline [J] */
    double work_drag_J;   /* done by the drag force since the baseline [J] */
    double dissipated_J;  /* lost in contacts since the baseline [J] (>= 0) */
    double residual_J;    /* integration error since the baseline [J] */
} vl_obs_energy;
vl_code vl_obs_get_energy(const vl_world *w, vl_obs_energy *out);

/* ---- Segregation: large spheres are neighbours when their projected centres
 * are closer than 2 r_L + 2 r_s; clusters are connected sets of neighbours. */
typedef struct vl_obs_segregation {
    double fraction;             /* last sample: largest cluster / N_L [1] */
    double neighbours;           /* last sample: mean L-L neighbours per large sphere [1] */
    vl_obs_value fraction_avg;   /* over samples [1] */
    vl_obs_value neighbours_avg; /* over samples [1] */
} vl_obs_segregation;
vl_code vl_obs_get_segregation(const vl_world *w, vl_obs_segregation *out);

/* ---- The large spheres' configuration: their mean number of large
 * neighbours n_LL (as above), averaged over samples. No other average's
 * plateau lies below its own, and every average is flagged a lower bound
 * while it has none (docs/errors.md). Kept whenever something is measured
 * in a scene with two or more large spheres, else VL_ERR_INPUT. */
vl_code vl_obs_get_configuration(const vl_world *w, vl_obs_value *n_LL);

/* ---- Time series, one row per kept sample (at most series_points; when full
 * every other row is dropped and the spacing doubles). Columns of the
 * observables that are off hold NaN. Instantaneous values of one sample. */
typedef enum vl_obs_col {
    VL_COL_TIME = 0,      /* t [s] */
    VL_COL_T_LARGE,       /* horizontal T of the large spheres [J] */
    VL_COL_T_SMALL,       /* [J] */
    VL_COL_TZ_LARGE,      /* vertical T [J] */
    VL_COL_TZ_SMALL,      /* [J] */
    VL_COL_P,             /* virial pressure [Pa] */
    VL_COL_P_SMALL,       /* [Pa] */
    VL_COL_SEG_FRACTION,  /* largest-cluster fraction [1] */
    VL_COL_SEG_NEIGHBOURS,/* mean L-L neighbours [1] */
    VL_COL_E_KINETIC,     /* [J] */
    VL_COL_E_POTENTIAL,   /* [J] */
    VL_COL_E_ELASTIC,     /* [J] */
    VL_COL_W_PLATES,      /* since the baseline [J] */
    VL_COL_DISSIPATED,    /* since the baseline [J] */
    VL_COL_RESIDUAL,      /* since the baseline [J] */
    VL_COL_COUNT
} vl_obs_col;
/* Column name with its unit, e.g. "T_large_J": for table headers. */
const char *vl_obs_col_name(vl_obs_col col);
size_t vl_obs_series_len(const vl_world *w);
/* Copies min(n, len) values of one column; returns how many. */
size_t vl_obs_get_series(const vl_world *w, vl_obs_col col, double *out, size_t n);

/* --------------------------------------------------------------- recording
 *
 * A recording lets a run be repeated bit for bit: the scene, every live
 * parameter change keyed by step, and the state hash every K steps. It is
 * text, one item per line ('#' lines are comments):
 *
 *     vlayer-recording 1               VL_RECORD_FORMAT
 *     version 0.1.0                    VL_VERSION
 *     layout 11                        VL_LAYOUT_VERSION
 *     seed 42
 *     scene_hash 0123456789abcdef      vl_scene_hash of the scene below
 *     hash_every 1000                  K (0: hashes only where written)
 *     scene 61                         lines of INI text that follow
 *     [box]                            (vl_preset_write of the scene)
 *     ...
 *     step 0 hash 0123456789abcdef
 *     step 1500 param gamma 4          value printed with %.17g
 *     step 2000 hash 89abcdef01234567
 *     step 2200 clear                  vl_obs_reset
 *     step 2500 reset                  world re-initialised; steps restart at 0
 *     step 900 param friction 0.3
 *     end 1000 hash 0123456789abcdef   the run stopped at this step
 *
 * Events appear in the order they happened; steps never decrease except
 * after a reset. At a step boundary N, "param" means vl_world_set_param was
 * called with the world at step N (before stepping on) and "hash" is
 * vl_world_hash at step N after the events before it in the file. Pure text:
 * the fronts do the file I/O. */
#define VL_RECORD_FORMAT 1u

typedef enum vl_record_kind {
    VL_RECORD_PARAM = 0, /* vl_world_set_param(param, value) at step */
    VL_RECORD_HASH,      /* vl_world_hash() == hash at step */
    VL_RECORD_RESET,     /* the world was re-initialised from the scene at step */
    VL_RECORD_CLEAR,     /* vl_obs_reset() at step */
    VL_RECORD_END        /* the run stopped at step, with this hash; last line */
} vl_record_kind;

typedef struct vl_record_event {
    vl_record_kind kind;
    uint64_t step;   /* the world's step count when it happened */
    vl_param param;  /* PARAM only */
    double value;    /* PARAM only, SI */
    uint64_t hash;   /* HASH and END */
} vl_record_event;

/* The header with the scene; returns the length it needed (like snprintf). */
size_t vl_record_write_header(const vl_scene *s, uint64_t hash_every, char *buf, size_t len);
/* One event line, '\n' included; returns the length it needed. */
size_t vl_record_write_event(const vl_record_event *e, char *buf, size_t len);

/* Reading: the header first, then one event per call until VL_RECORD_END. */
typedef struct vl_record_reader {
    const char *text;    /* the whole recording, NUL-terminated */
    const char *name;    /* for messages */
    size_t pos;          /* next byte to read */
    int line;            /* lines consumed */
    uint64_t hash_every; /* K from the header */
    uint64_t last_step;  /* for the order check */
    int ended;           /* the end line was read */
} vl_record_reader;
/* Parses the header, applies its INI text onto vl_scene_default() into
 * *scene and checks it against scene_hash. VL_ERR_SNAPSHOT when the version
 * or layout differs from this build, VL_ERR_INPUT for a malformed header or
 * scene; the message says "name:line: why". */
vl_code vl_record_open(vl_record_reader *r, const char *text, const char *name, vl_scene *scene,
                       char *msg, size_t msg_len);
/* The same header, for a reader that builds the scene itself (without the
 * INI reader, which needs libinih): skips the INI text and checks the
 * header's seed and scene_hash against *scene. */
vl_code vl_record_open_scene(vl_record_reader *r, const char *text, const char *name,
                             const vl_scene *scene, char *msg, size_t msg_len);
/* The next event. VL_ERR_INPUT with "name:line: why" for a malformed line,
 * steps out of order, or text ending without an end line. */
vl_code vl_record_next(vl_record_reader *r, vl_record_event *e, char *msg, size_t msg_len);

#ifdef __cplusplus
}
#endif
#endif /* VLAYER_H */
