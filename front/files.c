/* files.c -- the fronts' file reads: a whole file, a preset found by name,
 * and the scene built from it. Where a preset is looked for is the core's
 * vl_preset_candidate; this file only tries the candidates. */
#include "front.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

/* The installed data directory, $(PREFIX)/share/vlayer, compiled in by the
 * Makefile so an installed binary finds its presets from any directory. */
#ifndef VL_DATADIR
#define VL_DATADIR "/usr/local/share/vlayer"
#endif
#define DATA_ENV "VLAYER_DATA" /* a data directory holding presets/, looked in before VL_DATADIR */

static void say(char *msg, size_t len, const char *fmt, const char *a, const char *b)
{
    if (msg && len) snprintf(msg, len, fmt, a, b);
}

char *vl_front_read_file(const char *path, size_t max_bytes, int text, size_t *len, char *msg,
                         size_t msg_len)
{
    FILE *f = fopen(path, "rb");
    if (!f) {
        say(msg, msg_len, "cannot read %s: %s", path, strerror(errno));
        return NULL;
    }
    size_t cap = 4096, n = 0;
    char *buf = malloc(cap + 1);
    for (;;) {
        if (!buf) break;
        if (n == cap) {
            if (cap >= max_bytes + 1) break;
            cap *= 2;
            char *nb = realloc(buf, cap + 1);
            if (!nb) { free(buf); buf = NULL; break; }
            buf = nb;
        }
        size_t got = fread(buf + n, 1, cap - n, f);
        n += got;
        if (got == 0) break;
    }
    int err = ferror(f);
    fclose(f);
    if (!buf) {
        say(msg, msg_len, "cannot read %s: %s", path, "out of memory");
        return NULL;
    }
    if (err) {
        say(msg, msg_len, "cannot read %s: %s", path, "read error (is it a directory?)");
        free(buf);
        return NULL;
    }
    if (n > max_bytes) {
        say(msg, msg_len, "cannot read %s: %s", path, "file too large");
        free(buf);
        return NULL;
    }
    buf[n] = '\0';
    if (text && memchr(buf, '\0', n)) {
        say(msg, msg_len, "cannot read %s: %s", path, "it holds a NUL byte (not a text file)");
        free(buf);
        return NULL;
    }
    *len = n;
    return buf;
}

const char *vl_front_datadir(void) { return VL_DATADIR; }

char *vl_front_read_preset(const char *name, char *path, size_t path_len, char *msg,
                           size_t msg_len)
{
    const char *data = getenv(DATA_ENV);
    char tried[VL_MSG_LEN * 4] = "";
    size_t used = 0;
    char cand[VL_FRONT_PATH_LEN];
    int r;
    for (int i = 0; (r = vl_preset_candidate(name, data, VL_DATADIR, i, cand, sizeof cand)); i++) {
        if (r < 0) continue; /* longer than any path we can open */
        struct stat st;
        if (stat(cand, &st) == 0 && !S_ISDIR(st.st_mode)) {
            snprintf(path, path_len, "%s", cand);
            size_t len;
            return vl_front_read_file(path, VL_FRONT_PRESET_MAX_BYTES, 1, &len, msg, msg_len);
        }
        int n = snprintf(tried + used, sizeof tried - used, "%s%s", used ? ", " : "", cand);
        if (n > 0) used = used + (size_t)n < sizeof tried ? used + (size_t)n : sizeof tried - 1;
    }
    snprintf(path, path_len, "%s", name);
    if (strchr(name, '/')) { /* a path: say why it cannot be read */
        size_t len;
        return vl_front_read_file(path, VL_FRONT_PRESET_MAX_BYTES, 1, &len, msg, msg_len);
    }
    if (msg && msg_len)
        snprintf(msg, msg_len, "no preset '%s': looked for %s (%s sets a data directory with "
                 "presets/)", name, tried, DATA_ENV);
    return NULL;
}

vl_code vl_front_scene(vl_scene *s, const char *name, vl_setup *u, char *path, size_t path_len,
                       char **text, char *msg, size_t msg_len)
{
    char *t = vl_front_read_preset(name, path, path_len, msg, msg_len);
    if (!t) return VL_ERR_INPUT;
    u->text = t;
    u->name = path;
    vl_code c = vl_scene_assemble(s, u, msg, msg_len);
    u->text = NULL; /* freed below or handed over */
    if (text) *text = t;
    else free(t);
    return c;
}
