/* replay.c -- vlayer-headless --replay: re-runs a recording (record.txt) and
 * stops at the first state hash that differs. Writes no files. */
#define _GNU_SOURCE
#include "headless.h"

#include <inttypes.h>
#include <stdlib.h>
#include <string.h>

/* A preset and overrides given with --replay must describe the recorded scene. */
static int replay_check_scene(hl_run *r)
{
    vl_scene mine = r->scene; /* no preset: the overrides apply to the recorded scene */
    int rc;
    if (r->a.preset) {
        char path[VL_FRONT_PATH_LEN];
        rc = hl_scene_build(&r->a, &mine, 0, path, sizeof path, NULL);
    } else {
        char msg[HL_MSG_LEN];
        vl_setup u = { .sets = r->a.sets, .n_sets = r->a.n_sets, .have_seed = r->a.have_seed,
                       .seed = r->a.seed, .name = r->a.replay };
        rc = vl_scene_assemble(&mine, &u, msg, sizeof msg) != VL_OK ? hl_fail(HL_EXIT_INPUT, "%s", msg) : 0;
    }
    if (rc) return rc;
    if (vl_scene_hash(&mine) != vl_scene_hash(&r->scene))
        return hl_fail(HL_EXIT_INPUT, "--replay %s: the recording is of another scene than the "
                    "preset and overrides given (scene hash %016" PRIx64 " vs %016" PRIx64 ")",
                    r->a.replay, vl_scene_hash(&r->scene), vl_scene_hash(&mine));
    return 0;
}

static int replay_text(hl_run *r, char *text);

int hl_replay_main(hl_run *r)
{
    char msg[HL_MSG_LEN];
    size_t len;
    char *text = hl_read_file(r->a.replay, (size_t)1 << 30, 1, &len, msg, sizeof msg);
    if (!text) return hl_fail(HL_EXIT_INPUT, "--replay: %s", msg);
    int rc = replay_text(r, text);
    free(text);
    return rc;
}

static int replay_text(hl_run *r, char *text)
{
    char msg[HL_MSG_LEN];
    vl_record_reader rd;
    vl_code c = vl_record_open(&rd, text, r->a.replay, &r->scene, msg, sizeof msg);
    if (c != VL_OK) return hl_fail(HL_EXIT_INPUT, "--replay refused: %s", msg);
    snprintf(r->preset_path, sizeof r->preset_path, "%s", r->a.replay);
    if (r->a.preset || r->a.n_sets || r->a.have_seed) {
        int rc0 = replay_check_scene(r);
        if (rc0) return rc0;
    }
    if (r->a.threads) r->scene.threads = r->a.threads;
    int rc = hl_alloc_world(r);
    if (rc) return rc;
    printf("vlayer-headless %s (layout %u, %s)\n", VL_VERSION, VL_LAYOUT_VERSION, hl_build_info());
    printf("replay %s\nseed %" PRIu64 "\ndt %.17g s\n", r->a.replay, r->scene.seed, vl_world_dt(r->w));
    uint64_t checked = 0;
    double t0 = hl_now_s();
    uint64_t stepped = 0;
    for (;;) {
        vl_record_event e;
        if (vl_record_next(&rd, &e, msg, sizeof msg) != VL_OK) return hl_fail(HL_EXIT_INPUT, "--replay: %s", msg);
        if (e.step > vl_world_steps(r->w)) {
            uint64_t n = e.step - vl_world_steps(r->w);
            vl_code sc = vl_world_step(r->w, n);
            stepped += n;
            if (sc != VL_OK) {
                const vl_status *st = vl_world_status(r->w);
                return hl_fail(HL_EXIT_NUMERIC, "replay: %s at step %" PRIu64 ": %s", vl_code_name(sc),
                            st->step, st->message);
            }
        } else if (e.step < vl_world_steps(r->w)) {
            return hl_fail(HL_EXIT_INPUT, "--replay %s:%d: event at step %" PRIu64 " but the world is at step %" PRIu64,
                        r->a.replay, rd.line, e.step, vl_world_steps(r->w));
        }
        if (e.kind == VL_RECORD_PARAM) {
            if (vl_world_set_param(r->w, e.param, e.value) != VL_OK)
                return hl_fail(HL_EXIT_INPUT, "--replay %s:%d: %s = %.17g refused by the core",
                            r->a.replay, rd.line, vl_param_name(e.param), e.value);
        } else if (e.kind == VL_RECORD_RESET) {
            vl_status st;
            r->w = vl_world_init(r->mem, vl_world_size(&r->scene), &r->scene, &st);
            if (!r->w) return hl_fail(HL_EXIT_INPUT, "--replay: reset failed: %s", st.message);
        } else if (e.kind == VL_RECORD_CLEAR) {
            vl_obs_reset(r->w);
        } else {
            uint64_t h = vl_world_hash(r->w);
            checked++;
            if (h != e.hash) {
                hl_fail(HL_EXIT_NUMERIC, "replay diverged at step %" PRIu64 " (%s:%d): recorded hash %016"
                     PRIx64 ", replayed %016" PRIx64, e.step, r->a.replay, rd.line, e.hash, h);
                return HL_EXIT_NUMERIC;
            }
            if (e.kind == VL_RECORD_END) break;
        }
    }
    double el = hl_now_s() - t0;
    printf("Loop time of %.6g on %d threads for %" PRIu64 " steps with %zu atoms\n", el,
           r->scene.threads, stepped, vl_world_particles(r->w).n);
    printf("replay matched %" PRIu64 " hashes up to step %" PRIu64 "\n", checked, vl_world_steps(r->w));
    printf("final_hash %016" PRIx64 "\n", vl_world_hash(r->w));
    return 0;
}

