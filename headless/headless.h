/* headless.h -- the batch front end's modules (vlayer-headless). */
#ifndef VL_HEADLESS_H
#define VL_HEADLESS_H

#include "vlayer.h"
#include "../front/front.h" /* the set-up both fronts share */
#include "output.h"

#include <stdio.h>

#define HL_EXIT_OK 0
#define HL_EXIT_INPUT 2       /* bad input: the message names what */
#define HL_EXIT_NUMERIC 3     /* numerical failure or a replay that diverged */
#define HL_EXIT_INTERRUPT 130 /* SIGINT/SIGTERM: a checkpoint was written */

#define HL_MSG_LEN 1024

/* ---------------------------------------------------------------- files */

/* Reads a whole file (NUL appended, *len without it). NULL and a message on
 * failure, also when larger than max_bytes or (text) holding a NUL byte.
 * The fronts' vl_front_read_file under headless's name. */
char *hl_read_file(const char *path, size_t max_bytes, int text, size_t *len, char *msg,
                   size_t msg_len);

/* A file written under a temporary name and renamed into place on close. */
typedef struct hl_atomic {
    FILE *f;
    char path[4096];
    char tmp[4096];
} hl_atomic;
int hl_atomic_open(hl_atomic *a, const char *path, char *msg, size_t msg_len);
/* Renames on success; on failure (or discard) removes the temporary. */
int hl_atomic_close(hl_atomic *a, int discard, char *msg, size_t msg_len);

/* mkdir -p: dir and every missing parent; 0, or -1 with errno. */
int hl_make_dirs(const char *dir);

/* ----------------------------------------------------------- checkpoint */

/* checkpoint.bin: a fixed header, the scene as INI text, the thermo rows
 * written so far, the core's snapshot, and an FNV-1a checksum of all of it.
 * Integers are in the machine's byte order (the header's magic tells). */
#define HL_CKPT_MAGIC "VLCHKPT"
#define HL_CKPT_FORMAT 1u

typedef struct hl_ckpt_header {
    char magic[8];            /* HL_CKPT_MAGIC, NUL-padded */
    uint32_t format;          /* HL_CKPT_FORMAT */
    uint32_t layout;          /* VL_LAYOUT_VERSION of the writer */
    char version[16];         /* VL_VERSION of the writer */
    uint64_t scene_hash;      /* vl_scene_hash of the scene */
    uint64_t world_hash;      /* vl_world_hash at the checkpoint */
    uint64_t step;            /* steps done */
    uint64_t target_step;     /* the run's last step */
    uint64_t scene_len;       /* bytes of INI text */
    uint64_t thermo_len;      /* bytes of thermo rows */
    uint64_t snapshot_len;    /* bytes of vl_world_snapshot */
} hl_ckpt_header;

typedef struct hl_ckpt {
    hl_ckpt_header h;
    const char *scene_text;   /* into the buffer; not NUL-terminated */
    const char *thermo_text;
    const unsigned char *snapshot;
} hl_ckpt;

/* Validates a checkpoint read into buf (magic, format, version, layout,
 * lengths, checksum, text). Returns VL_OK, VL_ERR_SNAPSHOT (another version
 * or layout) or VL_ERR_INPUT (damaged), with a message. Pure: no I/O. */
vl_code hl_ckpt_parse(const void *buf, size_t len, hl_ckpt *out, char *msg, size_t msg_len);
/* Writes a checkpoint to an open stream; 0 on success. */
int hl_ckpt_write(FILE *f, const vl_world *w, uint64_t target_step, const char *scene_text,
                  size_t scene_len, const char *thermo, size_t thermo_len, void *snap_buf);

/* Saves a checkpoint to path: written to path.tmp, fsync'd, renamed, and the
 * directory fsync'd, so a kill or crash at any moment leaves at path either
 * the previous checkpoint or this one, whole. 0, or -1 and a message. */
int hl_ckpt_save(const char *path, const vl_world *w, uint64_t target_step, const char *scene_text,
                 size_t scene_len, const char *thermo, size_t thermo_len, void *snap_buf,
                 char *msg, size_t msg_len);

/* ------------------------------------------------------- command line */

#define HL_MAX_SETS 256
#define HL_SCENE_TEXT_MAX 16384 /* bytes of INI text vl_preset_write may need */

/* What --sweep FILE does (sweep.c). */
typedef enum hl_sweep_mode {
    HL_SWEEP_NONE, HL_SWEEP_LIST, HL_SWEEP_TASK, HL_SWEEP_SLURM, HL_SWEEP_AGGREGATE
} hl_sweep_mode;

typedef struct hl_args {
    const char *preset;
    const char *sets[HL_MAX_SETS];
    int n_sets;
    int have_seed;
    uint64_t seed;
    int n_lengths;            /* how many of --steps/--cycles/--duration */
    uint64_t steps;
    double cycles, duration_s;
    const char *out;
    int threads;              /* 0: not given */
    const char *resume;
    const char *replay;
    uint64_t hash_every;
    uint64_t dump_every;      /* trajectory.xyz frames every N steps; 0: none */
    int force, quiet;
    double checkpoint_every_s; /* --checkpoint-every [wall s]; 0: only at the end and on a signal */
    const char *sweep;         /* --sweep FILE (sweep.h) */
    hl_sweep_mode sweep_mode;
    uint64_t task;             /* --task I */
} hl_args;

/* "vlayer-headless: " and the message on stderr; returns code. */
int hl_fail(int code, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void hl_usage(FILE *f);
/* Parses and cross-checks the options (--help exits); 0 or an exit code. */
int hl_parse_args(int argc, char **argv, hl_args *a);

/* ---------------------------------------------------------------- scene */

/* The scene of a's preset, --set and --seed (and threads when > 0), built
 * as both fronts build it (vl_front_scene); the preset's path in path, its
 * text in *text (NULL: not kept). 0, or HL_EXIT_INPUT after the message. */
int hl_scene_build(const hl_args *a, vl_scene *s, int threads, char *path, size_t path_len,
                   char **text);
/* Steps of the run: the command line's length, else the scene's. */
int hl_run_steps(const hl_args *a, const vl_scene *s, uint64_t *steps);
/* First differing "key = value" between two scene texts, threads ignored. */
void hl_scene_diff(const char *a, size_t alen, const char *b, char *out, size_t out_len);

/* -------------------------------------------------------------- the run */

typedef struct hl_run {
    hl_args a;
    char preset_path[4096];
    char *preset_text;
    char preset_name[256];    /* base name without .ini */
    vl_scene scene;
    char scene_text[HL_SCENE_TEXT_MAX];
    size_t scene_len;
    uint64_t target;          /* last step */
    uint64_t thermo_every;    /* [steps] */
    vl_world *w;
    void *mem;
    void *snap;               /* snapshot scratch */
    char out_dir[4096];
    hl_text thermo;           /* thermo rows so far (also kept in checkpoints) */
    hl_text record;           /* record.txt (--hash-every) */
    FILE *trajectory;         /* trajectory.xyz (--dump-every), open for appending */
    uint64_t start_step;
    uint64_t start_rebuilds;  /* the neighbour list's, when this process began */
    const char *resumed_from;
} hl_run;

double hl_now_s(void); /* monotonic clock [s] */
/* The world of r->scene and its snapshot scratch; 0 or an exit code. */
int hl_alloc_world(hl_run *r);
/* The whole run of r->a; returns the exit status (HL_EXIT_*). */
int hl_run_main(hl_run *r);
/* --replay r->a.replay; returns the exit status. */
int hl_replay_main(hl_run *r);

/* ----------------------------------------------------------- trajectory */

/* DIR/trajectory.xyz of --dump-every (trajectory.c). */
void hl_trajectory_path(const hl_run *r, char *path, size_t len);
/* Opens it for the run (a resumed run's cut back to its start step) and
 * writes the first frame when the start step is a multiple of dump_every. */
int hl_trajectory_open(hl_run *r, char *msg, size_t msg_len);
/* Appends the world's frame and flushes it. */
int hl_trajectory_frame(hl_run *r, char *msg, size_t msg_len);
int hl_trajectory_close(hl_run *r, char *msg, size_t msg_len);

#endif
