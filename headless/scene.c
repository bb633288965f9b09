/* scene.c -- vlayer-headless's scene from its preset, and the messages that
 * point at the line a bad value came from. */
#define _GNU_SOURCE
#include "headless.h"

#include <math.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>

/* The preset path: as given, or presets/NAME.ini for a bare name. */
char *hl_read_preset(const char *name, char *path, size_t path_len, size_t *len, char *msg)
{
    snprintf(path, path_len, "%s", name);
    struct stat st;
    if (stat(path, &st) != 0 && !strchr(name, '/')) {
        char alt[4096];
        snprintf(alt, sizeof alt, "presets/%s%s", name, strstr(name, ".ini") ? "" : ".ini");
        if (stat(alt, &st) == 0) snprintf(path, path_len, "%s", alt);
    }
    return hl_read_file(path, HL_PRESET_MAX_BYTES, 1, len, msg, HL_MSG_LEN);
}

/* Line of "[section] key" in INI text, 0 if absent: lets a whole-scene error
 * name the line of the key it is about. */
static int key_line(const char *text, const char *section, const char *key)
{
    char cur[64] = "";
    int line = 0;
    for (const char *p = text; *p;) {
        line++;
        const char *e = strchr(p, '\n');
        size_t n = e ? (size_t)(e - p) : strlen(p);
        const char *q = p;
        while (q < p + n && (*q == ' ' || *q == '\t')) q++;
        if (*q == '[') {
            const char *r = memchr(q, ']', (size_t)(p + n - q));
            if (r && (size_t)(r - q - 1) < sizeof cur) {
                memcpy(cur, q + 1, (size_t)(r - q - 1));
                cur[r - q - 1] = '\0';
            }
        } else if (!strcmp(cur, section)) {
            size_t kl = strlen(key);
            if ((size_t)(p + n - q) > kl && !strncmp(q, key, kl) &&
                (q[kl] == ' ' || q[kl] == '\t' || q[kl] == '='))
                return line;
        }
        p = e ? e + 1 : p + n;
    }
    return 0;
}

/* Prefixes a vl_scene_check message with file:line when it starts with a
 * "section.key" the preset gives. */
int hl_scene_error(const hl_args *a, const char *path, const char *text, const char *why)
{
    char section[32], key[64];
    if (text && sscanf(why, "%31[a-z].%63[a-z_] =", section, key) == 2) {
        /* the last --set of that key is where the value came from */
        char full[100];
        snprintf(full, sizeof full, "%s.%s", section, key);
        for (int i = a->n_sets - 1; i >= 0; i--) {
            const char *v = a->sets[i];
            size_t fl = strlen(full);
            if (!strncmp(v, full, fl) && (v[fl] == '=' || v[fl] == ' '))
                return hl_fail(HL_EXIT_INPUT, "--set %s: %s", v, why);
        }
        int line = key_line(text, section, key);
        if (line) return hl_fail(HL_EXIT_INPUT, "%s:%d: %s", path, line, why);
    }
    return hl_fail(HL_EXIT_INPUT, "%s: %s", path ? path : "scene", why);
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

