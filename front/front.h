/* front.h -- what the two fronts (tui/ and headless/) share: reading a
 * preset found by name, the scene assembled from it, and the extended-XYZ
 * frame. The decisions and the parsing are the core's (vl_scene_assemble,
 * vl_preset_candidate: no I/O there); the few lines that touch files live
 * here, once, so neither front writes them again and the fronts still
 * depend on core/ only, never on each other. */
#ifndef VL_FRONT_H
#define VL_FRONT_H

#include "vlayer.h"

#include <stdio.h>

#define VL_FRONT_PRESET_MAX_BYTES (1u << 20) /* no preset is a megabyte of text */
#define VL_FRONT_PATH_LEN 4096

/* Reads a whole file (NUL appended, *len without it). NULL and a message
 * "cannot read PATH: why" on failure, also when larger than max_bytes or
 * (text) holding a NUL byte. */
char *vl_front_read_file(const char *path, size_t max_bytes, int text, size_t *len, char *msg,
                         size_t msg_len);

/* The installed data directory compiled in ($(PREFIX)/share/vlayer). */
const char *vl_front_datadir(void);

/* Finds the preset `name` (vl_preset_candidate's order, with $VLAYER_DATA
 * and the installed share/vlayer) and reads it; its path in path. NULL and a
 * message naming every place looked in when it is nowhere. */
char *vl_front_read_preset(const char *name, char *path, size_t path_len, char *msg,
                           size_t msg_len);

/* The whole set-up of a front's scene: the preset `name` found and read,
 * then vl_scene_assemble with u's overrides, seed and threads (u->text and
 * u->name are filled here). The preset's path in path; its text in *text
 * when text is not NULL (the caller frees it). VL_ERR_INPUT and a message on
 * any failure. */
vl_code vl_front_scene(vl_scene *s, const char *name, vl_setup *u, char *path, size_t path_len,
                       char **text, char *msg, size_t msg_len);

/* One extended-XYZ frame of w (final.xyz, each frame of trajectory.xyz, the
 * TUI's snapshot): particles by id, positions wrapped into the periodic box,
 * z in the lab frame. Columns: species (the element, Fe: the spheres are
 * steel, so ASE reads symbols and masses), pos, velo, radius, kind (L large,
 * s small), id. 0 on success, -1 (out of memory or a write error). */
int vl_front_xyz_frame(FILE *f, const vl_world *w);

#endif
