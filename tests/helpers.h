/* helpers.h -- shared by the cmocka tests: worlds in malloc'd memory, scenes
 * with given counts, placing spheres through vl_world_set_particle, and
 * reading a sphere back by its stable id. Header-only (each test is one
 * translation unit). */
#ifndef VL_TEST_HELPERS_H
#define VL_TEST_HELPERS_H

#include "vlayer.h"

#include <math.h>
#include <stdarg.h>
#include <stdbool.h>
#include <stddef.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <setjmp.h>
#include <cmocka.h>

/* A world and the block it lives in. */
typedef struct vt_world {
    vl_world *w;
    void *mem;
    size_t bytes;
} vt_world;

/* Inits a world of `s` in a fresh aligned block; on failure returns w = NULL
 * and leaves the status in *st (if given). */
static inline vt_world vt_world_new(const vl_scene *s, vl_status *st)
{
    vt_world t = { NULL, NULL, 0 };
    char msg[VL_MSG_LEN];
    if (vl_scene_check(s, msg, sizeof msg) != VL_OK) {
        if (st) {
            memset(st, 0, sizeof *st);
            st->code = VL_ERR_INPUT;
            snprintf(st->message, sizeof st->message, "%s", msg);
        }
        return t;
    }
    t.bytes = vl_world_size(s);
    /* aligned_alloc wants a multiple of the alignment */
    size_t rounded = (t.bytes + VL_WORLD_ALIGN - 1) / VL_WORLD_ALIGN * VL_WORLD_ALIGN;
    t.mem = aligned_alloc(VL_WORLD_ALIGN, rounded);
    if (!t.mem) return t;
    t.w = vl_world_init(t.mem, t.bytes, s, st);
    if (!t.w) {
        free(t.mem);
        t.mem = NULL;
    }
    return t;
}

static inline void vt_world_free(vt_world *t)
{
    if (t->w) vl_world_destroy(t->w);
    free(t->mem);
    t->w = NULL;
    t->mem = NULL;
}

/* Inits or fails the test with the core's message. */
static inline vt_world vt_world_must(const vl_scene *s)
{
    vl_status st;
    memset(&st, 0, sizeof st);
    vt_world t = vt_world_new(s, &st);
    if (!t.w) fail_msg("world init failed: %s", st.message);
    return t;
}

/* A scene of `n_large` large and `n_small` small spheres (explicit counts),
 * everything else at the defaults. */
static inline vl_scene vt_scene_counts(int64_t n_large, int64_t n_small)
{
    vl_scene s = vl_scene_default();
    s.species[0].count = n_large;
    s.species[1].count = n_small;
    return s;
}

/* Storage slot of the sphere with stable id `id` (slots change at rebuilds). */
static inline size_t vt_slot(const vl_world *w, uint32_t id)
{
    vl_particles p = vl_world_particles(w);
    for (size_t i = 0; i < p.n; i++)
        if (p.id[i] == id) return i;
    fail_msg("no sphere with id %u", id);
    return 0;
}

/* Sets every sphere's position and velocity (spins zero) through
 * vl_world_set_particle. Each call evaluates forces at once, so a sphere is
 * only moved when its target is clear of the spheres not yet moved (a deep
 * transient overlap would trip the health check). */
static inline void vt_place(vl_world *w, size_t n, const double (*pos)[3], const double (*vel)[3])
{
    enum { VT_MAX_PLACE = 64 };
    assert_true(n <= VT_MAX_PLACE);
    int done[VT_MAX_PLACE] = { 0 };
    size_t left = n;
    while (left > 0) {
        size_t progress = 0;
        for (size_t k = 0; k < n; k++) {
            if (done[k]) continue;
            vl_particles p = vl_world_particles(w);
            size_t i = vt_slot(w, (uint32_t)k);
            int clear = 1;
            for (size_t m = 0; m < n && clear; m++) {
                if (m == k || done[m]) continue;
                size_t j = vt_slot(w, (uint32_t)m);
                double dx = pos[k][0] - p.x[j], dy = pos[k][1] - p.y[j], dz = pos[k][2] - p.z[j];
                double rr = p.radius[i] + p.radius[j];
                if (dx * dx + dy * dy + dz * dz < rr * rr) clear = 0;
            }
            if (!clear) continue;
            double zero[3] = { 0.0, 0.0, 0.0 };
            vl_code c = vl_world_set_particle(w, (uint32_t)k, pos[k], vel ? vel[k] : zero, zero);
            if (c != VL_OK) fail_msg("set_particle(%zu): %s", k, vl_world_status(w)->message);
            done[k] = 1;
            left--;
            progress++;
        }
        if (!progress) fail_msg("vt_place: no order avoids a transient overlap");
    }
}

/* True if every double of every particle array is finite. */
static inline int vt_state_finite(const vl_world *w)
{
    vl_particles p = vl_world_particles(w);
    const double *arr[] = { p.x, p.y, p.z, p.vx, p.vy, p.vz, p.wx, p.wy, p.wz, p.radius, p.mass };
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++)
        for (size_t i = 0; i < p.n; i++)
            if (!isfinite(arr[k][i])) return 0;
    return 1;
}

#endif
