/* replay.c -- replays a recording of a scene of scenes.h and checks every
 * hash in it. Builds with libc alone: the core without preset.c (libinih)
 * and fit.c (GSL), the scene built in C and checked against the header's
 * scene hash. Usage: vlayer-replay SCENE FILE; prints one line, exit 0
 * when every hash matched, 3 at the first that differs, 2 on bad input.
 * vlayer-replay --run SCENE prints the events of a recording of the scene
 * without the header (what vlayer-record writes after it), from this build. */
#include "scenes.h"

#include <inttypes.h>
#include <stdio.h>
#include <stdlib.h>

#ifndef VL_REPLAY_BUILD
#define VL_REPLAY_BUILD "unnamed build"
#endif

static char *read_all(const char *path)
{
    FILE *f = fopen(path, "rb");
    if (!f) return NULL;
    size_t cap = 1 << 16, len = 0;
    char *t = malloc(cap);
    for (size_t got; t && (got = fread(t + len, 1, cap - len - 1, f)) > 0;) {
        len += got;
        if (len + 1 == cap) t = realloc(t, cap *= 2);
    }
    fclose(f);
    if (t) t[len] = '\0';
    return t;
}

static void print_event(const vl_record_event *e)
{
    char line[256];
    vl_record_write_event(e, line, sizeof line);
    fputs(line, stdout);
}

static vl_world *world_of(const vl_scene *s, void **mem, size_t *bytes)
{
    *bytes = vl_world_size(s);
    *mem = aligned_alloc(VL_WORLD_ALIGN, (*bytes + VL_WORLD_ALIGN - 1) / VL_WORLD_ALIGN * VL_WORLD_ALIGN);
    vl_status st;
    vl_world *w = *mem ? vl_world_init(*mem, *bytes, s, &st) : NULL;
    if (!w) fprintf(stderr, "vlayer-replay: %s\n", *mem ? st.message : "out of memory");
    return w;
}

int main(int argc, char **argv)
{
    const int run = argc == 3 && !strcmp(argv[1], "--run");
    const replay_scene *r = argc == 3 ? replay_find(argv[run ? 2 : 1]) : NULL;
    if (!r) {
        fprintf(stderr, "usage: vlayer-replay SCENE FILE | --run SCENE (SCENE: layer, dense or "
                        "short)\n");
        return 2;
    }
    if (run) {
        vl_scene s = replay_scene_of(r);
        void *mem;
        size_t bytes;
        vl_world *w = world_of(&s, &mem, &bytes);
        if (!w) return 2;
        vl_code c = replay_run(r, w, print_event);
        if (c != VL_OK) fprintf(stderr, "vlayer-replay: %s\n", vl_world_status(w)->message);
        free(mem);
        return c == VL_OK ? 0 : 3;
    }
    char *text = read_all(argv[2]);
    if (!text) {
        fprintf(stderr, "vlayer-replay: cannot read %s\n", argv[2]);
        return 2;
    }
    vl_scene s = replay_scene_of(r);
    char msg[VL_MSG_LEN];
    vl_record_reader rd;
    if (vl_record_open_scene(&rd, text, argv[2], &s, msg, sizeof msg) != VL_OK) {
        fprintf(stderr, "vlayer-replay: %s\n", msg);
        return 2;
    }
    void *mem;
    size_t bytes;
    vl_world *w = world_of(&s, &mem, &bytes);
    if (!w) return 2;
    vl_status st;
    uint64_t checked = 0;
    for (;;) {
        vl_record_event e;
        if (vl_record_next(&rd, &e, msg, sizeof msg) != VL_OK) {
            fprintf(stderr, "vlayer-replay: %s\n", msg);
            return 2;
        }
        if (e.step < vl_world_steps(w)) {
            fprintf(stderr, "vlayer-replay: %s:%d: event at step %" PRIu64 " behind the world\n",
                    argv[2], rd.line, e.step);
            return 2;
        }
        if (e.step > vl_world_steps(w) && vl_world_step(w, e.step - vl_world_steps(w)) != VL_OK) {
            fprintf(stderr, "vlayer-replay: %s\n", vl_world_status(w)->message);
            return 3;
        }
        if (e.kind == VL_RECORD_PARAM) {
            if (vl_world_set_param(w, e.param, e.value) != VL_OK) return 2;
        } else if (e.kind == VL_RECORD_RESET) {
            w = vl_world_init(mem, bytes, &s, &st);
            if (!w) return 2;
        } else if (e.kind == VL_RECORD_CLEAR) {
            vl_obs_reset(w);
        } else {
            const uint64_t h = vl_world_hash(w);
            if (h != e.hash) {
                printf("%-40s %-6s DIFFERS at step %" PRIu64 ": recorded %016" PRIx64
                       ", replayed %016" PRIx64 " (%" PRIu64 " equal before)\n",
                       VL_REPLAY_BUILD, r->name, e.step, e.hash, h, checked);
                return 3;
            }
            checked++;
            if (e.kind == VL_RECORD_END) break;
        }
    }
    printf("%-40s %-6s %3" PRIu64 " hashes equal, final %016" PRIx64 " at step %" PRIu64 "\n",
           VL_REPLAY_BUILD, r->name, checked, vl_world_hash(w), vl_world_steps(w));
    free(mem);
    free(text);
    return 0;
}
