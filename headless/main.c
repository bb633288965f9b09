/* main.c -- vlayer-headless: runs a scene in batch and writes its outputs.
 *
 *   vlayer-headless PRESET [--set k=v]... [--seed N] [--steps N|--cycles N|--duration S]
 *                   [--out DIR] [--threads N] [--resume FILE] [--replay FILE]
 *                   [--hash-every N] [--force] [--quiet]
 *
 * Everything is validated before the output directory is created, so bad
 * input (exit 2) leaves nothing behind. See README.md "Headless runs". */
#define _GNU_SOURCE
#include "headless.h"
#include "output.h"

#include <errno.h>
#include <getopt.h>
#include <inttypes.h>
#include <libgen.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define MAX_SETS 256
#define SCENE_TEXT_MAX 16384   /* bytes of INI text vl_preset_write may need */
#define THERMO_ROWS_TARGET 20  /* at least this many thermo rows in a short run */
#define CHUNK_STEPS 256        /* steps between checks for signals and progress */
#define PROGRESS_TTY_S 0.2     /* tty bar refresh [s] */
#define SKIN_HINT_STEPS 20     /* rebuilds more often than this many steps: suggest a larger skin */
#define SKIN_HINT_MIN_STEPS 2000 /* ... in a run at least this long */
#define PROGRESS_PLAIN_S 10.0  /* plain progress lines at most this often [s] ... */
#define PROGRESS_PLAIN_FRACTION 0.1 /* ... and at every tenth of the run */

static volatile sig_atomic_t g_stop; /* signal number that asked us to stop */

static void on_signal(int sig) { g_stop = sig; }

static int fail(int code, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    fputs("vlayer-headless: ", stderr);
    vfprintf(stderr, fmt, ap);
    fputc('\n', stderr);
    va_end(ap);
    return code;
}

static double now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

static void usage(FILE *f)
{
    fprintf(f,
            "usage: vlayer-headless PRESET [options]\n"
            "       vlayer-headless [PRESET] --replay FILE [options]\n"
            "\n"
            "Runs the scene of PRESET (an INI file, or a name in presets/) and writes its\n"
            "outputs into DIR: manifest.json, thermo.tsv, gr.tsv, vdist.tsv, msd.tsv,\n"
            "drag.tsv (those measured), final.xyz, checkpoint.bin; record.txt with\n"
            "--hash-every. The log goes to stdout, progress to stderr.\n"
            "\n"
            "options:\n"
            "  --set SECTION.KEY=VALUE  override one preset key (repeatable; later wins)\n"
            "  --seed N                 placement seed (overrides run.seed)\n"
            "  --steps N                run until step N (total, counted from step 0)\n"
            "  --cycles C               run for C drive periods (total)\n"
            "  --duration S             run for S seconds of simulated time (total)\n"
            "                           (one of the three; default: run.duration or run.cycles)\n"
            "  --out DIR                output directory (default runs/<preset>-<seed>/)\n"
            "  --threads N              worker threads (run.threads; same bits at any count)\n"
            "  --resume FILE            continue from a checkpoint.bin of the same scene\n"
            "  --replay FILE            re-run a recording (writes no files); exit 3 at the\n"
            "                           first hash that differs, naming the step\n"
            "  --hash-every N           write record.txt with the state hash every N steps\n"
            "  --force                  replace outputs that already exist in DIR\n"
            "  --quiet                  no progress on stderr\n"
            "  --help                   this text\n"
            "\n"
            "exit status: 0 ok, 2 bad input, 3 numerical failure or replay divergence,\n"
            "130 interrupted (SIGINT/SIGTERM; a checkpoint was written: continue with\n"
            "--resume DIR/checkpoint.bin and the same arguments).\n"
            "\n"
            "preset keys (SI units; suffixes mm um cm ms us Hz g/cm3 ... accepted):\n%s",
            vl_preset_keys());
}

/* ------------------------------------------------------------ arguments */

typedef struct args {
    const char *preset;
    const char *sets[MAX_SETS];
    int n_sets;
    int have_seed;
    uint64_t seed;
    int n_lengths;            /* how many of --steps/--cycles/--duration */
    uint64_t steps;
    double cycles, duration_s;
    const char *out;
    int threads;              /* 0: not given */
    const char *resume;
    const char *replay;
    uint64_t hash_every;
    int force, quiet;
} args;

static int parse_u64_arg(const char *opt, const char *v, uint64_t lo, uint64_t *out)
{
    char *end;
    errno = 0;
    if (!*v || *v == '-' || *v == '+') return fail(HL_EXIT_INPUT, "%s %s: not an unsigned integer", opt, v);
    unsigned long long x = strtoull(v, &end, 10);
    if (*end || errno == ERANGE) return fail(HL_EXIT_INPUT, "%s %s: not an unsigned integer", opt, v);
    if (x < lo) return fail(HL_EXIT_INPUT, "%s %s: must be >= %" PRIu64, opt, v, lo);
    *out = x;
    return 0;
}

static int parse_pos_real_arg(const char *opt, const char *v, double *out)
{
    char *end;
    double x = strtod(v, &end);
    if (end == v || *end || !isfinite(x) || x <= 0.0)
        return fail(HL_EXIT_INPUT, "%s %s: not a positive number", opt, v);
    *out = x;
    return 0;
}

static int parse_args(int argc, char **argv, args *a)
{
    enum { O_SET = 1000, O_SEED, O_STEPS, O_CYCLES, O_DURATION, O_OUT, O_THREADS, O_RESUME,
           O_REPLAY, O_HASH, O_FORCE, O_QUIET, O_HELP };
    static const struct option opts[] = {
        { "set", required_argument, 0, O_SET }, { "seed", required_argument, 0, O_SEED },
        { "steps", required_argument, 0, O_STEPS }, { "cycles", required_argument, 0, O_CYCLES },
        { "duration", required_argument, 0, O_DURATION }, { "out", required_argument, 0, O_OUT },
        { "threads", required_argument, 0, O_THREADS }, { "resume", required_argument, 0, O_RESUME },
        { "replay", required_argument, 0, O_REPLAY }, { "hash-every", required_argument, 0, O_HASH },
        { "force", no_argument, 0, O_FORCE }, { "quiet", no_argument, 0, O_QUIET },
        { "help", no_argument, 0, O_HELP }, { 0, 0, 0, 0 }
    };
    memset(a, 0, sizeof *a);
    opterr = 0;
    int c;
    uint64_t u;
    while ((c = getopt_long(argc, argv, ":h", opts, NULL)) != -1) {
        switch (c) {
        case O_SET:
            if (a->n_sets == MAX_SETS) return fail(HL_EXIT_INPUT, "--set: more than %d overrides", MAX_SETS);
            a->sets[a->n_sets++] = optarg;
            break;
        case O_SEED:
            if (parse_u64_arg("--seed", optarg, 0, &a->seed)) return HL_EXIT_INPUT;
            a->have_seed = 1;
            break;
        case O_STEPS:
            if (parse_u64_arg("--steps", optarg, 1, &a->steps)) return HL_EXIT_INPUT;
            a->n_lengths++;
            break;
        case O_CYCLES:
            if (parse_pos_real_arg("--cycles", optarg, &a->cycles)) return HL_EXIT_INPUT;
            a->n_lengths++;
            break;
        case O_DURATION:
            if (parse_pos_real_arg("--duration", optarg, &a->duration_s)) return HL_EXIT_INPUT;
            a->n_lengths++;
            break;
        case O_OUT: a->out = optarg; break;
        case O_THREADS:
            if (parse_u64_arg("--threads", optarg, 1, &u)) return HL_EXIT_INPUT;
            if (u > 1024) return fail(HL_EXIT_INPUT, "--threads %s: too many", optarg);
            a->threads = (int)u;
            break;
        case O_RESUME: a->resume = optarg; break;
        case O_REPLAY: a->replay = optarg; break;
        case O_HASH:
            if (parse_u64_arg("--hash-every", optarg, 1, &a->hash_every)) return HL_EXIT_INPUT;
            break;
        case O_FORCE: a->force = 1; break;
        case O_QUIET: a->quiet = 1; break;
        case 'h':
        case O_HELP: usage(stdout); exit(HL_EXIT_OK);
        case ':': return fail(HL_EXIT_INPUT, "option %s needs a value (see --help)", argv[optind - 1]);
        default: return fail(HL_EXIT_INPUT, "unknown option %s (see --help)", argv[optind - 1]);
        }
    }
    if (optind < argc) a->preset = argv[optind++];
    if (optind < argc) return fail(HL_EXIT_INPUT, "unexpected argument '%s' (one preset only)", argv[optind]);
    if (!a->preset && !a->replay) return fail(HL_EXIT_INPUT, "no preset given (see --help)");
    if (a->n_lengths > 1)
        return fail(HL_EXIT_INPUT, "conflicting run lengths: give one of --steps, --cycles, --duration");
    if (a->replay && (a->n_lengths || a->resume || a->hash_every || a->out || a->force))
        return fail(HL_EXIT_INPUT, "--replay takes its run length and hashes from the recording "
                    "and writes no files: no --steps/--cycles/--duration/--resume/--hash-every/"
                    "--out/--force with it");
    return 0;
}

/* ---------------------------------------------------------------- scene */

/* The preset path: as given, or presets/NAME.ini for a bare name. */
static char *read_preset(const char *name, char *path, size_t path_len, size_t *len, char *msg)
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
static int scene_error(const args *a, const char *path, const char *text, const char *why)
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
                return fail(HL_EXIT_INPUT, "--set %s: %s", v, why);
        }
        int line = key_line(text, section, key);
        if (line) return fail(HL_EXIT_INPUT, "%s:%d: %s", path, line, why);
    }
    return fail(HL_EXIT_INPUT, "%s: %s", path ? path : "scene", why);
}

/* Steps of the run: the command line's length, else the scene's. */
static int run_steps(const args *a, const vl_scene *s, uint64_t *steps)
{
    double dt = vl_scene_dt(s);
    double n;
    if (a->steps) n = (double)a->steps;
    else if (a->duration_s > 0.0) n = round(a->duration_s / dt);
    else if (a->cycles > 0.0 || s->duration_s <= 0.0) {
        double cyc = a->cycles > 0.0 ? a->cycles : s->cycles;
        if (s->frequency_Hz <= 0.0)
            return fail(HL_EXIT_INPUT, "a run length in cycles needs drive.frequency > 0: give --steps or --duration");
        n = round(cyc / (s->frequency_Hz * dt));
    } else n = round(s->duration_s / dt);
    if (!(n >= 1.0) || n > 1e18) return fail(HL_EXIT_INPUT, "run length of %g steps: allowed [1, 1e18]", n);
    *steps = (uint64_t)n;
    return 0;
}

/* First differing "key = value" between two scene texts, threads ignored. */
static void scene_diff(const char *a, size_t alen, const char *b, char *out, size_t out_len)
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

/* ------------------------------------------------------------- the run */

typedef struct run {
    args a;
    char preset_path[4096];
    char *preset_text;
    char preset_name[256];    /* base name without .ini */
    vl_scene scene;
    char scene_text[SCENE_TEXT_MAX];
    size_t scene_len;
    uint64_t target;          /* last step */
    uint64_t thermo_every;    /* [steps] */
    vl_world *w;
    void *mem;
    void *snap;               /* snapshot scratch */
    char out_dir[4096];
    hl_text thermo;           /* thermo rows so far (also kept in checkpoints) */
    hl_text record;           /* record.txt (--hash-every) */
    uint64_t start_step;
    uint64_t start_rebuilds; /* the neighbour list's, when this process began */
    const char *resumed_from;
} run;

static int alloc_world(run *r)
{
    size_t bytes = vl_world_size(&r->scene);
    if (!bytes) return fail(HL_EXIT_INPUT, "the scene is invalid");
    size_t rounded = (bytes + VL_WORLD_ALIGN - 1) / VL_WORLD_ALIGN * VL_WORLD_ALIGN;
    r->mem = aligned_alloc(VL_WORLD_ALIGN, rounded);
    if (!r->mem) return fail(HL_EXIT_INPUT, "cannot allocate %zu bytes for the world", bytes);
    vl_status st;
    r->w = vl_world_init(r->mem, rounded, &r->scene, &st);
    if (!r->w) return fail(HL_EXIT_INPUT, "%s: %s", r->preset_path, st.message);
    r->snap = malloc(vl_world_snapshot_size(r->w));
    if (!r->snap) return fail(HL_EXIT_INPUT, "cannot allocate the snapshot buffer");
    return 0;
}

static int load_checkpoint(run *r)
{
    char msg[HL_MSG_LEN];
    size_t len;
    /* a checkpoint is the world block plus texts: bound it by the block */
    size_t max = vl_world_snapshot_size(r->w) + 64u * SCENE_TEXT_MAX + (size_t)(1u << 30);
    unsigned char *buf = (unsigned char *)hl_read_file(r->a.resume, max, 0, &len, msg, sizeof msg);
    if (!buf) return fail(HL_EXIT_INPUT, "--resume: %s", msg);
    hl_ckpt ck;
    vl_code c = hl_ckpt_parse(buf, len, &ck, msg, sizeof msg);
    if (c != VL_OK) {
        free(buf);
        return fail(HL_EXIT_INPUT, "--resume %s refused: %s", r->a.resume, msg);
    }
    if (ck.h.scene_hash != vl_scene_hash(&r->scene)) {
        char diff[HL_MSG_LEN];
        scene_diff(ck.scene_text, ck.h.scene_len, r->scene_text, diff, sizeof diff);
        free(buf);
        return fail(HL_EXIT_INPUT, "--resume %s refused: the checkpoint is of another scene "
                    "(scene hash %016" PRIx64 ", this scene %016" PRIx64 "): %s", r->a.resume,
                    ck.h.scene_hash, vl_scene_hash(&r->scene), diff);
    }
    vl_status st;
    if (vl_world_restore(r->w, ck.snapshot, ck.h.snapshot_len, &st) != VL_OK) {
        free(buf);
        return fail(HL_EXIT_INPUT, "--resume %s refused: %s", r->a.resume, st.message);
    }
    if (vl_world_hash(r->w) != ck.h.world_hash) {
        free(buf);
        return fail(HL_EXIT_INPUT, "--resume %s refused: restored state hashes to %016" PRIx64
                    ", the checkpoint says %016" PRIx64, r->a.resume, vl_world_hash(r->w),
                    ck.h.world_hash);
    }
    if (vl_world_steps(r->w) > r->target) {
        free(buf);
        return fail(HL_EXIT_INPUT, "--resume %s: the checkpoint is at step %" PRIu64
                    ", beyond the requested last step %" PRIu64, r->a.resume,
                    vl_world_steps(r->w), r->target);
    }
    hl_text_add(&r->thermo, ck.thermo_text, ck.h.thermo_len);
    free(buf);
    r->resumed_from = r->a.resume;
    return 0;
}

/* Output directory checks, before anything is created. */
static int check_out_dir(run *r)
{
    if (r->a.out) snprintf(r->out_dir, sizeof r->out_dir, "%s", r->a.out);
    else snprintf(r->out_dir, sizeof r->out_dir, "runs/%s-%" PRIu64, r->preset_name, r->scene.seed);
    size_t n = strlen(r->out_dir);
    while (n > 1 && r->out_dir[n - 1] == '/') r->out_dir[--n] = '\0';
    struct stat st;
    if (stat(r->out_dir, &st) == 0) {
        if (!S_ISDIR(st.st_mode)) return fail(HL_EXIT_INPUT, "--out %s: exists and is not a directory", r->out_dir);
        if (access(r->out_dir, W_OK | X_OK) != 0)
            return fail(HL_EXIT_INPUT, "--out %s: directory not writable: %s", r->out_dir, strerror(errno));
        if (!r->a.force) {
            const char *clash = hl_outputs_existing(r->out_dir, r->a.resume);
            if (clash)
                return fail(HL_EXIT_INPUT, "%s/%s exists: not overwritten without --force", r->out_dir, clash);
        }
        return 0;
    }
    /* the nearest existing ancestor must be a writable directory */
    char parent[4096];
    snprintf(parent, sizeof parent, "%s", r->out_dir);
    for (;;) {
        char *slash = strrchr(parent, '/');
        if (!slash) { snprintf(parent, sizeof parent, "."); break; }
        if (slash == parent) { parent[1] = '\0'; break; }
        *slash = '\0';
        if (stat(parent, &st) == 0) break;
    }
    if (stat(parent, &st) != 0 || !S_ISDIR(st.st_mode))
        return fail(HL_EXIT_INPUT, "--out %s: cannot be created: %s is not a directory", r->out_dir, parent);
    if (access(parent, W_OK | X_OK) != 0)
        return fail(HL_EXIT_INPUT, "--out %s: cannot be created in %s: %s", r->out_dir, parent, strerror(errno));
    return 0;
}

static int make_dirs(const char *dir)
{
    char p[4096];
    snprintf(p, sizeof p, "%s", dir);
    for (char *s = p + 1; *s; s++) {
        if (*s != '/') continue;
        *s = '\0';
        if (mkdir(p, 0777) != 0 && errno != EEXIST) return -1;
        *s = '/';
    }
    if (mkdir(p, 0777) != 0 && errno != EEXIST) return -1;
    return 0;
}

static int write_checkpoint(run *r, char *msg, size_t msg_len)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/checkpoint.bin", r->out_dir);
    hl_atomic f;
    if (hl_atomic_open(&f, path, msg, msg_len)) return -1;
    int bad = hl_ckpt_write(f.f, r->w, r->target, r->scene_text, r->scene_len, r->thermo.buf,
                            r->thermo.len, r->snap);
    return hl_atomic_close(&f, bad, msg, msg_len);
}

static void progress(const run *r, double t0, int final)
{
    static double last;
    static uint64_t last_plain_step;
    if (r->a.quiet) return;
    double now = now_s();
    uint64_t n = vl_world_steps(r->w);
    double frac = r->target ? (double)n / (double)r->target : 1.0;
    double done = (double)(n - r->start_step), left = (double)(r->target - n);
    double el = now - t0;
    double eta = done > 0.0 ? el * left / done : NAN;
    if (isatty(STDERR_FILENO)) {
        if (!final && now - last < PROGRESS_TTY_S) return;
        last = now;
        const int width = 30;
        int fill = (int)(frac * width);
        char bar[64];
        for (int i = 0; i < width; i++) bar[i] = i < fill ? '#' : '.';
        bar[width] = '\0';
        fprintf(stderr, "\r[%s] %5.1f%% step %" PRIu64 "/%" PRIu64 "  ETA %5.0f s ", bar,
                100.0 * frac, n, r->target, isfinite(eta) ? eta : 0.0);
        if (final) fputc('\n', stderr);
    } else {
        uint64_t tenth = (uint64_t)(PROGRESS_PLAIN_FRACTION * (double)r->target);
        if (!final && now - last < PROGRESS_PLAIN_S && n - last_plain_step < (tenth ? tenth : 1))
            return;
        last = now;
        last_plain_step = n;
        fprintf(stderr, "progress: step %" PRIu64 "/%" PRIu64 " (%.1f%%), elapsed %.1f s, ETA %.1f s\n",
                n, r->target, 100.0 * frac, el, isfinite(eta) ? eta : 0.0);
    }
    fflush(stderr);
}

static void record_event(run *r, vl_record_kind kind)
{
    vl_record_event e = { .kind = kind, .step = vl_world_steps(r->w), .hash = vl_world_hash(r->w) };
    char line[256];
    size_t n = vl_record_write_event(&e, line, sizeof line);
    hl_text_add(&r->record, line, n);
}

static size_t g_printed; /* thermo bytes already on stdout */

/* Steps to the target in chunks; thermo rows and hashes at their steps. */
static int step_loop(run *r, double *loop_s)
{
    double t0 = now_s();
    vl_code c = VL_OK;
    while (vl_world_steps(r->w) < r->target) {
        uint64_t n = vl_world_steps(r->w);
        uint64_t next = r->target;
        uint64_t nt = (n / r->thermo_every + 1) * r->thermo_every;
        if (nt < next) next = nt;
        if (r->a.hash_every) {
            uint64_t nh = (n / r->a.hash_every + 1) * r->a.hash_every;
            if (nh < next) next = nh;
        }
        if (next - n > CHUNK_STEPS) next = n + CHUNK_STEPS;
        c = vl_world_step(r->w, next - n);
        if (c != VL_OK) break;
        n = vl_world_steps(r->w);
        if (n % r->thermo_every == 0 || n == r->target) {
            hl_thermo_row(&r->thermo, r->w);
            /* the log shows rows as they are made */
            fwrite(r->thermo.buf + g_printed, 1, r->thermo.len - g_printed, stdout);
            fflush(stdout);
            g_printed = r->thermo.len;
        }
        if (r->a.hash_every && n % r->a.hash_every == 0) record_event(r, VL_RECORD_HASH);
        progress(r, t0, 0);
        if (g_stop) break;
    }
    *loop_s = now_s() - t0;
    if (c != VL_OK) return HL_EXIT_NUMERIC;
    if (g_stop) return HL_EXIT_INTERRUPT;
    progress(r, t0, 1);
    return 0;
}

static void log_header(const run *r)
{
    const vl_scene *s = &r->scene;
    double dt = vl_scene_dt(s);
    int64_t nl = vl_scene_count(s, 0), ns = s->n_species > 1 ? vl_scene_count(s, 1) : 0;
    printf("vlayer-headless %s (layout %u, %s)\n", vl_version(), VL_LAYOUT_VERSION, hl_build_info());
    printf("preset %s%s", r->preset_path, r->a.n_sets ? " with" : "");
    for (int i = 0; i < r->a.n_sets; i++) printf(" --set %s", r->a.sets[i]);
    printf("\nseed %" PRIu64 "\n", s->seed);
    double tc_min = INFINITY; /* the shortest contact of any pair type [s] */
    for (int a = 0; a < s->n_species; a++)
        for (int b = -1; b < s->n_species; b++)
            tc_min = fmin(tc_min, vl_scene_contact_law(s, a, b).t_c_s);
    printf("dt %.17g s (shortest contact time / %.4g)\n", dt, tc_min / dt);
    printf("spheres %" PRId64 ": %" PRId64 " large, %" PRId64 " small; box %g x %g m, gap %g m\n",
           nl + ns, nl, ns, s->lx_m, s->ly_m, s->gap_m);
    printf("drive %g Hz, Gamma %g; contacts %s, mu %g / %g (wall)\n", s->frequency_Hz, s->gamma,
           s->tangential == VL_TANGENTIAL_HISTORY ? "history" : "coulomb", s->friction, s->friction_wall);
    printf("run to step %" PRIu64 " (%.6g s, %.6g cycles) from step %" PRIu64 ", thermo every %" PRIu64
           " steps, %d thread%s\n", r->target, (double)r->target * dt,
           (double)r->target * dt * s->frequency_Hz, r->start_step, r->thermo_every, s->threads,
           s->threads == 1 ? "" : "s");
    printf("output %s\n", r->out_dir);
    if (r->resumed_from) printf("resumed from %s at step %" PRIu64 "\n", r->resumed_from, r->start_step);
    fputs(hl_thermo_columns(), stdout);
    /* rows so far (a resumed run's): the log shows the whole run */
    fwrite(r->thermo.buf, 1, r->thermo.len, stdout);
    fflush(stdout);
}

static int run_main(run *r)
{
    char msg[HL_MSG_LEN];
    size_t len;
    r->preset_text = read_preset(r->a.preset, r->preset_path, sizeof r->preset_path, &len, msg);
    if (!r->preset_text) return fail(HL_EXIT_INPUT, "preset: %s", msg);
    /* preset name for the default output directory */
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s", r->preset_path);
    snprintf(r->preset_name, sizeof r->preset_name, "%s", basename(tmp));
    char *dot = strstr(r->preset_name, ".ini");
    if (dot && dot[4] == '\0') *dot = '\0';

    r->scene = vl_scene_default();
    if (vl_preset_apply(&r->scene, r->preset_text, r->preset_path, msg, sizeof msg) != VL_OK)
        return fail(HL_EXIT_INPUT, "%s", msg);
    for (int i = 0; i < r->a.n_sets; i++)
        if (vl_preset_set(&r->scene, r->a.sets[i], msg, sizeof msg) != VL_OK)
            return fail(HL_EXIT_INPUT, "%s", msg);
    if (r->a.have_seed) r->scene.seed = r->a.seed;
    if (r->a.threads) r->scene.threads = r->a.threads;
    if (vl_scene_check(&r->scene, msg, sizeof msg) != VL_OK)
        return scene_error(&r->a, r->preset_path, r->preset_text, msg);
    r->scene_len = vl_preset_write(&r->scene, r->scene_text, sizeof r->scene_text);
    if (r->scene_len >= sizeof r->scene_text) return fail(HL_EXIT_INPUT, "scene text too long");
    if (run_steps(&r->a, &r->scene, &r->target)) return HL_EXIT_INPUT;
    double dt = vl_scene_dt(&r->scene);
    uint64_t per_cycle = r->scene.frequency_Hz > 0.0
                             ? (uint64_t)fmax(1.0, round(1.0 / (r->scene.frequency_Hz * dt)))
                             : r->target;
    r->thermo_every = per_cycle;
    if (r->target / THERMO_ROWS_TARGET < r->thermo_every)
        r->thermo_every = r->target / THERMO_ROWS_TARGET ? r->target / THERMO_ROWS_TARGET : 1;

    int rc = alloc_world(r);
    if (rc) return rc;
    if (r->a.resume) {
        rc = load_checkpoint(r);
        if (rc) return rc;
    } else {
        hl_thermo_row(&r->thermo, r->w);
    }
    r->start_step = vl_world_steps(r->w);
    r->start_rebuilds = vl_world_counters(r->w).rebuilds;
    if (r->a.hash_every) {
        char head[SCENE_TEXT_MAX + 512];
        size_t n = vl_record_write_header(&r->scene, r->a.hash_every, head, sizeof head);
        hl_text_add(&r->record, head, n);
        if (r->start_step % r->a.hash_every == 0) record_event(r, VL_RECORD_HASH);
    }
    rc = check_out_dir(r);
    if (rc) return rc;
    /* everything is valid: from here on, files may appear */
    if (make_dirs(r->out_dir) != 0)
        return fail(HL_EXIT_INPUT, "--out %s: cannot create: %s", r->out_dir, strerror(errno));

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    log_header(r);
    g_printed = r->thermo.len;
    double loop_s = 0.0;
    double wall0 = now_s();
    rc = step_loop(r, &loop_s);
    double wall = now_s() - wall0;
    if (rc == HL_EXIT_INTERRUPT) {
        if (write_checkpoint(r, msg, sizeof msg) != 0)
            return fail(HL_EXIT_INTERRUPT, "interrupted by signal %d; %s", (int)g_stop, msg);
        fprintf(stderr, "\nvlayer-headless: interrupted by signal %d at step %" PRIu64
                ": checkpoint written to %s/checkpoint.bin; continue with the same arguments and "
                "--resume %s/checkpoint.bin\n", (int)g_stop, vl_world_steps(r->w), r->out_dir, r->out_dir);
        return HL_EXIT_INTERRUPT;
    }
    uint64_t done = vl_world_steps(r->w) - r->start_step;
    size_t np = vl_world_particles(r->w).n;
    double rate = loop_s > 0.0 ? (double)done * (double)np / loop_s : 0.0;
    printf("Loop time of %.6g on %d threads for %" PRIu64 " steps with %zu atoms\n", loop_s,
           r->scene.threads, done, np);
    printf("final_hash %016" PRIx64 "\n", vl_world_hash(r->w));
    printf("particle_steps_per_s %.4g\n", rate);
    const uint64_t rebuilds = vl_world_counters(r->w).rebuilds - r->start_rebuilds;
    printf("neighbour_rebuilds %" PRIu64 "\n", rebuilds);
    fflush(stdout);
    if (done >= SKIN_HINT_MIN_STEPS && (double)done < SKIN_HINT_STEPS * (double)rebuilds)
        fprintf(stderr, "vlayer-headless: note: the neighbour list was rebuilt every %.1f steps "
                "(numerics.skin = %g m); a larger skin tests more pairs per step but rebuilds less "
                "often and may run faster (same physics, other bits)\n",
                (double)done / (double)rebuilds, vl_scene_skin(&r->scene));

    const vl_status *st = vl_world_status(r->w);
    hl_result res = { .preset_path = r->preset_path, .sets = r->a.sets, .n_sets = r->a.n_sets,
                      .scene_text = r->scene_text, .out_dir = r->out_dir, .wall_s = wall,
                      .loop_s = loop_s, .steps_done = done, .rebuilds = rebuilds, .rate = rate,
                      .resumed_from = r->resumed_from, .status = st };
    if (r->a.hash_every) record_event(r, VL_RECORD_END);
    if (hl_write_outputs(r->w, &res, &r->thermo, r->a.hash_every ? &r->record : NULL, msg, sizeof msg))
        return fail(HL_EXIT_INPUT, "%s", msg);
    if (write_checkpoint(r, msg, sizeof msg) != 0) return fail(HL_EXIT_INPUT, "%s", msg);
    if (rc == HL_EXIT_NUMERIC)
        return fail(HL_EXIT_NUMERIC, "%s at step %" PRIu64 ": %s (outputs of the last good step "
                    "are in %s)", vl_code_name(st->code), st->step, st->message, r->out_dir);
    return 0;
}

/* ------------------------------------------------------------- replay */

/* A preset and overrides given with --replay must describe the recorded scene. */
static int replay_check_scene(run *r)
{
    char msg[HL_MSG_LEN];
    vl_scene mine = vl_scene_default();
    size_t plen;
    char path[4096];
    char *pt = r->a.preset ? read_preset(r->a.preset, path, sizeof path, &plen, msg) : NULL;
    if (r->a.preset && !pt) return fail(HL_EXIT_INPUT, "preset: %s", msg);
    int rc = 0;
    if (pt && vl_preset_apply(&mine, pt, path, msg, sizeof msg) != VL_OK)
        rc = fail(HL_EXIT_INPUT, "%s", msg);
    free(pt);
    if (rc) return rc;
    if (!r->a.preset) mine = r->scene;
    for (int i = 0; i < r->a.n_sets; i++)
        if (vl_preset_set(&mine, r->a.sets[i], msg, sizeof msg) != VL_OK)
            return fail(HL_EXIT_INPUT, "%s", msg);
    if (r->a.have_seed) mine.seed = r->a.seed;
    if (vl_scene_hash(&mine) != vl_scene_hash(&r->scene))
        return fail(HL_EXIT_INPUT, "--replay %s: the recording is of another scene than the "
                    "preset and overrides given (scene hash %016" PRIx64 " vs %016" PRIx64 ")",
                    r->a.replay, vl_scene_hash(&r->scene), vl_scene_hash(&mine));
    return 0;
}

static int replay_text(run *r, char *text);

static int replay_main(run *r)
{
    char msg[HL_MSG_LEN];
    size_t len;
    char *text = hl_read_file(r->a.replay, (size_t)1 << 30, 1, &len, msg, sizeof msg);
    if (!text) return fail(HL_EXIT_INPUT, "--replay: %s", msg);
    int rc = replay_text(r, text);
    free(text);
    return rc;
}

static int replay_text(run *r, char *text)
{
    char msg[HL_MSG_LEN];
    vl_record_reader rd;
    vl_code c = vl_record_open(&rd, text, r->a.replay, &r->scene, msg, sizeof msg);
    if (c != VL_OK) return fail(HL_EXIT_INPUT, "--replay refused: %s", msg);
    snprintf(r->preset_path, sizeof r->preset_path, "%s", r->a.replay);
    if (r->a.preset || r->a.n_sets || r->a.have_seed) {
        int rc0 = replay_check_scene(r);
        if (rc0) return rc0;
    }
    if (r->a.threads) r->scene.threads = r->a.threads;
    int rc = alloc_world(r);
    if (rc) return rc;
    printf("vlayer-headless %s (layout %u, %s)\n", vl_version(), VL_LAYOUT_VERSION, hl_build_info());
    printf("replay %s\nseed %" PRIu64 "\ndt %.17g s\n", r->a.replay, r->scene.seed, vl_world_dt(r->w));
    uint64_t checked = 0;
    double t0 = now_s();
    uint64_t stepped = 0;
    for (;;) {
        vl_record_event e;
        if (vl_record_next(&rd, &e, msg, sizeof msg) != VL_OK) return fail(HL_EXIT_INPUT, "--replay: %s", msg);
        if (e.step > vl_world_steps(r->w)) {
            uint64_t n = e.step - vl_world_steps(r->w);
            vl_code sc = vl_world_step(r->w, n);
            stepped += n;
            if (sc != VL_OK) {
                const vl_status *st = vl_world_status(r->w);
                return fail(HL_EXIT_NUMERIC, "replay: %s at step %" PRIu64 ": %s", vl_code_name(sc),
                            st->step, st->message);
            }
        } else if (e.step < vl_world_steps(r->w)) {
            return fail(HL_EXIT_INPUT, "--replay %s:%d: event at step %" PRIu64 " but the world is at step %" PRIu64,
                        r->a.replay, rd.line, e.step, vl_world_steps(r->w));
        }
        if (e.kind == VL_RECORD_PARAM) {
            if (vl_world_set_param(r->w, e.param, e.value) != VL_OK)
                return fail(HL_EXIT_INPUT, "--replay %s:%d: %s = %.17g refused by the core",
                            r->a.replay, rd.line, vl_param_name(e.param), e.value);
        } else if (e.kind == VL_RECORD_RESET) {
            vl_status st;
            r->w = vl_world_init(r->mem, vl_world_size(&r->scene), &r->scene, &st);
            if (!r->w) return fail(HL_EXIT_INPUT, "--replay: reset failed: %s", st.message);
        } else if (e.kind == VL_RECORD_CLEAR) {
            vl_obs_reset(r->w);
        } else {
            uint64_t h = vl_world_hash(r->w);
            checked++;
            if (h != e.hash) {
                fail(HL_EXIT_NUMERIC, "replay diverged at step %" PRIu64 " (%s:%d): recorded hash %016"
                     PRIx64 ", replayed %016" PRIx64, e.step, r->a.replay, rd.line, e.hash, h);
                return HL_EXIT_NUMERIC;
            }
            if (e.kind == VL_RECORD_END) break;
        }
    }
    double el = now_s() - t0;
    printf("Loop time of %.6g on %d threads for %" PRIu64 " steps with %zu atoms\n", el,
           r->scene.threads, stepped, vl_world_particles(r->w).n);
    printf("replay matched %" PRIu64 " hashes up to step %" PRIu64 "\n", checked, vl_world_steps(r->w));
    printf("final_hash %016" PRIx64 "\n", vl_world_hash(r->w));
    return 0;
}

int main(int argc, char **argv)
{
    static run r; /* large: keep it off the stack */
    int rc = parse_args(argc, argv, &r.a);
    if (rc) return rc;
    rc = r.a.replay ? replay_main(&r) : run_main(&r);
    if (r.w) vl_world_destroy(r.w);
    free(r.mem);
    free(r.snap);
    free(r.preset_text);
    hl_text_free(&r.thermo);
    hl_text_free(&r.record);
    return rc;
}
