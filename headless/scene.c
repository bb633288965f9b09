/* scene.c -- vlayer-headless's scene: the set-up both fronts share, the run
 * length, and how a checkpoint's scene differs from this one. */
#define _GNU_SOURCE
#include "headless.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The scene of the command line: the shared set-up (front/), then the
 * message on stderr. 0 or HL_EXIT_INPUT. */
int hl_scene_build(const hl_args *a, vl_scene *s, int threads, char *path, size_t path_len,
                   char **text)
{
    char msg[HL_MSG_LEN];
    vl_setup u = { .sets = a->sets, .n_sets = a->n_sets, .have_seed = a->have_seed,
                   .seed = a->seed, .threads = threads };
    if (vl_front_scene(s, a->preset, &u, path, path_len, text, msg, sizeof msg) != VL_OK)
        return hl_fail(HL_EXIT_INPUT, "%s", msg);
    return 0;
}

/* Steps of the run: the command line's length, else the scene's. */
int hl_run_steps(const hl_args *a, const vl_scene *s, uint64_t *steps)
{
    double dt = vl_scene_dt(s);
    double n;
    if (a->steps) n = (double)a->steps;
    else if (a->duration_s > 0.0) n = round(a->duration_s / dt);
    else if (a->cycles > 0.0 || s->duration_s <= 0.0) {
        double cyc = a->cycles > 0.0 ? a->cycles : s->cycles;
        if (s->frequency_Hz <= 0.0)
            return hl_fail(HL_EXIT_INPUT, "a run length in cycles needs drive.frequency > 0: give --steps or --duration");
        n = round(cyc / (s->frequency_Hz * dt));
    } else n = round(s->duration_s / dt);
    if (!(n >= 1.0) || n > 1e18) return hl_fail(HL_EXIT_INPUT, "run length of %g steps: allowed [1, 1e18]", n);
    *steps = (uint64_t)n;
    return 0;
}

/* First differing "key = value" between two scene texts, threads ignored. */
void hl_scene_diff(const char *a, size_t alen, const char *b, char *out, size_t out_len)
{
    char sa[64] = "", sb[64] = "";
    const char *pa = a, *pb = b, *ea = a + alen, *eb = b + strlen(b);
    snprintf(out, out_len, "(no field differs in the text: another build?)");
    while (pa < ea && pb < eb) {
        const char *na = memchr(pa, '\n', (size_t)(ea - pa)), *nb = strchr(pb, '\n');
        size_t la = na ? (size_t)(na - pa) : (size_t)(ea - pa);
        size_t lb = nb ? (size_t)(nb - pb) : strlen(pb);
        if (la && pa[0] == '[') snprintf(sa, sizeof sa, "%.*s", (int)(la > 2 ? la - 2 : 0), pa + 1);
        if (lb && pb[0] == '[') snprintf(sb, sizeof sb, "%.*s", (int)(lb > 2 ? lb - 2 : 0), pb + 1);
        int threads = !strcmp(sa, "run") && la > 7 && !strncmp(pa, "threads", 7);
        if (!threads && (la != lb || memcmp(pa, pb, la) || strcmp(sa, sb))) {
            snprintf(out, out_len, "[%s] %.*s in the checkpoint, [%s] %.*s here", sa, (int)la, pa,
                     sb, (int)lb, pb);
            return;
        }
        pa += la + 1;
        pb += lb + 1;
    }
}

