/* main.c -- vlayer-headless: runs a scene in batch and writes its outputs.
 * The command line is cli.c, the scene scene.c, the run run.c, --replay
 * replay.c, --sweep sweep.c. See README.md "Headless runs". */
#include "headless.h"
#include "sweep.h"

#include <stdlib.h>

int main(int argc, char **argv)
{
    static hl_run r; /* large: keep it off the stack */
    int rc = hl_parse_args(argc, argv, &r.a);
    if (rc) return rc;
    rc = r.a.sweep ? hl_sweep_main(&r) : r.a.replay ? hl_replay_main(&r) : hl_run_main(&r);
    if (r.w) vl_world_destroy(r.w);
    free(r.mem);
    free(r.snap);
    free(r.preset_text);
    hl_text_free(&r.thermo);
    hl_text_free(&r.record);
    return rc;
}
