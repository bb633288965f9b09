/* sweep.c -- sweep files (sweep.h): parse, check and expand into tasks.
 * The commands that use them (--list, --task, --slurm, --aggregate) are in
 * sweep_cmd.c, the manifest reader the summary needs in manifest.c.
 *
 * The file is INI read by libinih, like a preset; its [set] and [vary] keys
 * are preset keys and every value is checked by the one preset reader
 * (vl_preset_set), so a sweep accepts exactly what --set accepts. */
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

#define SLURM_TIME_DEFAULT "1-00:00:00"  /* a day per task unless [sweep] time says */

void hl_sweep_say(char *msg, size_t len, const char *fmt, ...)
{
    if (!msg || !len) return;
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, len, fmt, ap);
    va_end(ap);
}


/* ---------------------------------------------------------------- parse */

typedef struct parse_ctx {
    hl_sweep *s;
    const char *text;
    size_t pos;
    int line;
    int err;          /* an error was reported */
    int seen_seeds, seen_out, seen_time;
    char *msg;
    size_t msg_len;
} parse_ctx;

/* fgets over the text; counts lines (Debian's libinih does not report them). */
static char *reader(char *str, int num, void *stream)
{
    parse_ctx *c = stream;
    const char *t = c->text + c->pos;
    if (!*t) return NULL;
    c->line++;
    int i = 0;
    while (t[i] && t[i] != '\n' && i < num - 2) {
        str[i] = t[i];
        i++;
    }
    size_t used = (size_t)i;
    if (t[used] && t[used] != '\n') {
        while (t[used] && t[used] != '\n') used++;
        if (!c->err) {
            c->err = 1;
            hl_sweep_say(c->msg, c->msg_len, "%s:%d: line longer than %d characters", c->s->path, c->line,
                num - 2);
        }
    }
    if (t[used] == '\n') {
        str[i++] = '\n';
        used++;
    }
    str[i] = '\0';
    c->pos += used;
    return str;
}

static int parse_u64(const char *v, uint64_t *out)
{
    char *end;
    errno = 0;
    if (!isdigit((unsigned char)*v)) return -1;
    unsigned long long x = strtoull(v, &end, 10);
    if (*end || errno == ERANGE) return -1;
    *out = x;
    return 0;
}

/* "1-8", "1, 2, 5-9": seeds in the order written; no repeats. */
static int parse_seeds(parse_ctx *c, char *v)
{
    hl_sweep *s = c->s;
    s->n_seeds = 0;
    for (char *item = strtok(v, ","); item; item = strtok(NULL, ",")) {
        char *t = vl_preset_trim(item);
        uint64_t lo, hi;
        char *dash = strchr(t, '-');
        if (dash) {
            *dash = '\0';
            if (parse_u64(vl_preset_trim(t), &lo) || parse_u64(vl_preset_trim(dash + 1), &hi) ||
                hi < lo)
                return -1;
        } else {
            if (parse_u64(t, &lo)) return -1;
            hi = lo;
        }
        for (uint64_t x = lo;; x++) {
            for (int j = 0; j < s->n_seeds; j++)
                if (s->seeds[j] == x) return -2;
            if (s->n_seeds == HL_SWEEP_MAX_SEEDS) return -3;
            s->seeds[s->n_seeds++] = x;
            if (x == hi) break;
        }
    }
    return s->n_seeds ? 0 : -1;
}

/* "section.key": a dot with a name on each side, no blanks. */
static int key_form_ok(const char *k)
{
    const char *dot = strchr(k, '.');
    if (!dot || dot == k || !dot[1] || strchr(dot + 1, '.')) return 0;
    for (const char *p = k; *p; p++)
        if (!(isalnum((unsigned char)*p) || *p == '_' || *p == '.')) return 0;
    return 1;
}

static int handler(void *user, const char *section, const char *name, const char *value)
{
    parse_ctx *c = user;
    hl_sweep *s = c->s;
    if (c->err) return 0;
    char buf[INI_MAX_LINE + 1];
    snprintf(buf, sizeof buf, "%s", value ? value : "");
    char *v = vl_preset_trim(buf);
    c->err = 1; /* cleared on success */
    const char *f = s->path;
    int l = c->line;
    if (!*v) {
        hl_sweep_say(c->msg, c->msg_len, "%s:%d: [%s] %s: empty value", f, l, section, name);
        return 0;
    }
    if (!strcasecmp(section, "sweep")) {
        if (!strcasecmp(name, "preset")) {
            if (s->preset[0]) goto twice;
            snprintf(s->preset, sizeof s->preset, "%s", v);
            s->preset_line = l;
        } else if (!strcasecmp(name, "seeds")) {
            if (c->seen_seeds) goto twice;
            c->seen_seeds = l;
            int rc = parse_seeds(c, v);
            if (rc) {
                if (rc == -3)
                    hl_sweep_say(c->msg, c->msg_len, "%s:%d: [sweep] seeds = %s: more than %d seeds", f, l,
                        value, HL_SWEEP_MAX_SEEDS);
                else
                    hl_sweep_say(c->msg, c->msg_len, "%s:%d: [sweep] seeds = %s: %s", f, l, value,
                        rc == -2 ? "a seed is given twice"
                                 : "expected unsigned integers and ranges lo-hi, comma-separated "
                                   "(1-8 or 1, 2, 7)");
                return 0;
            }
        } else if (!strcasecmp(name, "steps") || !strcasecmp(name, "cycles") ||
                   !strcasecmp(name, "duration")) {
            if (s->length != HL_LEN_PRESET) {
                hl_sweep_say(c->msg, c->msg_len, "%s:%d: [sweep] %s = %s: a second run length (give one of "
                    "steps | cycles | duration)", f, l, name, v);
                return 0;
            }
            char *end;
            if (!strcasecmp(name, "steps")) {
                if (parse_u64(v, &s->steps) || s->steps == 0) {
                    hl_sweep_say(c->msg, c->msg_len, "%s:%d: [sweep] steps = %s: not a positive integer", f, l, v);
                    return 0;
                }
                s->length = HL_LEN_STEPS;
            } else {
                double x = strtod(v, &end);
                while (isspace((unsigned char)*end)) end++;
                int dur = !strcasecmp(name, "duration");
                if (dur && *end == 's' && !end[1]) end++; /* "50 s" */
                if (end == v || *end || !isfinite(x) || x <= 0.0) {
                    hl_sweep_say(c->msg, c->msg_len, "%s:%d: [sweep] %s = %s: not a positive number%s", f, l,
                        name, v, dur ? " of seconds" : "");
                    return 0;
                }
                if (dur) { s->duration_s = x; s->length = HL_LEN_DURATION; }
                else { s->cycles = x; s->length = HL_LEN_CYCLES; }
            }
        } else if (!strcasecmp(name, "out")) {
            if (c->seen_out) goto twice;
            c->seen_out = l;
            snprintf(s->out, sizeof s->out, "%s", v);
        } else if (!strcasecmp(name, "time")) {
            if (c->seen_time) goto twice;
            c->seen_time = l;
            /* Slurm's forms: minutes, [d-]h:m[:s]; digits, '-' and ':' only */
            if (strlen(v) >= sizeof s->time || strspn(v, "0123456789-:") != strlen(v) ||
                !isdigit((unsigned char)v[0])) {
                hl_sweep_say(c->msg, c->msg_len, "%s:%d: [sweep] time = %s: not a Slurm time limit "
                    "(minutes, h:mm:ss or d-hh:mm:ss)", f, l, v);
                return 0;
            }
            snprintf(s->time, sizeof s->time, "%s", v);
        } else {
            hl_sweep_say(c->msg, c->msg_len, "%s:%d: [sweep] %s: unknown key (allowed: preset seeds steps "
                "cycles duration out time)", f, l, name);
            return 0;
        }
    } else if (!strcasecmp(section, "vary") || !strcasecmp(section, "set")) {
        int vary = !strcasecmp(section, "vary");
        if (!key_form_ok(name)) {
            hl_sweep_say(c->msg, c->msg_len, "%s:%d: [%s] %s: expected a preset key section.key "
                "(see vlayer-headless --help)", f, l, section, name);
            return 0;
        }
        for (int i = 0; i < s->n_vary; i++)
            if (!strcasecmp(s->vary[i].key, name)) {
                hl_sweep_say(c->msg, c->msg_len, "%s:%d: [%s] %s: already in [vary] at line %d", f, l,
                    section, name, s->vary[i].line);
                return 0;
            }
        for (int i = 0; i < s->n_set; i++) {
            size_t kl = strlen(name);
            if (!strncasecmp(s->set[i], name, kl) && s->set[i][kl] == '=') {
                hl_sweep_say(c->msg, c->msg_len, "%s:%d: [%s] %s: already in [set] at line %d", f, l,
                    section, name, s->set_line[i]);
                return 0;
            }
        }
        if (!strcasecmp(name, "run.seed")) {
            hl_sweep_say(c->msg, c->msg_len, "%s:%d: [%s] run.seed: the seeds come from [sweep] seeds", f, l,
                section);
            return 0;
        }
        if (vary) {
            if (s->n_vary == HL_SWEEP_MAX_VARY) {
                hl_sweep_say(c->msg, c->msg_len, "%s:%d: [vary] %s: more than %d keys", f, l, name,
                    HL_SWEEP_MAX_VARY);
                return 0;
            }
            hl_sweep_vary *vk = &s->vary[s->n_vary];
            memset(vk, 0, sizeof *vk);
            snprintf(vk->key, sizeof vk->key, "%s", name);
            vk->line = l;
            for (char *item = strtok(v, ","); item; item = strtok(NULL, ",")) {
                char *t = vl_preset_trim(item);
                if (!*t) {
                    hl_sweep_say(c->msg, c->msg_len, "%s:%d: [vary] %s: an empty value in the list", f, l, name);
                    return 0;
                }
                if (vk->n_values == HL_SWEEP_MAX_VALUES) {
                    hl_sweep_say(c->msg, c->msg_len, "%s:%d: [vary] %s: more than %d values", f, l, name,
                        HL_SWEEP_MAX_VALUES);
                    return 0;
                }
                for (int j = 0; j < vk->n_values; j++)
                    if (!strcmp(vk->values[j], t)) {
                        hl_sweep_say(c->msg, c->msg_len, "%s:%d: [vary] %s: the value %s is given twice", f,
                            l, name, t);
                        return 0;
                    }
                snprintf(vk->values[vk->n_values++], HL_SWEEP_TEXT, "%s", t);
            }
            if (!vk->n_values) {
                hl_sweep_say(c->msg, c->msg_len, "%s:%d: [vary] %s: no values", f, l, name);
                return 0;
            }
            s->n_vary++;
        } else {
            if (s->n_set == HL_SWEEP_MAX_SET) {
                hl_sweep_say(c->msg, c->msg_len, "%s:%d: [set] %s: more than %d keys", f, l, name,
                    HL_SWEEP_MAX_SET);
                return 0;
            }
            snprintf(s->set[s->n_set], sizeof s->set[0], "%s=%s", name, v);
            s->set_line[s->n_set++] = l;
        }
    } else {
        hl_sweep_say(c->msg, c->msg_len, "%s:%d: [%s]: unknown section (allowed: sweep vary set)", f, l,
            section);
        return 0;
    }
    c->err = 0;
    return 1;
twice:
    hl_sweep_say(c->msg, c->msg_len, "%s:%d: [sweep] %s: given twice", f, l, name);
    return 0;
}

static void count_tasks(hl_sweep *s)
{
    s->n_points = 1;
    for (int i = 0; i < s->n_vary; i++) s->n_points *= (size_t)s->vary[i].n_values;
    s->n_tasks = s->n_points * (size_t)s->n_seeds;
}

int hl_sweep_parse(hl_sweep *s, const char *text, const char *name, char *msg, size_t msg_len)
{
    memset(s, 0, sizeof *s);
    snprintf(s->path, sizeof s->path, "%s", name ? name : "sweep");
    char tmp[HL_SWEEP_PATH];
    snprintf(tmp, sizeof tmp, "%s", s->path);
    snprintf(s->name, sizeof s->name, "%s", basename(tmp));
    char *dot = strstr(s->name, ".ini");
    if (dot && !dot[4]) *dot = '\0';
    parse_ctx c = { .s = s, .text = text ? text : "", .msg = msg, .msg_len = msg_len };
    int r = ini_parse_stream(reader, &c, handler, &c);
    if (r < 0) {
        hl_sweep_say(msg, msg_len, "%s: the parser could not allocate memory", s->path);
        return -1;
    }
    if (r > 0 && !c.err) {
        hl_sweep_say(msg, msg_len, "%s:%d: syntax error: expected [section] or key = value", s->path, r);
        return -1;
    }
    if (c.err) return -1;
    if (!s->preset[0]) {
        hl_sweep_say(msg, msg_len, "%s: [sweep] preset is missing", s->path);
        return -1;
    }
    if (!c.seen_seeds) {
        hl_sweep_say(msg, msg_len, "%s: [sweep] seeds is missing (e.g. seeds = 1-8)", s->path);
        return -1;
    }
    if (!s->out[0]) snprintf(s->out, sizeof s->out, "runs/%s", s->name);
    size_t n = strlen(s->out);
    while (n > 1 && s->out[n - 1] == '/') s->out[--n] = '\0';
    if (!s->time[0]) snprintf(s->time, sizeof s->time, "%s", SLURM_TIME_DEFAULT);
    count_tasks(s);
    if (s->n_tasks > HL_SWEEP_MAX_TASKS) {
        hl_sweep_say(msg, msg_len, "%s: %zu tasks (%zu points x %d seeds): more than %d", s->path,
            s->n_tasks, s->n_points, s->n_seeds, HL_SWEEP_MAX_TASKS);
        return -1;
    }
    return 0;
}

/* ------------------------------------------------------------ expansion */

/* A value as a directory-name part: blanks dropped, anything but
 * [A-Za-z0-9._+-] (a '/' of g/cm3, say) replaced by '_'. */
void hl_sweep_name_part(const char *v, char *out, size_t len)
{
    size_t o = 0;
    for (const char *p = v; *p && o + 1 < len; p++) {
        unsigned char ch = (unsigned char)*p;
        if (isspace(ch)) continue;
        out[o++] = (isalnum(ch) || ch == '.' || ch == '_' || ch == '+' || ch == '-') ? (char)ch : '_';
    }
    out[o] = '\0';
}

void hl_sweep_point_of(const hl_sweep *s, size_t point, int idx[HL_SWEEP_MAX_VARY])
{
    size_t rest = point;
    for (int k = s->n_vary - 1; k >= 0; k--) {
        idx[k] = (int)(rest % (size_t)s->vary[k].n_values);
        rest /= (size_t)s->vary[k].n_values;
    }
}

void hl_sweep_task_get(const hl_sweep *s, size_t i, hl_sweep_task *t)
{
    memset(t, 0, sizeof *t);
    t->index = i;
    t->point = i / (size_t)s->n_seeds;
    t->seed = s->seeds[i % (size_t)s->n_seeds];
    int idx[HL_SWEEP_MAX_VARY];
    hl_sweep_point_of(s, t->point, idx);
    size_t o = 0;
    t->point_name[0] = '\0';
    for (int k = 0; k < s->n_vary; k++) {
        const char *v = s->vary[k].values[idx[k]];
        snprintf(t->vary_sets[k], sizeof t->vary_sets[k], "%s=%s", s->vary[k].key, v);
        char part[HL_SWEEP_TEXT];
        hl_sweep_name_part(v, part, sizeof part);
        int n = snprintf(t->point_name + o, sizeof t->point_name - o, "%s%s=%s", k ? "," : "",
                         s->vary[k].key, part);
        if (n > 0) o += (size_t)n;
        if (o >= sizeof t->point_name) o = sizeof t->point_name - 1;
    }
    t->n_vary = s->n_vary;
    if (!s->n_vary) snprintf(t->point_name, sizeof t->point_name, "base");
    snprintf(t->dir, sizeof t->dir, "%s/%s/seed-%" PRIu64, s->out, t->point_name, t->seed);
}

int hl_sweep_task_sets(const hl_sweep *s, const hl_sweep_task *t, const char **sets, int max)
{
    int n = 0;
    for (int i = 0; i < s->n_set && n < max; i++) sets[n++] = s->set[i];
    for (int k = 0; k < t->n_vary && n < max; k++) sets[n++] = t->vary_sets[k];
    return n;
}

/* A vl_preset_set message without its "--set " (the sweep file's line says where). */
static const char *no_set(const char *why)
{
    return strncmp(why, "--set ", 6) ? why : why + 6;
}

/* The scene of a task, assembled as every run's is (vl_scene_assemble);
 * 0, or -1 and a message. A bad override is first named by its line. */
int hl_sweep_task_scene(const hl_sweep *s, const hl_sweep_task *t, const char *preset_text,
                      const char *preset_path, int threads, vl_scene *scene, char *msg, size_t msg_len)
{
    char why[HL_MSG_LEN];
    vl_scene work = vl_scene_default();
    if (vl_preset_apply(&work, preset_text, preset_path, why, sizeof why) != VL_OK) {
        hl_sweep_say(msg, msg_len, "%s:%d: [sweep] preset = %s: %s", s->path, s->preset_line, s->preset, why);
        return -1;
    }
    for (int i = 0; i < s->n_set; i++)
        if (vl_preset_set(&work, s->set[i], why, sizeof why) != VL_OK) {
            if (s->set_line[i]) hl_sweep_say(msg, msg_len, "%s:%d: [set] %s", s->path, s->set_line[i], no_set(why));
            else hl_sweep_say(msg, msg_len, "%s", why); /* a --set of the command line */
            return -1;
        }
    for (int k = 0; k < t->n_vary; k++)
        if (vl_preset_set(&work, t->vary_sets[k], why, sizeof why) != VL_OK) {
            hl_sweep_say(msg, msg_len, "%s:%d: [vary] %s", s->path, s->vary[k].line, no_set(why));
            return -1;
        }
    const char *sets[HL_SWEEP_MAX_SET + HL_SWEEP_MAX_VARY];
    vl_setup u = { .text = preset_text, .name = preset_path, .sets = sets,
                   .n_sets = hl_sweep_task_sets(s, t, sets, HL_SWEEP_MAX_SET + HL_SWEEP_MAX_VARY),
                   .have_seed = 1, .seed = t->seed, .threads = threads };
    *scene = vl_scene_default();
    if (vl_scene_assemble(scene, &u, why, sizeof why) != VL_OK) {
        hl_sweep_say(msg, msg_len, "%s: task %zu (%s, seed %" PRIu64 "): %s", s->path, t->index,
            t->point_name, t->seed, why);
        return -1;
    }
    return 0;
}

int hl_sweep_check(const hl_sweep *s, const char *preset_text, const char *preset_path,
                   char *msg, size_t msg_len)
{
    /* every value of every [vary] key alone, so the message names its line */
    for (int k = 0; k < s->n_vary; k++)
        for (int j = 0; j < s->vary[k].n_values; j++) {
            vl_scene sc = vl_scene_default();
            char as[2 * HL_SWEEP_TEXT], why[HL_MSG_LEN];
            snprintf(as, sizeof as, "%s=%s", s->vary[k].key, s->vary[k].values[j]);
            if (vl_preset_set(&sc, as, why, sizeof why) != VL_OK) {
                hl_sweep_say(msg, msg_len, "%s:%d: [vary] %s", s->path, s->vary[k].line, no_set(why));
                return -1;
            }
        }
    /* distinct directories: the name parts hold no ',' or '=', so two points
     * share a name only if two values of one key share a part */
    for (int k = 0; k < s->n_vary; k++)
        for (int j = 0; j < s->vary[k].n_values; j++)
            for (int i = 0; i < j; i++) {
                char a[HL_SWEEP_TEXT], b[HL_SWEEP_TEXT];
                hl_sweep_name_part(s->vary[k].values[i], a, sizeof a);
                hl_sweep_name_part(s->vary[k].values[j], b, sizeof b);
                if (!strcmp(a, b)) {
                    hl_sweep_say(msg, msg_len, "%s:%d: [vary] %s: the values %s and %s share the directory "
                        "name %s=%s: give them in one spelling", s->path, s->vary[k].line,
                        s->vary[k].key, s->vary[k].values[i], s->vary[k].values[j], s->vary[k].key, a);
                    return -1;
                }
            }
    /* every point's scene */
    for (size_t p = 0; p < s->n_points; p++) {
        hl_sweep_task t;
        hl_sweep_task_get(s, p * (size_t)s->n_seeds, &t);
        vl_scene sc;
        if (hl_sweep_task_scene(s, &t, preset_text, preset_path, 0, &sc, msg, msg_len)) return -1;
    }
    return 0;
}
