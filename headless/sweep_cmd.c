/* sweep_cmd.c -- the sweep commands: --list (one line per task), --task I
 * (run one, skip a finished one, continue an interrupted one), --slurm (an
 * sbatch array script) and --aggregate (summary.tsv and summary.json: means
 * over seeds with standard errors from their scatter). */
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

#define SLURM_SIGNAL_LEAD_S 120          /* TERM this long before the time limit (Slurm
                                          * sends it up to a minute late) */
#define SLURM_CHECKPOINT_S 600.0         /* --checkpoint-every of array tasks unless given */
#define MANIFEST_MAX_BYTES (1u << 24)    /* a manifest is a few kB plus the scene */

/* ------------------------------------------------------------- commands */

/* The sweep of the command line: file, overrides, and the preset it names. */
typedef struct sweep_ctx {
    hl_sweep s;
    char *preset_text;
    char preset_path[HL_SWEEP_PATH];
    const hl_args *a;
} sweep_ctx;

static int load(sweep_ctx *c, const hl_args *a)
{
    char msg[HL_MSG_LEN];
    size_t len;
    c->a = a;
    char *text = hl_read_file(a->sweep, VL_FRONT_PRESET_MAX_BYTES, 1, &len, msg, sizeof msg);
    if (!text) return hl_fail(HL_EXIT_INPUT, "--sweep: %s", msg);
    int rc = hl_sweep_parse(&c->s, text, a->sweep, msg, sizeof msg);
    free(text);
    if (rc) return hl_fail(HL_EXIT_INPUT, "%s", msg);
    hl_sweep *s = &c->s;
    /* the command line's --set, run length and --out apply to every task */
    for (int i = 0; i < a->n_sets; i++) {
        if (s->n_set == HL_SWEEP_MAX_SET)
            return hl_fail(HL_EXIT_INPUT, "--set: more than %d overrides with [set]", HL_SWEEP_MAX_SET);
        for (int k = 0; k < s->n_vary; k++) {
            size_t kl = strlen(s->vary[k].key);
            if (!strncasecmp(a->sets[i], s->vary[k].key, kl) && a->sets[i][kl] == '=')
                return hl_fail(HL_EXIT_INPUT, "--set %s: %s is in [vary] (%s:%d)", a->sets[i],
                               s->vary[k].key, s->path, s->vary[k].line);
        }
        snprintf(s->set[s->n_set], sizeof s->set[0], "%s", a->sets[i]);
        s->set_line[s->n_set++] = 0;
    }
    if (a->steps) { s->length = HL_LEN_STEPS; s->steps = a->steps; }
    else if (a->cycles > 0.0) { s->length = HL_LEN_CYCLES; s->cycles = a->cycles; }
    else if (a->duration_s > 0.0) { s->length = HL_LEN_DURATION; s->duration_s = a->duration_s; }
    if (a->out) {
        snprintf(s->out, sizeof s->out, "%s", a->out);
        size_t n = strlen(s->out);
        while (n > 1 && s->out[n - 1] == '/') s->out[--n] = '\0';
    }
    c->preset_text = vl_front_read_preset(s->preset, c->preset_path, sizeof c->preset_path, msg,
                                          sizeof msg);
    if (!c->preset_text)
        return hl_fail(HL_EXIT_INPUT, "%s:%d: [sweep] preset = %s: %s", s->path, s->preset_line,
                       s->preset, msg);
    if (hl_sweep_check(s, c->preset_text, c->preset_path, msg, sizeof msg))
        return hl_fail(HL_EXIT_INPUT, "%s", msg);
    return 0;
}

/* The run's arguments for task t (pointers into c and t). */
static void task_args(const sweep_ctx *c, const hl_sweep_task *t, hl_args *a)
{
    const hl_sweep *s = &c->s;
    const hl_args *cl = c->a;
    memset(a, 0, sizeof *a);
    a->preset = s->preset;
    a->n_sets = hl_sweep_task_sets(s, t, a->sets, HL_MAX_SETS);
    a->have_seed = 1;
    a->seed = t->seed;
    a->n_lengths = s->length != HL_LEN_PRESET;
    if (s->length == HL_LEN_STEPS) a->steps = s->steps;
    if (s->length == HL_LEN_CYCLES) a->cycles = s->cycles;
    if (s->length == HL_LEN_DURATION) a->duration_s = s->duration_s;
    a->out = t->dir;
    a->threads = cl->threads;
    a->quiet = cl->quiet;
    a->checkpoint_every_s = cl->checkpoint_every_s;
}

/* The last step of task t and the hash of its scene (as a manifest writes it). */
static int task_target(const sweep_ctx *c, const hl_sweep_task *t, uint64_t *target,
                       char scene_hash[24])
{
    char msg[HL_MSG_LEN];
    vl_scene sc;
    if (hl_sweep_task_scene(&c->s, t, c->preset_text, c->preset_path, 0, &sc, msg, sizeof msg))
        return hl_fail(HL_EXIT_INPUT, "%s", msg);
    snprintf(scene_hash, 24, "%016" PRIx64, vl_scene_hash(&sc));
    hl_args a;
    task_args(c, t, &a);
    return hl_run_steps(&a, &sc, target) ? HL_EXIT_INPUT : 0;
}

/* TS_OTHER: a complete run of another scene than the task's now; listed with
 * the failed ones (its numbers are not the task's, and it is not rerun over). */
typedef enum task_state { TS_MISSING, TS_PARTIAL, TS_DONE, TS_FAILED, TS_OTHER } task_state;

/* What a task's directory holds: a complete run (its manifest at the target
 * step with status ok), a failed one, a checkpoint, or nothing. A run of
 * another scene than the task's now (the sweep file or its preset edited
 * since) is TS_OTHER: its numbers are not this task's. Manifests from
 * before the scene hash was written are taken as they are. */
static task_state task_look(const hl_sweep_task *t, uint64_t target, const char *scene_hash,
                            hl_manifest *m, char *why, size_t why_len)
{
    char path[sizeof t->dir + 16];
    snprintf(path, sizeof path, "%s/manifest.json", t->dir);
    size_t len;
    char msg[HL_MSG_LEN];
    char *text = hl_read_file(path, MANIFEST_MAX_BYTES, 1, &len, msg, sizeof msg);
    if (text) {
        int bad = hl_manifest_parse(text, m, msg, sizeof msg);
        free(text);
        if (bad) {
            hl_sweep_say(why, why_len, "%s: %s", path, msg);
            return TS_FAILED;
        }
        if (strcmp(m->status, "ok")) {
            hl_sweep_say(why, why_len, "status %s (%s)", m->status, path);
            return TS_FAILED;
        }
        if (m->scene_hash[0] && strcmp(m->scene_hash, scene_hash)) {
            hl_sweep_say(why, why_len, "the run in %s is of another scene (scene hash %s; the "
                         "task's is %s now: the sweep file or its preset changed)", t->dir,
                         m->scene_hash, scene_hash);
            return TS_OTHER;
        }
        for (int i = 0; i < m->n; i++)
            if (!strcmp(m->names[i], "steps") && m->values[i] == (double)target) return TS_DONE;
        /* a manifest of another run length: run on from the checkpoint */
    }
    snprintf(path, sizeof path, "%s/checkpoint.bin", t->dir);
    return access(path, F_OK) == 0 ? TS_PARTIAL : TS_MISSING;
}

static void print_overrides(FILE *f, const hl_sweep_task *t)
{
    if (!t->n_vary) fputs("-", f);
    for (int k = 0; k < t->n_vary; k++) fprintf(f, "%s%s", k ? " " : "", t->vary_sets[k]);
}

static int cmd_list(const sweep_ctx *c)
{
    for (size_t i = 0; i < c->s.n_tasks; i++) {
        hl_sweep_task t;
        hl_sweep_task_get(&c->s, i, &t);
        printf("%zu\t", i);
        print_overrides(stdout, &t);
        printf("\t%" PRIu64 "\t%s\n", t.seed, t.dir);
    }
    fflush(stdout);
    return ferror(stdout) ? HL_EXIT_INPUT : 0;
}

static int cmd_task(sweep_ctx *c, hl_run *r)
{
    const hl_sweep *s = &c->s;
    if (r->a.task >= s->n_tasks)
        return hl_fail(HL_EXIT_INPUT, "--task %" PRIu64 ": the sweep %s has tasks 0..%zu", r->a.task,
                       s->path, s->n_tasks - 1);
    static hl_sweep_task t; /* r->a points into it */
    hl_sweep_task_get(s, (size_t)r->a.task, &t);
    uint64_t target;
    char scene_hash[24];
    int rc = task_target(c, &t, &target, scene_hash);
    if (rc) return rc;
    static hl_manifest m;
    char why[HL_MSG_LEN];
    static char ckpt[sizeof t.dir + 16];
    task_state st = task_look(&t, target, scene_hash, &m, why, sizeof why);
    if (st == TS_DONE) {
        printf("sweep %s task %zu (%s, seed %" PRIu64 "): complete in %s, final_hash %s\n", s->path,
               t.index, t.point_name, t.seed, t.dir, m.final_hash);
        return 0;
    }
    if (st == TS_FAILED || st == TS_OTHER)
        return hl_fail(HL_EXIT_NUMERIC, "sweep %s task %zu%s: %s; remove %s to run it again",
                       s->path, t.index, st == TS_FAILED ? " failed before" : "", why, t.dir);
    task_args(c, &t, &r->a);
    /* the task's directory belongs to the sweep: outputs of an unfinished
     * run there are replaced, its checkpoint continued */
    r->a.force = 1;
    if (st == TS_PARTIAL) {
        snprintf(ckpt, sizeof ckpt, "%s/checkpoint.bin", t.dir);
        r->a.resume = ckpt;
    }
    printf("sweep %s task %zu of %zu: %s, seed %" PRIu64 "%s\n", s->path, t.index, s->n_tasks,
           t.point_name, t.seed, st == TS_PARTIAL ? ", continuing from its checkpoint" : "");
    fflush(stdout);
    return hl_run_main(r);
}

/* Single-quoted for sh. */
static void sh_quote(FILE *f, const char *v)
{
    fputc('\'', f);
    for (const char *p = v; *p; p++) {
        if (*p == '\'') fputs("'\\''", f);
        else fputc(*p, f);
    }
    fputc('\'', f);
}

static int cmd_slurm(const sweep_ctx *c)
{
    const hl_sweep *s = &c->s;
    const hl_args *a = c->a;
    char bin[PATH_MAX], file[PATH_MAX], cwd[PATH_MAX], msg[HL_MSG_LEN];
    if (!realpath("/proc/self/exe", bin)) snprintf(bin, sizeof bin, "vlayer-headless");
    if (!realpath(s->path, file)) return hl_fail(HL_EXIT_INPUT, "--sweep %s: %s", s->path, strerror(errno));
    if (!getcwd(cwd, sizeof cwd)) return hl_fail(HL_EXIT_INPUT, "getcwd: %s", strerror(errno));
    hl_sweep_task t;
    hl_sweep_task_get(s, 0, &t);
    vl_scene sc;
    if (hl_sweep_task_scene(s, &t, c->preset_text, c->preset_path, a->threads, &sc, msg, sizeof msg))
        return hl_fail(HL_EXIT_INPUT, "%s", msg);
    /* Slurm writes the logs but does not create their directory */
    char logs[HL_SWEEP_PATH + 16];
    snprintf(logs, sizeof logs, "%s/slurm", s->out);
    if (hl_make_dirs(logs) != 0) return hl_fail(HL_EXIT_INPUT, "cannot create %s: %s", logs, strerror(errno));
    double every = a->checkpoint_every_s > 0.0 ? a->checkpoint_every_s : SLURM_CHECKPOINT_S;
    printf("#!/bin/sh\n");
    printf("# Slurm array of the sweep %s: %zu tasks (%zu points x %d seeds).\n", s->path,
           s->n_tasks, s->n_points, s->n_seeds);
    printf("# Written by vlayer-headless --sweep --slurm; submit with sbatch (options given to\n"
           "# sbatch override these). A task that is complete exits at once; a preempted or\n"
           "# signalled one writes a checkpoint and, requeued, continues from it.\n");
    printf("#SBATCH --job-name=vlayer-%s\n", s->name);
    printf("#SBATCH --array=0-%zu\n", s->n_tasks - 1);
    printf("#SBATCH --ntasks=1\n");
    printf("#SBATCH --cpus-per-task=%d\n", sc.threads);
    printf("#SBATCH --time=%s\n", s->time);
    printf("#SBATCH --requeue\n");
    printf("#SBATCH --open-mode=append\n"); /* a requeued task keeps its first log */
    printf("#SBATCH --signal=TERM@%d\n", SLURM_SIGNAL_LEAD_S);
    printf("#SBATCH --chdir=%s\n", cwd);
    printf("#SBATCH --output=%s/%%A_%%a.log\n", logs);
    printf("exec srun --ntasks=1 --cpus-per-task=%d ", sc.threads);
    sh_quote(stdout, bin);
    fputs(" --sweep ", stdout);
    sh_quote(stdout, file);
    printf(" --task \"$SLURM_ARRAY_TASK_ID\" --checkpoint-every %g --quiet", every);
    for (int i = 0; i < a->n_sets; i++) {
        fputs(" --set ", stdout);
        sh_quote(stdout, a->sets[i]);
    }
    if (a->steps) printf(" --steps %" PRIu64, a->steps);
    if (a->cycles > 0.0) printf(" --cycles %.17g", a->cycles);
    if (a->duration_s > 0.0) printf(" --duration %.17g", a->duration_s);
    if (a->threads) printf(" --threads %d", a->threads);
    if (a->out) {
        fputs(" --out ", stdout);
        sh_quote(stdout, a->out);
    }
    fputc('\n', stdout);
    fflush(stdout);
    return ferror(stdout) ? HL_EXIT_INPUT : 0;
}


static void json_text(FILE *f, const char *v)
{
    fputc('"', f);
    for (const char *p = v; *p; p++) {
        unsigned char ch = (unsigned char)*p;
        if (ch == '"' || ch == '\\') fprintf(f, "\\%c", ch);
        else if (ch < 0x20) fprintf(f, "\\u%04x", ch);
        else fputc(ch, f);
    }
    fputc('"', f);
}

static void json_number(FILE *f, double x)
{
    if (isfinite(x)) fprintf(f, "%.17g", x);
    else fputs("null", f);
}

/* The kept columns of one point's row as JSON members "name": value, ... */
static void json_columns(FILE *f, char cols[][64], const int *keep, int n_cols, const double *row)
{
    for (int col = 0, first = 1; col < n_cols; col++) {
        if (!keep[col]) continue;
        fprintf(f, "%s\"%s\": ", first ? "" : ", ", cols[col]);
        first = 0;
        json_number(f, row[col]);
    }
}

static int cmd_aggregate(const sweep_ctx *c)
{
    const hl_sweep *s = &c->s;
    char msg[HL_MSG_LEN];
    size_t np = s->n_points, ns = (size_t)s->n_seeds;
    /* columns: the summarised scalars in the order of the first manifest */
    static char cols[HL_MANIFEST_MAX_SCALARS][64];
    int n_cols = 0;
    /* per task: what its directory holds and its hash; per point: the
     * scalars of its seeds (reused), their mean, standard error and count */
    unsigned char *state = malloc(s->n_tasks);
    char (*hash)[24] = malloc(sizeof *hash * s->n_tasks);
    int *n_done = calloc(np, sizeof *n_done);
    double *val = malloc(sizeof(double) * ns * HL_MANIFEST_MAX_SCALARS);
    double *mean = malloc(sizeof(double) * np * HL_MANIFEST_MAX_SCALARS);
    double *se = malloc(sizeof(double) * np * HL_MANIFEST_MAX_SCALARS);
    int *cnt = malloc(sizeof(int) * np * HL_MANIFEST_MAX_SCALARS);
    double *xs = malloc(sizeof(double) * ns);
    int rc = 0;
    if (!state || !hash || !n_done || !val || !mean || !se || !cnt || !xs) {
        rc = hl_fail(HL_EXIT_INPUT, "out of memory for the summary of %zu tasks", s->n_tasks);
        goto done;
    }
    int incomplete = 0;
    for (size_t p = 0; p < np; p++) {
        for (size_t i = 0; i < ns * HL_MANIFEST_MAX_SCALARS; i++) val[i] = NAN;
        for (size_t k = 0; k < ns; k++) {
            hl_sweep_task t;
            size_t ti = p * ns + k;
            hl_sweep_task_get(s, ti, &t);
            uint64_t target;
            char scene_hash[24];
            if (task_target(c, &t, &target, scene_hash)) { rc = HL_EXIT_INPUT; goto done; }
            static hl_manifest m;
            char why[HL_MSG_LEN];
            task_state st = task_look(&t, target, scene_hash, &m, why, sizeof why);
            /* a run of another scene is listed with the failed ones */
            state[ti] = (unsigned char)(st == TS_OTHER ? TS_FAILED : st);
            hash[ti][0] = '\0';
            if (st == TS_DONE) {
                int d = n_done[p]++;
                snprintf(hash[ti], sizeof hash[ti], "%s", m.final_hash);
                for (int j = 0; j < m.n; j++) {
                    if (!hl_manifest_summarised(m.names[j])) continue;
                    int col = -1;
                    for (int cc = 0; cc < n_cols; cc++)
                        if (!strcmp(cols[cc], m.names[j])) col = cc;
                    if (col < 0 && n_cols < HL_MANIFEST_MAX_SCALARS) {
                        col = n_cols++;
                        snprintf(cols[col], sizeof cols[col], "%s", m.names[j]);
                    }
                    if (col >= 0) val[(size_t)d * HL_MANIFEST_MAX_SCALARS + (size_t)col] = m.values[j];
                }
            } else {
                if (st == TS_FAILED || st == TS_OTHER)
                    fprintf(stderr, "vlayer-headless: task %zu (%s, seed %" PRIu64 ") %s: %s\n",
                            ti, t.point_name, t.seed, st == TS_FAILED ? "failed" : "not counted", why);
                incomplete = 1;
            }
        }
        /* mean and standard error of each column over this point's seeds
         * (a column first seen at a later point is NaN here: no value) */
        for (int col = 0; col < HL_MANIFEST_MAX_SCALARS; col++) {
            size_t n = 0;
            for (int d = 0; d < n_done[p]; d++) {
                double x = val[(size_t)d * HL_MANIFEST_MAX_SCALARS + (size_t)col];
                if (isfinite(x)) xs[n++] = x;
            }
            size_t o = p * HL_MANIFEST_MAX_SCALARS + (size_t)col;
            cnt[o] = (int)n;
            mean[o] = n ? gsl_stats_mean(xs, 1, n) : NAN;
            se[o] = n > 1 ? gsl_stats_sd(xs, 1, n) / sqrt((double)n) : NAN;
        }
    }

    /* a scalar no seed of any point measured (null everywhere) is left out */
    int keep[HL_MANIFEST_MAX_SCALARS];
    for (int col = 0; col < n_cols; col++) {
        keep[col] = 0;
        for (size_t p = 0; p < np; p++) keep[col] |= cnt[p * HL_MANIFEST_MAX_SCALARS + (size_t)col] > 0;
    }
    char path[HL_SWEEP_PATH + 32];
    if (hl_make_dirs(s->out) != 0) {
        rc = hl_fail(HL_EXIT_INPUT, "cannot create %s: %s", s->out, strerror(errno));
        goto done;
    }
    snprintf(path, sizeof path, "%s/summary.tsv", s->out);
    hl_atomic f;
    if (hl_atomic_open(&f, path, msg, sizeof msg)) { rc = hl_fail(HL_EXIT_INPUT, "%s", msg); goto done; }
    fprintf(f.f, "# vlayer sweep summary of %s: preset %s, %zu points x %d seeds\n", s->path,
            s->preset, np, s->n_seeds);
    fprintf(f.f, "# per point: the mean over its complete seeds of each manifest scalar and its "
            "standard error (sample standard deviation / sqrt(n)); n_seeds: seeds complete\n");
    fputs("#", f.f);
    for (int k = 0; k < s->n_vary; k++) fprintf(f.f, " %s", s->vary[k].key);
    if (!s->n_vary) fputs(" point", f.f);
    for (int col = 0; col < n_cols; col++)
        if (keep[col]) fprintf(f.f, " %s %s_se", cols[col], cols[col]);
    fputs(" n_seeds\n", f.f);
    for (size_t p = 0; p < np; p++) {
        int idx[HL_SWEEP_MAX_VARY];
        hl_sweep_point_of(s, p, idx);
        for (int k = 0; k < s->n_vary; k++) {
            char part[HL_SWEEP_TEXT];
            hl_sweep_name_part(s->vary[k].values[idx[k]], part, sizeof part);
            fprintf(f.f, "%s%s", k ? " " : "", part);
        }
        if (!s->n_vary) fputs("base", f.f);
        for (int col = 0; col < n_cols; col++) {
            size_t o = p * HL_MANIFEST_MAX_SCALARS + (size_t)col;
            if (keep[col]) fprintf(f.f, " %.10g %.10g", mean[o], se[o]);
        }
        fprintf(f.f, " %d\n", n_done[p]);
    }
    if (hl_atomic_close(&f, 0, msg, sizeof msg)) { rc = hl_fail(HL_EXIT_INPUT, "%s", msg); goto done; }

    snprintf(path, sizeof path, "%s/summary.json", s->out);
    if (hl_atomic_open(&f, path, msg, sizeof msg)) { rc = hl_fail(HL_EXIT_INPUT, "%s", msg); goto done; }
    fputs("{\n  \"format\": \"vlayer-sweep-summary 1\",\n  \"sweep\": ", f.f);
    json_text(f.f, s->path);
    fputs(",\n  \"preset\": ", f.f);
    json_text(f.f, s->preset);
    fputs(",\n  \"overrides\": [", f.f);
    for (int i = 0; i < s->n_set; i++) {
        fputs(i ? ", " : "", f.f);
        json_text(f.f, s->set[i]);
    }
    fprintf(f.f, "],\n  \"points\": %zu,\n  \"seeds\": [", np);
    for (size_t k = 0; k < ns; k++) fprintf(f.f, "%s%" PRIu64, k ? ", " : "", s->seeds[k]);
    fprintf(f.f, "],\n  \"complete\": %s,\n  \"summary\": [\n", incomplete ? "false" : "true");
    for (size_t p = 0; p < np; p++) {
        hl_sweep_task t;
        hl_sweep_task_get(s, p * ns, &t);
        fputs("    {\"point\": ", f.f);
        json_text(f.f, t.point_name);
        fputs(", \"values\": {", f.f);
        for (int k = 0; k < t.n_vary; k++) {
            fprintf(f.f, "%s", k ? ", " : "");
            json_text(f.f, s->vary[k].key);
            fputs(": ", f.f);
            json_text(f.f, strchr(t.vary_sets[k], '=') + 1);
        }
        fprintf(f.f, "},\n     \"n_seeds\": %d", n_done[p]);
        static const char *const lists[3] = { "seeds_done", "missing", "failed" };
        static const task_state of[3] = { TS_DONE, TS_MISSING, TS_FAILED };
        for (int l = 0; l < 3; l++) {
            fprintf(f.f, "%s\"%s\": [", l ? ", " : ", ", lists[l]);
            for (size_t k = 0, first = 1; k < ns; k++) {
                task_state st = (task_state)state[p * ns + k];
                if (st == TS_PARTIAL) st = TS_MISSING; /* interrupted: no result yet */
                if (st != of[l]) continue;
                fprintf(f.f, "%s%" PRIu64, first ? "" : ", ", s->seeds[k]);
                first = 0;
            }
            fputs("]", f.f);
        }
        fputs(",\n     \"final_hash\": {", f.f);
        for (size_t k = 0, first = 1; k < ns; k++) {
            if (state[p * ns + k] != TS_DONE) continue;
            fprintf(f.f, "%s\"%" PRIu64 "\": \"%s\"", first ? "" : ", ", s->seeds[k], hash[p * ns + k]);
            first = 0;
        }
        fputs("},\n     \"mean\": {", f.f);
        json_columns(f.f, cols, keep, n_cols, mean + p * HL_MANIFEST_MAX_SCALARS);
        fputs("},\n     \"stderr\": {", f.f);
        json_columns(f.f, cols, keep, n_cols, se + p * HL_MANIFEST_MAX_SCALARS);
        fputs("},\n     \"n\": {", f.f);
        for (int col = 0, first = 1; col < n_cols; col++) {
            if (!keep[col]) continue;
            fprintf(f.f, "%s\"%s\": %d", first ? "" : ", ", cols[col], cnt[p * HL_MANIFEST_MAX_SCALARS + (size_t)col]);
            first = 0;
        }
        fprintf(f.f, "}}%s\n", p + 1 < np ? "," : "");
    }
    fputs("  ]\n}\n", f.f);
    if (hl_atomic_close(&f, 0, msg, sizeof msg)) { rc = hl_fail(HL_EXIT_INPUT, "%s", msg); goto done; }

    printf("sweep %s: %zu points x %d seeds; summary in %s/summary.tsv and %s/summary.json\n",
           s->path, np, s->n_seeds, s->out, s->out);
    for (size_t p = 0; p < np; p++) {
        if (n_done[p] == s->n_seeds) continue;
        hl_sweep_task t;
        hl_sweep_task_get(s, p * ns, &t);
        fprintf(stderr, "vlayer-headless: point %s: %d of %d seeds complete", t.point_name,
                n_done[p], s->n_seeds);
        for (int l = 0; l < 2; l++) {
            int first = 1;
            for (size_t k = 0; k < ns; k++) {
                task_state st = (task_state)state[p * ns + k];
                if (st == TS_DONE || (st == TS_FAILED) != (l == 1)) continue;
                fprintf(stderr, "%s%" PRIu64, first ? (l ? "; failed seeds " : "; missing seeds ") : ", ",
                        s->seeds[k]);
                first = 0;
            }
        }
        fputc('\n', stderr);
    }
    if (incomplete) rc = HL_EXIT_INCOMPLETE;
done:
    free(state); free(hash); free(n_done); free(val); free(mean); free(se); free(cnt); free(xs);
    return rc;
}

int hl_sweep_main(hl_run *r)
{
    static sweep_ctx c; /* large: off the stack */
    static hl_args cl;  /* the command line, kept: a task's arguments replace r->a */
    cl = r->a;
    int rc = load(&c, &cl);
    if (!rc) {
        switch (cl.sweep_mode) {
        case HL_SWEEP_LIST: rc = cmd_list(&c); break;
        case HL_SWEEP_TASK: rc = cmd_task(&c, r); break;
        case HL_SWEEP_SLURM: rc = cmd_slurm(&c); break;
        case HL_SWEEP_AGGREGATE: rc = cmd_aggregate(&c); break;
        default: rc = hl_fail(HL_EXIT_INPUT, "--sweep needs one of --list, --task I, --slurm, --aggregate");
        }
    }
    free(c.preset_text);
    c.preset_text = NULL;
    return rc;
}
