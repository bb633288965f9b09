/* record.c -- the recording format of vlayer.h ("Recording"): writing and
 * reading text. No I/O: the fronts read and write the files. */
#include "vlayer.h"
#include "internal.h"

#include <ctype.h>
#include <errno.h>
#include <inttypes.h>
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* preset.c: vl_preset_apply on len bytes of text whose first line is first_line. */
vl_code vl__preset_apply_n(vl_scene *s, const char *text, size_t len, int first_line,
                           const char *name, char *msg, size_t msg_len);

#define RECORD_MAGIC "vlayer-recording"
#define RECORD_LINE_MAX 256 /* longest event or header line [characters] */
#define SCENE_TEXT_MAX 16384 /* bytes of INI text a header may carry */


static size_t bounded(int n) { return n < 0 ? 0 : (size_t)n; }

size_t vl_record_write_header(const vl_scene *s, uint64_t hash_every, char *buf, size_t len)
{
    char scene[SCENE_TEXT_MAX];
    size_t sl = vl_preset_write(s, scene, sizeof scene);
    if (sl >= sizeof scene) sl = sizeof scene - 1;
    size_t lines = 0;
    for (size_t i = 0; i < sl; i++) lines += scene[i] == '\n';
    return bounded(snprintf(buf, len,
                            "%s %u\nversion %s\nlayout %u\nseed %" PRIu64 "\nscene_hash %016" PRIx64
                            "\nhash_every %" PRIu64 "\nscene %zu\n%s",
                            RECORD_MAGIC, VL_RECORD_FORMAT, VL_VERSION, VL_LAYOUT_VERSION, s->seed,
                            vl_scene_hash(s), hash_every, lines, scene));
}

size_t vl_record_write_event(const vl_record_event *e, char *buf, size_t len)
{
    switch (e->kind) {
    case VL_RECORD_PARAM:
        return bounded(snprintf(buf, len, "step %" PRIu64 " param %s %.17g\n", e->step,
                                vl_param_name(e->param), e->value));
    case VL_RECORD_HASH:
        return bounded(snprintf(buf, len, "step %" PRIu64 " hash %016" PRIx64 "\n", e->step, e->hash));
    case VL_RECORD_RESET: return bounded(snprintf(buf, len, "step %" PRIu64 " reset\n", e->step));
    case VL_RECORD_CLEAR: return bounded(snprintf(buf, len, "step %" PRIu64 " clear\n", e->step));
    case VL_RECORD_END:
        return bounded(snprintf(buf, len, "end %" PRIu64 " hash %016" PRIx64 "\n", e->step, e->hash));
    }
    return 0;
}

/* Copies the next line (without '\n') into line; returns 0 at the end of
 * the text, -1 when the line is too long. */
static int next_line(vl_record_reader *r, char *line, size_t cap)
{
    const char *t = r->text + r->pos;
    if (!*t) return 0;
    size_t n = 0;
    while (t[n] && t[n] != '\n') n++;
    r->line++;
    r->pos += n + (t[n] == '\n');
    if (n >= cap) return -1;
    memcpy(line, t, n);
    line[n] = '\0';
    if (n && line[n - 1] == '\r') line[n - 1] = '\0';
    return 1;
}

/* Next line that is not blank or a comment. */
static int next_content(vl_record_reader *r, char *line, size_t cap)
{
    for (;;) {
        int got = next_line(r, line, cap);
        if (got <= 0) return got;
        const char *c = line;
        while (isspace((unsigned char)*c)) c++;
        if (*c && *c != '#') return 1;
    }
}

static int parse_u64(const char *s, int base, uint64_t *out)
{
    if (!*s || *s == '-' || *s == '+' || isspace((unsigned char)*s)) return 0;
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, base);
    if (*end || errno == ERANGE) return 0;
    *out = v;
    return 1;
}

/* Reads "key value" where value is the rest of the line. */
static vl_code header_field(vl_record_reader *r, const char *key, char *value, size_t cap,
                            char *msg, size_t msg_len)
{
    char line[RECORD_LINE_MAX];
    int got = next_content(r, line, sizeof line);
    if (got == 0) {
        vl__set_msg(msg, msg_len, "%s:%d: the header ends before '%s'", r->name, r->line, key);
        return VL_ERR_INPUT;
    }
    size_t kl = strlen(key);
    if (got < 0 || strncmp(line, key, kl) || line[kl] != ' ') {
        vl__set_msg(msg, msg_len, "%s:%d: expected '%s VALUE'", r->name, r->line, key);
        return VL_ERR_INPUT;
    }
    snprintf(value, cap, "%s", line + kl + 1);
    return VL_OK;
}

/* The header up to and over the scene's INI text, which starts at byte
 * *start on line *first. */
static vl_code read_header(vl_record_reader *r, const char *text, const char *name, uint64_t *seed_out,
                           uint64_t *scene_hash_out, size_t *start_out, int *first_out, char *msg,
                           size_t msg_len)
{
    memset(r, 0, sizeof *r);
    r->text = text ? text : "";
    r->name = name ? name : "recording";
    if (msg && msg_len) msg[0] = '\0';
    char v[RECORD_LINE_MAX];
    uint64_t format, layout, seed, scene_hash, lines;
    if (header_field(r, RECORD_MAGIC, v, sizeof v, msg, msg_len) != VL_OK) {
        vl__set_msg(msg, msg_len, "%s:%d: not a vlayer recording (expected '%s %u')", r->name,
                r->line, RECORD_MAGIC, VL_RECORD_FORMAT);
        return VL_ERR_INPUT;
    }
    if (!parse_u64(v, 10, &format) || format != VL_RECORD_FORMAT) {
        vl__set_msg(msg, msg_len, "%s:%d: recording format %s, this build reads format %u", r->name,
                r->line, v, VL_RECORD_FORMAT);
        return VL_ERR_SNAPSHOT;
    }
    if (header_field(r, "version", v, sizeof v, msg, msg_len) != VL_OK) return VL_ERR_INPUT;
    if (strcmp(v, VL_VERSION)) {
        vl__set_msg(msg, msg_len, "%s:%d: recorded by version %s, this is version %s: the bits "
                "would differ", r->name, r->line, v, VL_VERSION);
        return VL_ERR_SNAPSHOT;
    }
    if (header_field(r, "layout", v, sizeof v, msg, msg_len) != VL_OK) return VL_ERR_INPUT;
    if (!parse_u64(v, 10, &layout) || layout != VL_LAYOUT_VERSION) {
        vl__set_msg(msg, msg_len, "%s:%d: recorded with layout %s, this build has layout %u",
                r->name, r->line, v, VL_LAYOUT_VERSION);
        return VL_ERR_SNAPSHOT;
    }
    if (header_field(r, "seed", v, sizeof v, msg, msg_len) != VL_OK) return VL_ERR_INPUT;
    if (!parse_u64(v, 10, &seed)) {
        vl__set_msg(msg, msg_len, "%s:%d: seed '%s' is not an unsigned integer", r->name, r->line, v);
        return VL_ERR_INPUT;
    }
    if (header_field(r, "scene_hash", v, sizeof v, msg, msg_len) != VL_OK) return VL_ERR_INPUT;
    if (strlen(v) != 16 || !parse_u64(v, 16, &scene_hash)) {
        vl__set_msg(msg, msg_len, "%s:%d: scene_hash '%s' is not 16 hex digits", r->name, r->line, v);
        return VL_ERR_INPUT;
    }
    if (header_field(r, "hash_every", v, sizeof v, msg, msg_len) != VL_OK) return VL_ERR_INPUT;
    if (!parse_u64(v, 10, &r->hash_every)) {
        vl__set_msg(msg, msg_len, "%s:%d: hash_every '%s' is not an unsigned integer", r->name,
                r->line, v);
        return VL_ERR_INPUT;
    }
    if (header_field(r, "scene", v, sizeof v, msg, msg_len) != VL_OK) return VL_ERR_INPUT;
    if (!parse_u64(v, 10, &lines) || lines > SCENE_TEXT_MAX) {
        vl__set_msg(msg, msg_len, "%s:%d: scene '%s' is not a line count", r->name, r->line, v);
        return VL_ERR_INPUT;
    }
    /* the INI text: exactly `lines` lines */
    size_t start = r->pos;
    int first = r->line + 1;
    for (uint64_t i = 0; i < lines; i++) {
        const char *t = r->text + r->pos;
        if (!*t) {
            vl__set_msg(msg, msg_len, "%s:%d: the scene text ends after %" PRIu64 " of %" PRIu64
                    " lines", r->name, r->line, i, lines);
            return VL_ERR_INPUT;
        }
        size_t n = strcspn(t, "\n");
        r->pos += n + (t[n] == '\n');
        r->line++;
    }
    *seed_out = seed;
    *scene_hash_out = scene_hash;
    *start_out = start;
    *first_out = first;
    return VL_OK;
}

vl_code vl_record_open(vl_record_reader *r, const char *text, const char *name, vl_scene *scene,
                       char *msg, size_t msg_len)
{
    uint64_t seed, scene_hash;
    size_t start;
    int first;
    vl_code hc = read_header(r, text, name, &seed, &scene_hash, &start, &first, msg, msg_len);
    if (hc != VL_OK) return hc;
    vl_scene s = vl_scene_default();
    vl_code c = vl__preset_apply_n(&s, r->text + start, r->pos - start, first, r->name, msg,
                                   msg_len);
    if (c != VL_OK) return c;
    if (s.seed != seed) {
        vl__set_msg(msg, msg_len, "%s: the header's seed %" PRIu64 " differs from the scene's "
                "run.seed %" PRIu64, r->name, seed, s.seed);
        return VL_ERR_INPUT;
    }
    char why[VL_MSG_LEN];
    if (vl_scene_check(&s, why, sizeof why) != VL_OK) {
        vl__set_msg(msg, msg_len, "%s: the recorded scene is invalid: %s", r->name, why);
        return VL_ERR_INPUT;
    }
    if (vl_scene_hash(&s) != scene_hash) {
        vl__set_msg(msg, msg_len, "%s: the scene text hashes to %016" PRIx64 ", the header says %016"
                PRIx64 " (edited or of another version)", r->name, vl_scene_hash(&s), scene_hash);
        return VL_ERR_INPUT;
    }
    if (scene) *scene = s;
    return VL_OK;
}

vl_code vl_record_open_scene(vl_record_reader *r, const char *text, const char *name,
                             const vl_scene *scene, char *msg, size_t msg_len)
{
    uint64_t seed, scene_hash;
    size_t start;
    int first;
    vl_code hc = read_header(r, text, name, &seed, &scene_hash, &start, &first, msg, msg_len);
    if (hc != VL_OK) return hc;
    char why[VL_MSG_LEN];
    if (vl_scene_check(scene, why, sizeof why) != VL_OK) {
        vl__set_msg(msg, msg_len, "%s: the given scene is invalid: %s", r->name, why);
        return VL_ERR_INPUT;
    }
    if (scene->seed != seed || vl_scene_hash(scene) != scene_hash) {
        vl__set_msg(msg, msg_len, "%s: recorded scene hash %016" PRIx64 " seed %" PRIu64 ", the given "
                "scene hashes to %016" PRIx64 " seed %" PRIu64, r->name, scene_hash, seed,
                vl_scene_hash(scene), scene->seed);
        return VL_ERR_INPUT;
    }
    return VL_OK;
}

vl_code vl_record_next(vl_record_reader *r, vl_record_event *e, char *msg, size_t msg_len)
{
    if (msg && msg_len) msg[0] = '\0';
    memset(e, 0, sizeof *e);
    char line[RECORD_LINE_MAX];
    if (r->ended) {
        vl__set_msg(msg, msg_len, "%s:%d: read past the end line", r->name, r->line);
        return VL_ERR_INPUT;
    }
    int got = next_content(r, line, sizeof line);
    if (got == 0) {
        vl__set_msg(msg, msg_len, "%s:%d: the recording ends without an 'end STEP hash HEX' line "
                "(truncated?)", r->name, r->line);
        return VL_ERR_INPUT;
    }
    if (got < 0) {
        vl__set_msg(msg, msg_len, "%s:%d: line longer than %d characters", r->name, r->line,
                RECORD_LINE_MAX - 1);
        return VL_ERR_INPUT;
    }
    /* split: word step what [a [b]] */
    char *tok[6];
    int nt = 0;
    char *save = NULL;
    for (char *t = strtok_r(line, " \t", &save); t && nt < 6; t = strtok_r(NULL, " \t", &save))
        tok[nt++] = t;
    uint64_t step;
    if (nt < 3 || (strcmp(tok[0], "step") && strcmp(tok[0], "end")) ||
        !parse_u64(tok[1], 10, &step)) {
        vl__set_msg(msg, msg_len, "%s:%d: expected 'step N param NAME VALUE', 'step N hash HEX', "
                "'step N reset', 'step N clear' or 'end N hash HEX'", r->name, r->line);
        return VL_ERR_INPUT;
    }
    e->step = step;
    int is_end = !strcmp(tok[0], "end");
    if (!strcmp(tok[2], "hash") && nt == 4) {
        if (strlen(tok[3]) != 16 || !parse_u64(tok[3], 16, &e->hash)) {
            vl__set_msg(msg, msg_len, "%s:%d: hash '%s' is not 16 hex digits", r->name, r->line,
                    tok[3]);
            return VL_ERR_INPUT;
        }
        e->kind = is_end ? VL_RECORD_END : VL_RECORD_HASH;
    } else if (!is_end && !strcmp(tok[2], "param") && nt == 5) {
        int p;
        for (p = 0; p < VL_PARAM_COUNT; p++)
            if (!strcmp(tok[3], vl_param_name((vl_param)p))) break;
        if (p == VL_PARAM_COUNT) {
            vl__set_msg(msg, msg_len, "%s:%d: unknown parameter '%s' (allowed: gamma frequency "
                    "friction friction_wall drag_force)", r->name, r->line, tok[3]);
            return VL_ERR_INPUT;
        }
        char *end;
        errno = 0;
        double v = strtod(tok[4], &end);
        if (end == tok[4] || *end || !isfinite(v)) {
            vl__set_msg(msg, msg_len, "%s:%d: parameter value '%s' is not a finite number", r->name,
                    r->line, tok[4]);
            return VL_ERR_INPUT;
        }
        e->kind = VL_RECORD_PARAM;
        e->param = (vl_param)p;
        e->value = v;
    } else if (!is_end && !strcmp(tok[2], "reset") && nt == 3) {
        e->kind = VL_RECORD_RESET;
    } else if (!is_end && !strcmp(tok[2], "clear") && nt == 3) {
        e->kind = VL_RECORD_CLEAR;
    } else {
        vl__set_msg(msg, msg_len, "%s:%d: unknown event '%s' or wrong number of fields", r->name,
                r->line, tok[2]);
        return VL_ERR_INPUT;
    }
    if (step < r->last_step) {
        vl__set_msg(msg, msg_len, "%s:%d: step %" PRIu64 " comes after step %" PRIu64
                " (steps never decrease except after a reset)", r->name, r->line, step,
                r->last_step);
        return VL_ERR_INPUT;
    }
    r->last_step = e->kind == VL_RECORD_RESET ? 0 : step;
    if (e->kind == VL_RECORD_END) r->ended = 1;
    return VL_OK;
}
