/* headless.h -- the batch front end's modules (vlayer-headless). */
#ifndef VL_HEADLESS_H
#define VL_HEADLESS_H

#include "vlayer.h"

#include <stdio.h>

#define HL_EXIT_OK 0
#define HL_EXIT_INPUT 2       /* bad input: the message names what */
#define HL_EXIT_NUMERIC 3     /* numerical failure or a replay that diverged */
#define HL_EXIT_INTERRUPT 130 /* SIGINT/SIGTERM: a checkpoint was written */

#define HL_MSG_LEN 1024
#define HL_PRESET_MAX_BYTES (1u << 20) /* no preset is a megabyte of text */

/* ---------------------------------------------------------------- files */

/* Reads a whole file (NUL appended, *len without it). NULL and a message on
 * failure, also when larger than max_bytes or (text) holding a NUL byte. */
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

#endif
