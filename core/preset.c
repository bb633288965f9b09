/* preset.c -- INI presets <-> vl_scene: the one reader both fronts share.
 *
 * The fronts read the file; this module only parses text (libinih), so the
 * core stays free of I/O. libinih is driven through ini_parse_stream with a
 * reader over the caller's string rather than ini_parse_string: the reader
 * counts lines, so every handler error names its own line (Debian builds
 * libinih without INI_HANDLER_LINENO), and it catches lines longer than
 * INI_MAX_LINE, which libinih would otherwise split into two "lines".
 *
 * Rules: unknown sections and keys are errors; a key given twice in one text
 * is an error; so are both members of an either/or pair (count |
 * volume_fraction, contact_time | stiffness, dt | steps_per_contact,
 * duration | cycles) in one text. Across texts (a preset, then --set) the
 * later assignment wins and switches the pair to its member. */
#include "keys.h"

#include <ini.h>

#include <ctype.h>
#include <errno.h>
#include <math.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <strings.h>

/* Accepted suffixes: the value is multiplied by `factor` to give SI. */
typedef struct unit_suffix {
    const char *text;
    key_unit unit;
    double factor;
} unit_suffix;

static const unit_suffix suffixes[] = {
    { "m", KU_LENGTH, 1.0 }, { "cm", KU_LENGTH, 1e-2 }, { "mm", KU_LENGTH, 1e-3 },
    { "um", KU_LENGTH, 1e-6 }, { "s", KU_TIME, 1.0 }, { "ms", KU_TIME, 1e-3 },
    { "us", KU_TIME, 1e-6 }, { "ns", KU_TIME, 1e-9 }, { "Hz", KU_FREQ, 1.0 },
    { "kHz", KU_FREQ, 1e3 }, { "kg/m3", KU_DENSITY, 1.0 }, { "kg/m^3", KU_DENSITY, 1.0 },
    { "g/cm3", KU_DENSITY, 1e3 }, { "g/cm^3", KU_DENSITY, 1e3 }, { "N/m", KU_STIFF, 1.0 },
    { "N", KU_FORCE, 1.0 }, { "mN", KU_FORCE, 1e-3 }, { "uN", KU_FORCE, 1e-6 },
    { "m/s2", KU_ACCEL, 1.0 }, { "m/s^2", KU_ACCEL, 1.0 }, { "m/s", KU_SPEED, 1.0 },
    { "mm/s", KU_SPEED, 1e-3 },
};

/* --------------------------------------------------------------- parsing */

typedef struct parse_ctx {
    vl_scene *scene;
    const char *name;   /* file name for messages */
    const char *text;
    size_t pos;
    size_t end;         /* the reader stops here (bytes of text) */
    int line;           /* line the reader last handed out (1-based) */
    int err_line;       /* first error line, 0 if none */
    char *msg;
    size_t msg_len;
    int given_line[VL_KEY_COUNT]; /* line of each key's assignment in this text, 0 if not given */
} parse_ctx;


static const key_def *find_key(const char *section, const char *name, int *section_known)
{
    *section_known = 0;
    for (size_t i = 0; i < VL_KEY_COUNT; i++) {
        if (strcasecmp(vl__keys[i].section, section) != 0) continue;
        *section_known = 1;
        if (strcasecmp(vl__keys[i].name, name) == 0) return &vl__keys[i];
    }
    return NULL;
}

/* Parses a real with an optional unit suffix of the key's dimension.
 * Returns NULL on success, or why it failed. */
static const char *parse_real(const key_def *k, const char *v, double *out)
{
    char *end;
    errno = 0;
    double x = strtod(v, &end);
    if (end == v) return "not a number";
    if (errno == ERANGE && !isfinite(x)) return "number too large";
    if (!isfinite(x)) return "not a finite number";
    while (isspace((unsigned char)*end)) end++;
    if (*end) {
        if (k->unit == KU_NONE) return "a dimensionless key takes no unit";
        for (size_t i = 0; i < sizeof suffixes / sizeof suffixes[0]; i++)
            if (strcmp(end, suffixes[i].text) == 0) {
                if (suffixes[i].unit != k->unit) return "unit of the wrong dimension";
                x *= suffixes[i].factor;
                *out = x;
                return NULL;
            }
        return "unknown unit or trailing text";
    }
    *out = x;
    return NULL;
}

/* Sets one key from its text value; on failure writes "why (allowed ...)". */
static int assign(vl_scene *s, const key_def *k, const char *value, char *why, size_t why_len)
{
    char range[160];
    vl__key_describe(k, range, sizeof range);
    unsigned char *field = (unsigned char *)s + k->offset;
    if (!*value) {
        vl__set_msg(why, why_len, "empty value (%s)", range);
        return 0;
    }
    switch (k->kind) {
    case KK_REAL: {
        double x;
        const char *err = parse_real(k, value, &x);
        if (err) {
            vl__set_msg(why, why_len, "%s (%s)", err, range);
            return 0;
        }
        if (!vl__key_in_range(k, x)) {
            vl__set_msg(why, why_len, "out of range (%s)", range);
            return 0;
        }
        memcpy(field, &x, sizeof x);
        break;
    }
    case KK_INT:
    case KK_I64: {
        char *end;
        errno = 0;
        long long x = strtoll(value, &end, 10);
        while (isspace((unsigned char)*end)) end++;
        if (end == value || *end || errno == ERANGE) {
            vl__set_msg(why, why_len, "not an integer (%s)", range);
            return 0;
        }
        if (!vl__key_in_range(k, (double)x)) {
            vl__set_msg(why, why_len, "out of range (%s)", range);
            return 0;
        }
        if (k->kind == KK_INT) {
            int y = (int)x;
            memcpy(field, &y, sizeof y);
        } else {
            int64_t y = x;
            memcpy(field, &y, sizeof y);
        }
        break;
    }
    case KK_U64: {
        char *end;
        errno = 0;
        if (value[0] == '-' || value[0] == '+') {
            vl__set_msg(why, why_len, "not an unsigned integer (%s)", range);
            return 0;
        }
        unsigned long long x = strtoull(value, &end, 10);
        while (isspace((unsigned char)*end)) end++;
        if (end == value || *end || errno == ERANGE) {
            vl__set_msg(why, why_len, "not an unsigned integer (%s)", range);
            return 0;
        }
        uint64_t y = x;
        memcpy(field, &y, sizeof y);
        break;
    }
    case KK_BOOL: {
        int y;
        if (!strcasecmp(value, "yes") || !strcasecmp(value, "true") || !strcasecmp(value, "on") ||
            !strcmp(value, "1"))
            y = 1;
        else if (!strcasecmp(value, "no") || !strcasecmp(value, "false") ||
                 !strcasecmp(value, "off") || !strcmp(value, "0"))
            y = 0;
        else {
            vl__set_msg(why, why_len, "not a yes/no value (%s)", range);
            return 0;
        }
        memcpy(field, &y, sizeof y);
        break;
    }
    case KK_ENUM: {
        int found = -1;
        for (int i = 0; k->enums[i]; i++)
            if (!strcasecmp(value, k->enums[i])) found = i;
        if (found < 0) {
            vl__set_msg(why, why_len, "unknown choice (%s)", range);
            return 0;
        }
        /* every enum field is a C enum of int size */
        int y = found;
        memcpy(field, &y, sizeof y);
        break;
    }
    }
    vl__key_select(s, k); /* the either/or pair switched to this member */
    return 1;
}

char *vl_preset_trim(char *v)
{
    while (isspace((unsigned char)*v)) v++;
    for (char *c = v; *c; c++)
        if (*c == '#' && (c == v || isspace((unsigned char)c[-1]))) {
            *c = '\0';
            break;
        }
    size_t n = strlen(v);
    while (n && isspace((unsigned char)v[n - 1])) v[--n] = '\0';
    return v;
}

/* Keys that were once read and are gone, with what replaced them: an old
 * preset that sets one is told so rather than "unknown key". */
static const struct { const char *section, *name, *why; } removed_keys[] = {
    { "measure", "block_samples", "errors now come from each quantity's own correlations "
      "(blocking at the plateau, docs/errors.md), with no block length to choose: remove the key" },
};

static const char *removed_why(const char *section, const char *name)
{
    for (size_t i = 0; i < sizeof removed_keys / sizeof removed_keys[0]; i++)
        if (strcmp(section, removed_keys[i].section) == 0 && strcmp(name, removed_keys[i].name) == 0)
            return removed_keys[i].why;
    return NULL;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    parse_ctx *c = user;
    if (c->err_line) return 0; /* only the first error is reported */
    char val[INI_MAX_LINE + 1];
    snprintf(val, sizeof val, "%s", value ? value : "");
    char *v = vl_preset_trim(val);
    int known_section;
    const key_def *k = find_key(section, name, &known_section);
    c->err_line = c->line; /* cleared again on success */
    if (!section[0]) {
        vl__set_msg(c->msg, c->msg_len, "%s:%d: %s = %s: key outside a section (sections: box drive "
                "large small contact run numerics measure)", c->name, c->line, name, v);
        return 0;
    }
    if (!known_section) {
        vl__set_msg(c->msg, c->msg_len, "%s:%d: [%s]: unknown section (allowed: box drive large "
                "small contact run numerics measure)", c->name, c->line, section);
        return 0;
    }
    if (!k && removed_why(section, name)) {
        vl__set_msg(c->msg, c->msg_len, "%s:%d: [%s] %s = %s: key removed: %s", c->name, c->line,
                section, name, v, removed_why(section, name));
        return 0;
    }
    if (!k) {
        vl__set_msg(c->msg, c->msg_len, "%s:%d: [%s] %s = %s: unknown key (see --help for the keys)",
                c->name, c->line, section, name, v);
        return 0;
    }
    size_t idx = (size_t)(k - vl__keys);
    if (c->given_line[idx]) {
        vl__set_msg(c->msg, c->msg_len, "%s:%d: [%s] %s = %s: given twice (first at line %d)",
                c->name, c->line, k->section, k->name, v, c->given_line[idx]);
        return 0;
    }
    if (k->pair != KP_NONE)
        for (size_t j = 0; j < VL_KEY_COUNT; j++)
            if (j != idx && vl__keys[j].pair == k->pair && c->given_line[j]) {
                vl__set_msg(c->msg, c->msg_len, "%s:%d: [%s] %s = %s: conflicts with %s at line %d "
                        "(give one of %s | %s)", c->name, c->line, k->section, k->name, v,
                        vl__keys[j].name, c->given_line[j], vl__keys[j].name, k->name);
                return 0;
            }
    char why[VL_MSG_LEN];
    if (!assign(c->scene, k, v, why, sizeof why)) {
        vl__set_msg(c->msg, c->msg_len, "%s:%d: [%s] %s = %s: %s", c->name, c->line, k->section,
                k->name, v, why);
        return 0;
    }
    c->given_line[idx] = c->line;
    c->err_line = 0;
    return 1;
}

/* fgets over the caller's text; counts lines, flags overlong ones. */
static char *reader(char *str, int num, void *stream)
{
    parse_ctx *c = stream;
    const char *t = c->text + c->pos;
    size_t left = c->end - c->pos;
    if (!left || !*t) return NULL;
    c->line++;
    size_t i = 0;
    while (i < left && t[i] && t[i] != '\n' && i < (size_t)num - 2) {
        str[i] = t[i];
        i++;
    }
    size_t used = i;
    if (i < left && t[i] && t[i] != '\n') {
        /* longer than libinih's buffer: report it, skip the rest */
        while (used < left && t[used] && t[used] != '\n') used++;
        if (!c->err_line) {
            c->err_line = c->line;
            vl__set_msg(c->msg, c->msg_len, "%s:%d: line longer than %d characters", c->name,
                    c->line, num - 2);
        }
    }
    if (used < left && t[used] == '\n') {
        str[i++] = '\n';
        used++;
    }
    str[i] = '\0';
    c->pos += used;
    return str;
}

vl_code vl__preset_apply_n(vl_scene *s, const char *text, size_t len, int first_line,
                           const char *name, char *msg, size_t msg_len)
{
    if (msg && msg_len) msg[0] = '\0';
    parse_ctx c;
    memset(&c, 0, sizeof c);
    vl_scene work = *s; /* all or nothing: *s changes only on success */
    c.scene = &work;
    c.name = name ? name : "preset";
    c.text = text ? text : "";
    c.end = text ? len : 0;
    c.line = first_line - 1;
    c.msg = msg;
    c.msg_len = msg_len;
    int r = ini_parse_stream(reader, &c, handler, &c);
    if (r == 0 && c.err_line == 0) {
        *s = work;
        return VL_OK;
    }
    if (r < 0) {
        vl__set_msg(msg, msg_len, "%s: the parser could not allocate memory", c.name);
    } else if (c.err_line == 0 || (r > 0 && r + first_line - 1 < c.err_line)) {
        /* libinih's own error: a line that is neither [section] nor key = value */
        vl__set_msg(msg, msg_len, "%s:%d: syntax error: expected [section] or key = value", c.name,
                r + first_line - 1);
    }
    return VL_ERR_INPUT;
}

vl_code vl_preset_apply(vl_scene *s, const char *text, const char *name, char *msg,
                        size_t msg_len)
{
    return vl__preset_apply_n(s, text, text ? strlen(text) : 0, 1, name, msg, msg_len);
}

vl_code vl_preset_set(vl_scene *s, const char *assignment, char *msg, size_t msg_len)
{
    if (msg && msg_len) msg[0] = '\0';
    char buf[INI_MAX_LINE + 1];
    if (!assignment || strlen(assignment) >= sizeof buf) {
        vl__set_msg(msg, msg_len, "--set: assignment missing or longer than %d characters",
                INI_MAX_LINE);
        return VL_ERR_INPUT;
    }
    snprintf(buf, sizeof buf, "%s", assignment);
    char *eq = strchr(buf, '=');
    char *dot = strchr(buf, '.');
    if (!eq || !dot || dot > eq) {
        vl__set_msg(msg, msg_len, "--set %s: expected section.key=value", assignment);
        return VL_ERR_INPUT;
    }
    *eq = '\0';
    *dot = '\0';
    char *section = vl_preset_trim(buf), *name = vl_preset_trim(dot + 1);
    char *value = vl_preset_trim(eq + 1);
    int known_section;
    const key_def *k = find_key(section, name, &known_section);
    if (!known_section) {
        vl__set_msg(msg, msg_len, "--set %s: unknown section [%s] (allowed: box drive large small "
                "contact run numerics measure)", assignment, section);
        return VL_ERR_INPUT;
    }
    if (!k && removed_why(section, name)) {
        vl__set_msg(msg, msg_len, "--set %s: key removed: %s", assignment, removed_why(section, name));
        return VL_ERR_INPUT;
    }
    if (!k) {
        vl__set_msg(msg, msg_len, "--set %s: unknown key %s in [%s] (see --help for the keys)",
                assignment, name, section);
        return VL_ERR_INPUT;
    }
    char why[VL_MSG_LEN];
    vl_scene work = *s;
    if (!assign(&work, k, value, why, sizeof why)) {
        vl__set_msg(msg, msg_len, "--set %s.%s=%s: %s", k->section, k->name, value, why);
        return VL_ERR_INPUT;
    }
    *s = work;
    return VL_OK;
}

/* --------------------------------------------------------------- writing */

typedef struct out_buf {
    char *buf;
    size_t len, used;
} out_buf;

static void out(out_buf *o, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    char *dst = o->used < o->len ? o->buf + o->used : NULL;
    size_t room = o->used < o->len ? o->len - o->used : 0;
    int n = vsnprintf(dst, room, fmt, ap);
    va_end(ap);
    if (n > 0) o->used += (size_t)n;
}

/* The shortest %g form that reads back to the same bits (15..17 digits). */
static void shortest(double x, char *buf, size_t len)
{
    for (int digits = 15; digits <= 17; digits++) {
        snprintf(buf, len, "%.*g", digits, x);
        if (strtod(buf, NULL) == x) return;
    }
}

size_t vl_preset_write(const vl_scene *s, char *buf, size_t len)
{
    out_buf o = { buf, len, 0 };
    if (buf && len) buf[0] = '\0';
    const char *section = "";
    for (size_t i = 0; i < VL_KEY_COUNT; i++) {
        const key_def *k = &vl__keys[i];
        if (s->n_species < 2 && !strcmp(k->section, "small")) continue;
        if (!vl__key_active(s, k, 0)) continue; /* the other member of its pair is used */
        if (strcmp(section, k->section)) {
            out(&o, "%s[%s]\n", i ? "\n" : "", k->section);
            section = k->section;
        }
        const unsigned char *field = (const unsigned char *)s + k->offset;
        switch (k->kind) {
        case KK_REAL: {
            double x;
            memcpy(&x, field, sizeof x);
            char num[40];
            shortest(x, num, sizeof num); /* reads back to the same bits */
            out(&o, "%s = %s\n", k->name, num);
            break;
        }
        case KK_INT: {
            int y;
            memcpy(&y, field, sizeof y);
            out(&o, "%s = %d\n", k->name, y);
            break;
        }
        case KK_I64: {
            int64_t y;
            memcpy(&y, field, sizeof y);
            out(&o, "%s = %lld\n", k->name, (long long)y);
            break;
        }
        case KK_U64: {
            uint64_t y;
            memcpy(&y, field, sizeof y);
            out(&o, "%s = %llu\n", k->name, (unsigned long long)y);
            break;
        }
        case KK_BOOL: {
            int y;
            memcpy(&y, field, sizeof y);
            out(&o, "%s = %s\n", k->name, y ? "yes" : "no");
            break;
        }
        case KK_ENUM: {
            int y;
            memcpy(&y, field, sizeof y);
            int n = 0;
            while (k->enums[n]) n++;
            out(&o, "%s = %s\n", k->name, y >= 0 && y < n ? k->enums[y] : "?");
            break;
        }
        }
    }
    return o.used;
}

const char *vl_preset_keys(void)
{
    /* built once into a static buffer; the table is constant, so is the text */
    static char text[VL_KEY_COUNT * 128];
    static int built;
    if (!built) {
        out_buf o = { text, sizeof text, 0 };
        for (size_t i = 0; i < VL_KEY_COUNT; i++) {
            const key_def *k = &vl__keys[i];
            char full[64];
            snprintf(full, sizeof full, "%s.%s", k->section, k->name);
            const char *unit = k->kind == KK_REAL && k->unit != KU_NONE ? vl__key_unit(k)
                             : k->kind == KK_BOOL ? "yes/no"
                             : k->kind == KK_ENUM ? "choice"
                             : k->kind == KK_REAL ? "1" : "count";
            out(&o, "%-30s %-7s %s\n", full, unit, k->help);
        }
        built = 1;
    }
    return text;
}
