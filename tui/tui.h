/* tui.h -- the terminal front end's internal interface (model, keys, view).
 *
 * The model (struct tui_app) owns the world and the pacing counters; the view
 * (draw.c) only reads it; the keys (keys.c) are one table that both the
 * dispatcher and the help screen use. */
#ifndef VL_TUI_H
#define VL_TUI_H

#include "vlayer.h"

#include <stdbool.h>
#include <stdint.h>
#include <stdio.h>

/* Pacing. */
#define TUI_FRAME_RATE_HZ 30.0          /* upper bound on redraws per second [1/s] */
#define TUI_MIN_COLS 80                 /* below this the "too small" screen [columns] */
#define TUI_MIN_ROWS 24                 /* [rows] */
#define TUI_RATE_SMOOTHING_S 1.0        /* time constant of the displayed rates [s] */
#define TUI_MAX_CHUNK_S 0.002           /* "as fast as possible": steps between clock reads [s] */
#define TUI_NOTE_S 4.0                  /* how long a one-line message stays up [s] */
#define TUI_TRACE_CAP 4096              /* segregation samples kept for the trace */
#define TUI_GAMMA_STEP 0.1              /* Gamma change per key press [1] */
#define TUI_FREQUENCY_STEP_HZ 1.0       /* nu change per key press [Hz] */
#define TUI_PARAM_LOG_CAP 4096          /* live changes kept since the last reset */
#define TUI_RECORD_HASH_EVERY 10000     /* steps between state hashes in a recording */

/* Steps per frame; the last entry means "as fast as possible". */
#define TUI_SPEED_MAX 0
extern const uint64_t tui_speeds[];
extern const int tui_n_speeds;

/* What the observables panels show; filled from the core's pull API each
 * frame (have_* = 0 while a quantity is not measured). */
typedef struct tui_obs {
    int have_gr;
    size_t gr_n;                 /* bins */
    const double *gr_r;          /* bin centres [m] */
    const double *gr_g;          /* G_LL(r) [1] */
    int have_fit;
    double p_over_t, p_over_t_err; /* fitted P/T [1/m^3] */
    int fit_points;              /* G(r) bins in the fit */
    double fit_chi2_dof;         /* [1] */
    int have_T;
    double T_s, T_s_err, T_L, T_L_err; /* horizontal granular temperatures [J] */
    int have_P;
    double P, P_err;             /* in-plane virial pressure [Pa] */
    double P_small, P_small_err; /* small-sphere partial pressure [Pa] */
    int have_Tdep;
    double T_dep, T_dep_err;     /* P_small / (P/T) [J] */
    /* 1 where the run is still too short for that error's plateau: the
     * error shown is a lower bound */
    int lb_p_over_t, lb_T_s, lb_T_L, lb_P, lb_P_small, lb_T_dep;
    int have_seg;
    double seg;                  /* fraction of large spheres in the largest cluster [1] */
    double seg_neighbours;       /* mean number of large neighbours [1] */
    uint64_t samples;            /* samples accumulated since the last reset */
} tui_obs;

typedef struct tui_app {
    /* model */
    vl_scene scene;              /* the scene as read (preset, --set, --seed) */
    const char *preset_name;
    void *mem;
    size_t mem_bytes;
    vl_world *w;
    bool paused;
    bool failed;                 /* a health check stopped the run */
    char fail_msg[2 * VL_MSG_LEN];
    int speed;                   /* index into tui_speeds */
    uint64_t step_request;       /* frames-worth of steps asked by single-step */
    vl_record_event changes[TUI_PARAM_LOG_CAP]; /* live changes and clears since step 0 */
    int n_changes;
    bool changes_lost;           /* the log overflowed: this run cannot be recorded */

    /* view */
    bool help;
    bool side_view;
    bool color;
    bool utf8;
    bool need_clear;             /* full repaint next frame (resize, Ctrl-L) */

    /* recording */
    const char *record_path;     /* --record FILE, or NULL */
    FILE *record;                /* open while recording */
    char record_open_path[4096]; /* the file being written */
    int record_count;            /* recordings started in this session */
    uint64_t record_hash_every;  /* steps between hashes in the file */
    uint64_t record_last_hash_step;

    /* pacing and measured rates */
    uint64_t frame, max_frames;  /* max_frames 0: unlimited */
    double steps_per_s;          /* smoothed [1/s] */
    double frames_per_s;         /* smoothed [1/s] */
    double real_time_factor;     /* simulated over wall time [1] */
    uint64_t last_frame_steps;   /* steps run in the last frame */
    uint64_t steps_run;          /* steps run in this session, over resets */
    double draw_s;               /* smoothed time to draw one frame [s] */

    /* segregation trace, copied from the core's series: time [s], value [1] */
    double trace_t[TUI_TRACE_CAP], trace_v[TUI_TRACE_CAP];
    int trace_n;

    char note[160];              /* a one-line message (snapshot written, ...) */
    double note_until;           /* wall time at which it disappears [s] */
    bool quit;
} tui_app;

/* main.c: the model operations the keys call. */
double tui_now(void);
void tui_note(tui_app *a, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void tui_change_param(tui_app *a, vl_param p, double value);
int tui_reset(tui_app *a, uint64_t seed);
void tui_clear_stats(tui_app *a);
void tui_snapshot(tui_app *a);

/* rec.c: recording through the core's format. */
void tui_record_toggle(tui_app *a);
int tui_record_begin(tui_app *a, const char *path); /* 0 or errno; message in a->note */
void tui_record_param(tui_app *a, vl_param p, double value); /* log (and write) a change */
void tui_record_clear(tui_app *a);                           /* log (and write) a clear */
vl_code tui_record_step(tui_app *a, uint64_t n);             /* step, hashing on the way */

/* keys.c */
typedef void (*tui_action)(tui_app *a);
typedef struct tui_key {
    int key;             /* curses key code */
    int alt;             /* a second code for the same action, 0 if none */
    const char *name;    /* as shown: "p", "+", "^L" */
    const char *bar;     /* short label for the key bar, NULL: help only */
    const char *help;    /* one line for the help screen */
    tui_action act;
} tui_key;
extern const tui_key tui_keys[];
extern const int tui_n_keys;
/* Runs the action bound to `key`; returns false if none is. */
bool tui_key_dispatch(tui_app *a, int key);

/* obs.c: fills *o from the core (the view never calls the core's observables). */
void tui_obs_pull(const tui_app *a, tui_obs *o);
void tui_obs_reset(tui_app *a);
/* Copies the core's segregation time series into a->trace_*. */
void tui_obs_trace(tui_app *a);

/* draw.c */
void tui_draw_init(tui_app *a);
void tui_draw(tui_app *a, const tui_obs *o);

/* xyz.c: extended XYZ of the current state; 0 on success, errno otherwise. */
int tui_write_xyz(const vl_world *w, const char *path);

#endif
