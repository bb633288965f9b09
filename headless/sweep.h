/* sweep.h -- sweep files: a preset, a grid of overrides and a list of seeds
 * expanded into tasks 0..n-1, each one headless run (docs/sweeps.md).
 *
 *   [sweep]  preset = NAME            a path, or a name in presets/
 *            seeds = 1-8              a list and/or ranges: 1, 2, 5-9
 *            cycles = 300             one of duration (s) | cycles | steps; absent: the preset's
 *            out = runs/fig4c         where the tasks write (default runs/<sweep name>)
 *            time = 1-00:00:00        Slurm time limit of one task (--slurm)
 *   [vary]   section.key = v1, v2...  the grid is the product of these lists
 *   [set]    section.key = value      fixed overrides of every task
 *
 * Task i is point i / n_seeds (the grid in file order, the last key fastest)
 * and seed i % n_seeds; it writes OUT/<point>/seed-<s>/, where <point> is
 * "key=value,key=value" of its [vary] values ("base" with no [vary]).
 * Parsing and expansion are pure; the file reads are in hl_sweep_main. */
#ifndef VL_HEADLESS_SWEEP_H
#define VL_HEADLESS_SWEEP_H

#include "headless.h"

#include <stddef.h>
#include <stdint.h>

#define HL_EXIT_INCOMPLETE 4 /* --aggregate: some tasks are missing or failed */

#define HL_SWEEP_MAX_VARY 8       /* keys in [vary] */
#define HL_SWEEP_MAX_VALUES 64    /* values of one [vary] key */
#define HL_SWEEP_MAX_SET 64       /* keys in [set] */
#define HL_SWEEP_MAX_SEEDS 4096   /* seeds of one sweep */
#define HL_SWEEP_MAX_TASKS 1000000 /* a Slurm array is smaller than this on any cluster */
#define HL_SWEEP_TEXT 208         /* one key or value (an INI line is at most 200 characters) */
#define HL_SWEEP_PATH 4096

typedef enum hl_sweep_length { HL_LEN_PRESET, HL_LEN_STEPS, HL_LEN_CYCLES, HL_LEN_DURATION } hl_sweep_length;

typedef struct hl_sweep_vary {
    char key[HL_SWEEP_TEXT];                          /* "section.key" */
    char values[HL_SWEEP_MAX_VALUES][HL_SWEEP_TEXT];  /* as written, blanks trimmed */
    int n_values;
    int line;
} hl_sweep_vary;

typedef struct hl_sweep {
    char path[HL_SWEEP_PATH];      /* the sweep file, for messages */
    char name[256];                /* its base name without .ini */
    char preset[HL_SWEEP_PATH];    /* [sweep] preset as written */
    int preset_line;
    uint64_t seeds[HL_SWEEP_MAX_SEEDS];
    int n_seeds;
    hl_sweep_length length;        /* which of the next three holds */
    uint64_t steps;
    double cycles, duration_s;
    char out[HL_SWEEP_PATH];       /* without a trailing '/' */
    char time[64];                 /* Slurm --time of one task */
    hl_sweep_vary vary[HL_SWEEP_MAX_VARY];
    int n_vary;
    char set[HL_SWEEP_MAX_SET][2 * HL_SWEEP_TEXT]; /* "section.key=value" */
    int set_line[HL_SWEEP_MAX_SET];
    int n_set;
    size_t n_points, n_tasks;
} hl_sweep;

/* One task: what `vlayer-headless --sweep FILE --task I` runs. */
typedef struct hl_sweep_task {
    size_t index, point;
    uint64_t seed;
    char point_name[HL_SWEEP_PATH]; /* "key=value,..." or "base" */
    char dir[2 * HL_SWEEP_PATH + 32]; /* OUT/<point>/seed-<s> */
    char vary_sets[HL_SWEEP_MAX_VARY][2 * HL_SWEEP_TEXT]; /* this point's overrides */
    int n_vary;
} hl_sweep_task;

/* Parses sweep-file text (name for messages). Every error names the file,
 * line and key. Checks the form only; hl_sweep_check checks the keys. */
int hl_sweep_parse(hl_sweep *s, const char *text, const char *name, char *msg, size_t msg_len);
/* Checks every [set] and [vary] key and value against the preset key table
 * (vl_preset_set on the preset's scene) and every grid point's scene
 * (vl_scene_check), and that no two points share a directory. */
int hl_sweep_check(const hl_sweep *s, const char *preset_text, const char *preset_path,
                   char *msg, size_t msg_len);
/* Task i (i < s->n_tasks). */
void hl_sweep_task_get(const hl_sweep *s, size_t i, hl_sweep_task *t);
/* The overrides of a task in the order they apply: [set], then the point's
 * [vary] values. Returns the count; pointers into s and t. */
int hl_sweep_task_sets(const hl_sweep *s, const hl_sweep_task *t, const char **sets, int max);

/* --sweep FILE --list | --task I | --slurm | --aggregate (a: the command line;
 * sweep_cmd.c). */
int hl_sweep_main(hl_run *r);

/* Shared by sweep.c and sweep_cmd.c: vsnprintf into a message buffer that
 * may be NULL; a value as a directory-name part (blanks dropped, anything but
 * [A-Za-z0-9._+-] replaced by '_'); the [vary] value indices of a grid point;
 * the scene of a task, assembled as every run's is (vl_scene_assemble): 0, or
 * -1 and a message naming the sweep file's line of a bad override. */
void hl_sweep_say(char *msg, size_t len, const char *fmt, ...) __attribute__((format(printf, 3, 4)));
void hl_sweep_name_part(const char *v, char *out, size_t len);
void hl_sweep_point_of(const hl_sweep *s, size_t point, int idx[HL_SWEEP_MAX_VARY]);
int hl_sweep_task_scene(const hl_sweep *s, const hl_sweep_task *t, const char *preset_text,
                        const char *preset_path, int threads, vl_scene *scene, char *msg,
                        size_t msg_len);

/* ------------------------------------------------------------ aggregate */

#define HL_MANIFEST_MAX_SCALARS 96

/* The top-level scalars of a manifest.json: numbers (null is NaN) and the
 * strings status and final_hash. Pure: text in, values out. */
typedef struct hl_manifest {
    int n;
    char names[HL_MANIFEST_MAX_SCALARS][64];
    double values[HL_MANIFEST_MAX_SCALARS];
    char status[64];
    char final_hash[24];
    char scene_hash[24]; /* vl_scene_hash of the run's scene ("" in older manifests) */
} hl_manifest;
int hl_manifest_parse(const char *text, hl_manifest *m, char *msg, size_t msg_len);
/* 0 for the scalars that say how and where a task ran, not what it computed
 * (left out of a summary), else 1 (manifest.c). */
int hl_manifest_summarised(const char *name);

#endif
