/* manifest.c -- reads back the scalars of a run's manifest.json (sweep.h:
 * hl_manifest_parse), for a sweep's summary and its task checks. */
#define _GNU_SOURCE
#include "sweep.h"
#include "output.h"

#include <gsl/gsl_statistics_double.h>
#include <ini.h>

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <libgen.h>
#include <limits.h>
#include <math.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>
#include <sys/stat.h>
#include <unistd.h>


/* ---------------------------------------------------------- manifests */

static const char *skip_ws(const char *p)
{
    while (*p == ' ' || *p == '\t' || *p == '\n' || *p == '\r') p++;
    return p;
}

/* A JSON string at p ('"'); copies up to len-1 bytes (escapes kept as the
 * escaped character); returns the byte after it, NULL if unterminated. */
static const char *json_string(const char *p, char *out, size_t len)
{
    size_t o = 0;
    for (p++; *p && *p != '"'; p++) {
        if (*p == '\\') {
            p++;
            if (!*p) return NULL;
        }
        if (out && o + 1 < len) out[o++] = *p;
    }
    if (out && len) out[o] = '\0';
    return *p == '"' ? p + 1 : NULL;
}

/* Skips a nested object or array at p. */
static const char *json_skip_nested(const char *p)
{
    int depth = 0;
    while (*p) {
        if (*p == '"') {
            p = json_string(p, NULL, 0);
            if (!p) return NULL;
            continue;
        }
        if (*p == '{' || *p == '[') depth++;
        else if (*p == '}' || *p == ']') {
            if (--depth == 0) return p + 1;
        }
        p++;
    }
    return NULL;
}

int hl_manifest_parse(const char *text, hl_manifest *m, char *msg, size_t msg_len)
{
    memset(m, 0, sizeof *m);
    const char *p = skip_ws(text);
    if (*p != '{') {
        hl_sweep_say(msg, msg_len, "not a JSON object");
        return -1;
    }
    p = skip_ws(p + 1);
    while (*p != '}') {
        char key[64];
        if (*p != '"' || !(p = json_string(p, key, sizeof key))) goto bad;
        p = skip_ws(p);
        if (*p != ':') goto bad;
        p = skip_ws(p + 1);
        double x;
        int number = 0;
        if (*p == '"') {
            char val[64];
            if (!(p = json_string(p, val, sizeof val))) goto bad;
            if (!strcmp(key, "status")) snprintf(m->status, sizeof m->status, "%s", val);
            if (!strcmp(key, "final_hash")) snprintf(m->final_hash, sizeof m->final_hash, "%.23s", val);
            if (!strcmp(key, "scene_hash")) snprintf(m->scene_hash, sizeof m->scene_hash, "%.23s", val);
        } else if (*p == '{' || *p == '[') {
            if (!(p = json_skip_nested(p))) goto bad;
        } else if (!strncmp(p, "null", 4)) {
            x = NAN;
            number = 1;
            p += 4;
        } else if (!strncmp(p, "true", 4) || !strncmp(p, "false", 5)) {
            p += *p == 't' ? 4 : 5;
        } else {
            char *end;
            x = strtod(p, &end);
            if (end == p) goto bad;
            p = end;
            number = 1;
        }
        if (number && m->n < HL_MANIFEST_MAX_SCALARS) {
            snprintf(m->names[m->n], sizeof m->names[0], "%s", key);
            m->values[m->n++] = x;
        }
        p = skip_ws(p);
        if (*p == ',') p = skip_ws(p + 1);
        else if (*p != '}') goto bad;
    }
    if (!m->status[0]) {
        hl_sweep_say(msg, msg_len, "no \"status\"");
        return -1;
    }
    return 0;
bad:
    hl_sweep_say(msg, msg_len, "not the JSON of a manifest near byte %td", p ? p - text : (ptrdiff_t)-1);
    return -1;
}

/* Manifest scalars left out of the summary: they say how and where a task
 * ran (a resumed or requeued task has others), not what it computed, so a
 * summary is the same wherever the sweep ran. seed is the ensemble index. */
static const char *const not_summarised[] = { "layout", "seed", "resumed_from", "wall_s", "loop_s",
                                              "steps_this_process", "rebuilds_this_process",
                                              "particle_steps_per_s", "threads", NULL };

int hl_manifest_summarised(const char *name)
{
    for (int i = 0; not_summarised[i]; i++)
        if (!strcmp(name, not_summarised[i])) return 0;
    return 1;
}
