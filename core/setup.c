/* setup.c -- a scene from what a front was given, and where a preset named
 * on a command line is looked for. Both fronts use these two, so `vlayer`
 * and `vlayer-headless` take the same presets, the same overrides in the same
 * order and give the same messages. Pure: the fronts read the files
 * (front/preset.c), this module only decides and parses text. */
#include "vlayer.h"
#include "internal.h"

#include <stdio.h>
#include <string.h>

#define SECTION_MAX 64 /* longer than any section name of the key table */

/* Line of "[section] key" in INI text, 0 if absent: lets a whole-scene error
 * name the line of the key it is about. */
static int key_line(const char *text, const char *section, const char *key)
{
    char cur[SECTION_MAX] = "";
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

/* A vl_scene_check message, prefixed with where the value came from: the
 * last --set of that key, else the preset's line, else the preset's name. */
static void check_error(const vl_setup *u, const char *why, char *msg, size_t msg_len)
{
    char section[32], key[64];
    const char *name = u->name ? u->name : "scene";
    if (sscanf(why, "%31[a-z].%63[a-z_] =", section, key) == 2) {
        char full[100];
        snprintf(full, sizeof full, "%s.%s", section, key);
        size_t fl = strlen(full);
        for (int i = u->n_sets - 1; i >= 0; i--) {
            const char *v = u->sets[i];
            if (!strncmp(v, full, fl) && (v[fl] == '=' || v[fl] == ' ')) {
                vl__set_msg(msg, msg_len, "--set %s: %s", v, why);
                return;
            }
        }
        int line = u->text ? key_line(u->text, section, key) : 0;
        if (line) {
            vl__set_msg(msg, msg_len, "%s:%d: %s", name, line, why);
            return;
        }
    }
    vl__set_msg(msg, msg_len, "%s: %s", name, why);
}

vl_code vl_scene_assemble(vl_scene *s, const vl_setup *u, char *msg, size_t msg_len)
{
    if (msg && msg_len) msg[0] = '\0';
    vl_scene work = u->text ? vl_scene_default() : *s; /* *s changes only on success */
    if (u->text && vl_preset_apply(&work, u->text, u->name, msg, msg_len) != VL_OK)
        return VL_ERR_INPUT;
    for (int i = 0; i < u->n_sets; i++)
        if (vl_preset_set(&work, u->sets[i], msg, msg_len) != VL_OK) return VL_ERR_INPUT;
    if (u->have_seed) work.seed = u->seed;
    if (u->threads > 0) work.threads = u->threads;
    char why[VL_MSG_LEN];
    if (vl_scene_check(&work, why, sizeof why) != VL_OK) {
        check_error(u, why, msg, msg_len);
        return VL_ERR_INPUT;
    }
    *s = work;
    return VL_OK;
}

int vl_preset_candidate(const char *name, const char *data_dir, const char *installed_dir,
                        int i, char *buf, size_t len)
{
    if (!name || !*name || i < 0) return 0;
    /* as given first: a path, or a file in the working directory */
    if (i == 0) return snprintf(buf, len, "%s", name) < (int)len ? 1 : -1;
    /* a name with a directory in it is a path and nothing else */
    if (strchr(name, '/')) return 0;
    size_t nl = strlen(name);
    int has_ini = nl > 4 && !strcmp(name + nl - 4, ".ini");
    const char *dirs[3] = { "", data_dir && *data_dir ? data_dir : NULL,
                            installed_dir && *installed_dir ? installed_dir : NULL };
    int k = 1;
    for (int d = 0; d < 3; d++) {
        if (!dirs[d]) continue; /* "": ./presets, written presets/ */
        for (int ext = has_ini; ext < 2; ext++) { /* NAME.ini, then NAME as given */
            if (k++ != i) continue;
            int n = snprintf(buf, len, "%s%spresets/%s%s", dirs[d], *dirs[d] ? "/" : "", name,
                             ext ? "" : ".ini");
            return n >= 0 && (size_t)n < len ? 1 : -1;
        }
    }
    return 0;
}
