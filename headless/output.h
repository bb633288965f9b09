/* output.h -- the files of a headless run (DESIGN section 6). */
#ifndef VL_HEADLESS_OUTPUT_H
#define VL_HEADLESS_OUTPUT_H

#include "vlayer.h"

#include <stddef.h>

/* A growing text buffer. */
typedef struct hl_text {
    char *buf;
    size_t len, cap;
} hl_text;
void hl_text_add(hl_text *t, const char *s, size_t n);
void hl_text_printf(hl_text *t, const char *fmt, ...) __attribute__((format(printf, 2, 3)));
void hl_text_free(hl_text *t);

/* Compiler and the flags it reports about itself. */
const char *hl_build_info(void);

/* thermo: the "Step ..." column line (with '\n') and one row of the state. */
const char *hl_thermo_columns(void);
void hl_thermo_row(hl_text *t, const vl_world *w);

/* First output file that exists in dir (skipping `allowed`), or NULL. */
const char *hl_outputs_existing(const char *dir, const char *allowed);

typedef struct hl_result {
    const char *preset_path;
    const char *const *sets;
    int n_sets;
    const char *scene_text;
    const char *out_dir;
    double wall_s, loop_s;    /* this process [s] */
    uint64_t steps_done;      /* by this process */
    uint64_t rebuilds;        /* of the neighbour list, by this process */
    double rate;              /* particle-steps per second */
    const char *resumed_from; /* NULL unless --resume */
    const vl_status *status;
    const char *trajectory;   /* "trajectory.xyz" when --dump-every wrote one, else NULL */
} hl_result;

/* Writes manifest.json, thermo.tsv, series.tsv, gr.tsv, vdist.tsv, msd.tsv,
 * drag.tsv (those measured), final.xyz and record.txt (when given). 0 on
 * success; otherwise a message. */
int hl_write_outputs(const vl_world *w, const hl_result *res, const hl_text *thermo,
                     const hl_text *record, char *msg, size_t msg_len);

#endif
