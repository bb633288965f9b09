/* record.c -- writes a recording (the TUI's format, core/record.c) of a
 * scene of scenes.h on stdout: the header with the scene's INI text, the
 * live changes at their steps and a hash every hash_every steps. Built
 * with the whole core (the INI writer); usage: vlayer-record SCENE. */
#include "scenes.h"

#include <stdio.h>
#include <stdlib.h>

static char line[1 << 16]; /* the header holds the INI text */

static void event(const vl_record_event *e)
{
    vl_record_write_event(e, line, sizeof line);
    fputs(line, stdout);
}

int main(int argc, char **argv)
{
    const replay_scene *r = argc == 2 ? replay_find(argv[1]) : NULL;
    if (!r) {
        fprintf(stderr, "usage: vlayer-record SCENE (layer, dense or short)\n");
        return 2;
    }
    vl_scene s = replay_scene_of(r);
    size_t bytes = vl_world_size(&s);
    void *mem = aligned_alloc(VL_WORLD_ALIGN, (bytes + VL_WORLD_ALIGN - 1) / VL_WORLD_ALIGN * VL_WORLD_ALIGN);
    vl_status st;
    vl_world *w = mem ? vl_world_init(mem, bytes, &s, &st) : NULL;
    if (!w) {
        fprintf(stderr, "vlayer-record: %s\n", mem ? st.message : "out of memory");
        return 3;
    }
    if (vl_record_write_header(&s, r->hash_every, line, sizeof line) >= sizeof line) return 3;
    fputs(line, stdout);
    if (replay_run(r, w, event) != VL_OK) {
        fprintf(stderr, "vlayer-record: %s\n", vl_world_status(w)->message);
        return 3;
    }
    free(mem);
    return 0;
}
