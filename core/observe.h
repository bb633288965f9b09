/* observe.h -- the observables' workspace, shared by observe.c (layout,
 * dispatch, the plain averages), observe_pairs.c (grid search, G(r),
 * clusters, the depletion fit's pull), observe_msd.c (MSD, drift, D) and
 * observe_energy.c (energy balance). Internal to the core. */
#ifndef VL_OBSERVE_H
#define VL_OBSERVE_H

#include "internal.h"

#define LARGE 0
#define SMALL 1
enum { EN_PAIRS = 0, EN_PLATE_REL, EN_DRIVE, EN_DRAG, ENERGY_CLASSES };

typedef struct obs_head {
    uint64_t samples;         /* since init or reset */
    uint64_t series_len;      /* rows kept */
    uint64_t series_stride;   /* samples between kept rows */
    uint64_t series_seen;     /* samples offered to the series */
    uint64_t msd_samples;     /* samples offered to the MSD */
    uint64_t level_count[VL_MSD_MAX_LEVELS]; /* positions stored per level */
    uint64_t level_head[VL_MSD_MAX_LEVELS];  /* slot of the newest position per level */
    int energy_base;          /* 1 once the energy baseline is taken */
    double e0_mech_J;         /* kinetic + potential at the baseline [J] */
    double e0_elastic_J;      /* elastic at the baseline [J] */
    double w0_pairs_J, w0_plate_rel_J, w0_drive_J, w0_drag_J; /* work integrals then [J] */
    /* the last step's dt/2 F.v per class (pairs, plates rel., drive, drag) and
     * dt^2/8 sum |F|^2/m + |T|^2/I: the trapezoid's end corrections [J] */
    double half_J[ENERGY_CLASSES], q_J;
    double half0_J[ENERGY_CLASSES], q0_J; /* the same at the baseline [J] */
    double vdist_out[VL_MAX_SPECIES];   /* values beyond the histogram range */
    double vdist_total[VL_MAX_SPECIES]; /* values offered */
    double seg_fraction, seg_neighbours; /* last sample [1] */
} obs_head;

/* The workspace layout, recomputed from the scene (cheap). */
typedef struct obs_layout {
    size_t bytes;
    int ns;                       /* species */
    size_t n, nl;                 /* spheres, large spheres */
    int gr_pairs;                 /* G(r) pair types measured */
    size_t gr_bins;
    int pair_a[VL_MAX_SPECIES * (VL_MAX_SPECIES + 1) / 2];
    int pair_b[VL_MAX_SPECIES * (VL_MAX_SPECIES + 1) / 2];
    /* quantity indices into the blocked vector, -1 when off */
    long q_gr, q_T, q_kurt, q_P, q_seg;
    /* the large spheres' configuration: their mean number of large
     * neighbours n_LL (segregation's own entry when measured), the slow
     * variable every other average's plateau waits for; -1 with fewer than
     * two large spheres */
    long q_cfg;
    bool cfg_own;                 /* q_cfg is an entry of its own (segregation off) */
    size_t nq;
    /* the depletion fit's window: LL bins [win_k0, win_k0 + win_n); with
     * cov_m = win_n + 2 (the bins, P, P_small) their cross sums per level are
     * kept (0: window too wide, see VL_BLOCK_COV_MAX) */
    size_t win_k0, win_n, cov_m;
    bool drift;                   /* the tagged spheres' drift velocity, blocked on its own */
    size_t vbins;                 /* velocity histogram bins per species, 0 when off */
    size_t lags;                  /* MSD lags, 0 when off (see lag_samples) */
    int levels;                   /* MSD levels of VL_MSD_SLOTS positions each */
    size_t series;                /* series capacity */
    bool gather;                  /* projected positions gathered per sample */
    /* byte offsets */
    size_t o_cur, o_bmean, o_bm2, o_bpend, o_cov, o_dmean, o_dm2, o_dpend, o_vhist, o_gstart, o_parent, o_ring, o_lag, o_series;
} obs_layout;

enum { LAG_CNT = 0, LAG_SXX_U, LAG_CNT_T, LAG_SX_T, LAG_SXX_T, LAG_SYY_T, LAG_FIELDS };

/* Lags at most: VL_MSD_SLOTS - 1 on level 0, then VL_MSD_SLOTS (1 - 1/F)
 * per level above. */
#define VL_MSD_MAX_LAGS \
    ((VL_MSD_SLOTS - 1) + (VL_MSD_MAX_LEVELS - 1) * (VL_MSD_SLOTS - VL_MSD_SLOTS / VL_MSD_FACTOR))

#define PTR(w, off, type) ((type *)(void *)((w)->a.obs + (off)))
static inline obs_head *head(const vl_world *w) { return (obs_head *)(void *)w->a.obs; }

/* observe.c */
void vl__obs_layout(const vl_scene *s, obs_layout *L);
static inline bool layout_of(const vl_world *w, obs_layout *L)
{
    vl__obs_layout(&w->scene, L);
    return L->bytes > 0;
}
/* Mean, standard error, correlation time and flag of blocked quantity q. */
vl_obs_value vl__obs_blocked(const vl_world *w, const obs_layout *L, long q);
/* The level no average's plateau may lie below: the configuration's plateau
 * level, VL_BLOCK_FLOOR_NONE while it has none, 0 without large spheres. */
int vl__obs_floor(const vl_world *w, const obs_layout *L);
/* vl__obs_blocked with that level given (loops over many quantities). */
vl_obs_value vl__obs_blocked_floor(const vl_world *w, const obs_layout *L, long q, int min_level);
/* The blocked vector's accumulators, and the window's cross sums (idx[cov_m]
 * filled; returns NULL when they are not kept). */
vl_blocks vl__obs_blocks(const vl_world *w, const obs_layout *L);
const vl_block_cov *vl__obs_cov(const vl_world *w, const obs_layout *L, vl_block_cov *cov,
                                size_t idx[VL_BLOCK_COV_MAX]);
/* A blocking estimate as a value: the error, its time in samples and
 * seconds (samples sample_every dt apart), the flag. */
vl_obs_value vl__obs_value(const vl_world *w, double mean, const vl_block_est *e);

/* observe_pairs.c: projected points and their grid, filled by vl__pairs_gather */
typedef struct obs_grid {
    int ncx, ncy;
} obs_grid;
void vl__pairs_gather(vl_world *w, const obs_layout *L, obs_grid *g,
                      const uint32_t *cells[VL_MAX_SPECIES]);
void vl__gr_sample(vl_world *w, const obs_layout *L, const obs_grid *g, const uint32_t *cells[],
                   double *cur);
void vl__seg_sample(vl_world *w, const obs_layout *L, const obs_grid *g, const uint32_t *cells[],
                    double *fraction, double *neighbours);
/* n_LL alone: large neighbours per large sphere, closer than 2 r_L + 2 r_s */
double vl__seg_neighbours(vl_world *w, const obs_layout *L, const obs_grid *g,
                          const uint32_t *cells[]);

/* observe_store.c: the MSD's lags (multiple-tau): how many up to max_lag
 * samples and on how many levels; lag idx (0-based, ascending): its level
 * and k (lag = k F^level), and its length in samples. */
void vl__msd_lags(int max_lag, size_t *lags, int *levels);
size_t vl__msd_lag_level(size_t idx, size_t *k);
uint64_t vl__msd_lag_samples(size_t idx);

/* observe_msd.c */
void vl__msd_sample(vl_world *w, const obs_layout *L);

/* observe_energy.c: takes the baseline at the first sample, fills the row's
 * energy columns */
void vl__energy_sample(vl_world *w, double row[VL_COL_COUNT]);

#endif
