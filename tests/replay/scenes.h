/* scenes.h -- the scenes of make replay-check, built in C (the replay
 * driver has no INI reader: it is built without libinih), and the live
 * changes the recorder makes. Shared by record.c and replay.c. */
#ifndef VL_REPLAY_SCENES_H
#define VL_REPLAY_SCENES_H

#include "vlayer.h"

#include <stdint.h>
#include <string.h>

/* A live change: at step, vl_world_set_param(param, value). */
typedef struct replay_change {
    uint64_t step;
    vl_param param;
    double value;
} replay_change;

#define REPLAY_MAX_CHANGES 8

typedef struct replay_scene {
    const char *name;
    uint64_t steps;      /* run length */
    uint64_t hash_every; /* a hash line every this many steps */
    int n_changes;
    replay_change change[REPLAY_MAX_CHANGES];
} replay_scene;

/* layer: the paper's layer in a 40 mm box (about 170 spheres), history
 *   friction, started with random velocities (the normal deviates: log,
 *   cos), G(r) and temperatures sampled; Gamma and nu changed live (the
 *   drive's blend) and the friction.
 * dense: 514 spheres (small volume fraction 0.25), Coulomb friction, the
 *   energy balance summed every step; short, for the emulated CPU.
 * short: layer, fewer steps (make test's gcc/clang check). */
static const replay_scene replay_scenes[] = {
    { "layer", 30000, 1000, 5,
      { { 2500, VL_PARAM_GAMMA, 3.6 }, { 4700, VL_PARAM_FREQUENCY, 31.0 },
        { 8000, VL_PARAM_FRICTION, 0.3 }, { 9100, VL_PARAM_GAMMA, 3.4 },
        { 21000, VL_PARAM_FREQUENCY, 30.0 } } },
    { "dense", 6000, 500, 2,
      { { 1000, VL_PARAM_GAMMA, 3.0 }, { 2100, VL_PARAM_FREQUENCY, 29.0 } } },
    { "short", 3000, 500, 2,
      { { 700, VL_PARAM_GAMMA, 3.6 }, { 1900, VL_PARAM_FREQUENCY, 31.0 } } },
};
#define REPLAY_N_SCENES (sizeof replay_scenes / sizeof replay_scenes[0])

static inline const replay_scene *replay_find(const char *name)
{
    for (size_t i = 0; i < REPLAY_N_SCENES; i++)
        if (!strcmp(replay_scenes[i].name, name)) return &replay_scenes[i];
    return NULL;
}

#define REPLAY_BOX_M 0.040           /* box side [m] */
#define REPLAY_START_SPEED_M_S 0.5   /* rms initial speed [m/s] */
#define REPLAY_DENSE_SMALL_FRACTION 0.25
#define REPLAY_SAMPLE_EVERY 200      /* steps between observable samples */

static inline vl_scene replay_scene_of(const replay_scene *r)
{
    vl_scene s = vl_scene_default();
    s.lx_m = s.ly_m = REPLAY_BOX_M;
    s.initial_speed_m_s = REPLAY_START_SPEED_M_S;
    s.seed = 7;
    s.measure.sample_every = REPLAY_SAMPLE_EVERY;
    if (!strcmp(r->name, "dense")) {
        s.species[1].volume_fraction = REPLAY_DENSE_SMALL_FRACTION;
        s.tangential = VL_TANGENTIAL_COULOMB;
        s.measure.energy = 1;
        s.seed = 3;
    } else {
        s.tangential = VL_TANGENTIAL_HISTORY;
        s.measure.gr = VL_GR_LL;
        s.measure.temperatures = 1;
    }
    return s;
}

/* Runs scene r in w from step 0: the live changes at their steps, a hash
 * every hash_every steps and the end, each handed to emit in the order of a
 * recording. Returns the step's code (VL_OK at the end). */
static inline vl_code replay_run(const replay_scene *r, vl_world *w,
                                 void (*emit)(const vl_record_event *e))
{
    int next = 0;
    for (uint64_t n = 0;; n++) {
        while (next < r->n_changes && r->change[next].step == n) {
            const replay_change *c = &r->change[next++];
            vl_code pc = vl_world_set_param(w, c->param, c->value);
            if (pc != VL_OK) return pc;
            vl_record_event e = { VL_RECORD_PARAM, n, c->param, c->value, 0 };
            emit(&e);
        }
        if (n == r->steps || n % r->hash_every == 0) {
            vl_record_event e = { n == r->steps ? VL_RECORD_END : VL_RECORD_HASH, n, 0, 0.0,
                                  vl_world_hash(w) };
            emit(&e);
        }
        if (n == r->steps) return VL_OK;
        vl_code c = vl_world_step(w, 1);
        if (c != VL_OK) return c;
    }
}

#endif
