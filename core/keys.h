/* keys.h -- the table of scene keys (keys.c), shared by the preset reader
 * and writer (preset.c) and the scene check (scene.c). Internal. */
#ifndef VL_KEYS_H
#define VL_KEYS_H

#include "internal.h"

/* The field's C type follows from the kind: double, int, int64_t, uint64_t,
 * and int for yes/no and for a choice (a C enum). */
typedef enum key_kind { KK_REAL, KK_INT, KK_I64, KK_U64, KK_BOOL, KK_ENUM } key_kind;

/* Physical dimension of a key, for the unit suffixes it accepts. */
typedef enum key_unit {
    KU_NONE, KU_LENGTH, KU_TIME, KU_FREQ, KU_DENSITY, KU_STIFF, KU_FORCE, KU_ACCEL, KU_SPEED
} key_unit;

/* Either/or pairs (count | volume_fraction, stiffness | contact_time,
 * dt | steps_per_contact, duration | cycles). One member of each is the
 * switch: the pair uses it while it is given (a count >= 0, a real nonzero),
 * else the other; setting the other sets the switch to "not given" (-1 for a
 * count, else 0). */
typedef enum key_pair {
    KP_NONE, KP_COUNT_L, KP_COUNT_S, KP_STIFFNESS, KP_DT, KP_LENGTH
} key_pair;

typedef struct key_def {
    const char *section, *name;
    key_kind kind;
    key_unit unit;
    double lo, hi;      /* allowed range, SI */
    int lo_open;        /* 1: lo itself is not allowed */
    size_t offset;      /* field in vl_scene */
    key_pair pair;
    int is_switch;      /* 1: the switch member of its pair */
    const char *const *enums; /* KK_ENUM: names, NULL-terminated, index = value */
    const char *help;
} key_def;

#define VL_KEY_COUNT 53
extern const key_def vl__keys[VL_KEY_COUNT];

/* Unit name for messages ("" without a unit). */
const char *vl__key_unit(const key_def *k);
/* The species a key of [large] or [small] belongs to (0, 1), else -1. */
int vl__key_species(const key_def *k);
/* The value of k's field as a double; with shift > 0, of the same field
 * `shift` entries of s->species further on (the scene check reads species 2
 * and 3 through the [large] rows). vl__key_put stores one, converted to the
 * field's type. */
double vl__key_get(const vl_scene *s, const key_def *k, int shift);
void vl__key_put(vl_scene *s, const key_def *k, int shift, double v);
/* Whether k is in use: outside a pair always, in a pair when its member is
 * the one selected (shift as for vl__key_get). */
int vl__key_active(const vl_scene *s, const key_def *k, int shift);
/* After k was set: its pair switched to k. */
void vl__key_select(vl_scene *s, const key_def *k);
/* The other member of k's pair (an index into vl__keys), or -1. */
int vl__key_partner(const key_def *k);
/* Whether v is in k's range (reals and integers), a yes/no (0 or 1) or one
 * of its choices; every seed is. */
int vl__key_in_range(const key_def *k, double v);
/* "allowed ..." for messages. */
void vl__key_describe(const key_def *k, char *buf, size_t len);

#endif
