/* main.c -- `vlayer`, the terminal front end: command line, the model (the
 * world and its pacing), the frame loop, terminal care.
 *
 *   vlayer [PRESET] [--set section.key=value]... [--seed N] [--record FILE]
 *          [--max-frames N] [--no-color]
 *
 * Pacing: at most TUI_FRAME_RATE_HZ redraws per second. Between two frames
 * the core runs the steps the speed setting asks for; at the "max" setting it
 * runs until the frame is due. The simulation never waits for input: keys
 * are read with a timeout that ends when the next frame is due. */
#define _GNU_SOURCE
#include "tui.h"
#include "../front/front.h" /* the set-up both fronts share */

#include <curses.h>
#include <errno.h>
#include <gsl/gsl_errno.h>
#include <langinfo.h>
#include <locale.h>
#include <math.h>
#include <signal.h>
#include <stdarg.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#define DEFAULT_PRESET "default" /* found like any preset name (front/files.c) */
#define EXIT_BAD_INPUT 2
#define EXIT_NUMERIC 3
#define EXIT_SIGNAL_BASE 128       /* shell convention: 128 + signal number */
#define FRAME_MARGIN_S 0.001       /* slack left for input at the end of a frame [s] */
#define INITIAL_CHUNK_STEPS 10     /* first chunk at "max" speed, before a rate is known */
#define MAX_OVERRIDES 256

static volatile sig_atomic_t g_stop;  /* a termination signal arrived */
static bool g_curses_on;

/* ------------------------------------------------------------- utilities */

double tui_now(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}

void tui_note(tui_app *a, const char *fmt, ...)
{
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(a->note, sizeof a->note, fmt, ap);
    va_end(ap);
    a->note_until = tui_now() + TUI_NOTE_S;
}

static void curses_off(void)
{
    if (g_curses_on) {
        endwin();
        g_curses_on = false;
    }
}

static void on_stop_signal(int sig) { g_stop = sig; }

/* A crash: give the terminal back first, then die of the same signal. */
static void on_fatal_signal(int sig)
{
    if (g_curses_on) endwin();
    signal(sig, SIG_DFL);
    raise(sig);
}

static void install_signals(void)
{
    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);
    sigaction(SIGHUP, &sa, NULL);
    sa.sa_handler = on_fatal_signal;
    sa.sa_flags = (int)SA_RESETHAND;
    sigaction(SIGSEGV, &sa, NULL);
    sigaction(SIGBUS, &sa, NULL);
    sigaction(SIGFPE, &sa, NULL);
    sigaction(SIGABRT, &sa, NULL);
}

/* ------------------------------------------------------------- the model */

static int world_open(tui_app *a)
{
    char msg[VL_MSG_LEN];
    if (vl_scene_check(&a->scene, msg, sizeof msg) != VL_OK) {
        snprintf(a->fail_msg, sizeof a->fail_msg, "scene: %s", msg);
        return EXIT_BAD_INPUT;
    }
    size_t bytes = vl_world_size(&a->scene);
    size_t rounded = (bytes + VL_WORLD_ALIGN - 1) / VL_WORLD_ALIGN * VL_WORLD_ALIGN;
    if (rounded > a->mem_bytes) {
        free(a->mem);
        a->mem = aligned_alloc(VL_WORLD_ALIGN, rounded);
        a->mem_bytes = a->mem ? rounded : 0;
        if (!a->mem) {
            snprintf(a->fail_msg, sizeof a->fail_msg, "out of memory (%zu bytes)", rounded);
            return EXIT_BAD_INPUT;
        }
    }
    vl_status st;
    a->w = vl_world_init(a->mem, a->mem_bytes, &a->scene, &st);
    if (!a->w) {
        snprintf(a->fail_msg, sizeof a->fail_msg, "%s: %s", vl_code_name(st.code), st.message);
        return EXIT_BAD_INPUT;
    }
    a->failed = false;
    a->n_changes = 0;
    a->changes_lost = false;
    a->trace_n = 0;
    return 0;
}

int tui_reset(tui_app *a, uint64_t seed)
{
    /* a recording is of one seed: this one's ends here, the new seed's
       goes on in a file of its own */
    const bool recording = a->record != NULL;
    if (recording) tui_record_toggle(a);
    vl_world_destroy(a->w);
    a->w = NULL;
    a->scene.seed = seed;
    int rc = world_open(a);
    if (rc) {
        /* keep a world to draw: the previous seed always placed */
        a->scene.seed = seed - 1;
        char keep[sizeof a->fail_msg];
        memcpy(keep, a->fail_msg, sizeof keep);
        if (world_open(a) == 0) {
            a->failed = true;
            memcpy(a->fail_msg, keep, sizeof keep);
        }
        return rc;
    }
    tui_note(a, "reset with seed %llu", (unsigned long long)seed);
    if (recording) {
        tui_record_toggle(a);
        if (a->record)
            tui_note(a, "reset with seed %llu, recording to %s", (unsigned long long)seed,
                     a->record_open_path);
    }
    return 0;
}

void tui_change_param(tui_app *a, vl_param p, double value)
{
    if (a->failed) return;
    /* round to the key's step so repeated presses give clean numbers */
    double q = p == VL_PARAM_GAMMA ? TUI_GAMMA_STEP : TUI_FREQUENCY_STEP_HZ;
    value = round(value / q) * q;
    if (vl_world_set_param(a->w, p, value) != VL_OK) {
        tui_note(a, "%s = %g refused by the core", vl_param_name(p), value);
        return;
    }
    tui_record_param(a, p, value);
    tui_note(a, "%s = %g from step %llu", vl_param_name(p), value,
             (unsigned long long)vl_world_steps(a->w));
}

void tui_clear_stats(tui_app *a)
{
    tui_obs_reset(a);
    tui_record_clear(a); /* the hash covers the accumulators: a replay must clear too */
    tui_note(a, "statistics cleared at t = %.3f s", vl_world_time(a->w));
}

void tui_snapshot(tui_app *a)
{
    char path[128];
    snprintf(path, sizeof path, "vlayer-%llu-%llu.xyz", (unsigned long long)a->scene.seed,
             (unsigned long long)vl_world_steps(a->w));
    int err = tui_write_xyz(a->w, path);
    if (err) tui_note(a, "snapshot %s: %s", path, strerror(err));
    else tui_note(a, "wrote %s", path);
}

/* Runs n steps; a health failure stops the run and is shown, not fatal. */
static void advance(tui_app *a, uint64_t n)
{
    if (!n || a->failed) return;
    vl_code c = tui_record_step(a, n);
    if (c != VL_OK) {
        const vl_status *st = vl_world_status(a->w);
        a->failed = true;
        a->paused = true;
        /* the core's message names the code, the step, the particle and the quantity */
        if (st->message[0]) snprintf(a->fail_msg, sizeof a->fail_msg, "%s", st->message);
        else snprintf(a->fail_msg, sizeof a->fail_msg, "%s at step %llu", vl_code_name(c),
                      (unsigned long long)st->step);
    }
}

/* One frame's worth of stepping; returns the steps run. */
static uint64_t run_frame(tui_app *a, double frame_start, double *step_rate)
{
    uint64_t before = vl_world_steps(a->w);
    uint64_t sp = tui_speeds[a->speed];
    if (sp != TUI_SPEED_MAX) {
        advance(a, sp);
    } else {
        double deadline = frame_start + 1.0 / TUI_FRAME_RATE_HZ - a->draw_s - FRAME_MARGIN_S;
        do {
            uint64_t chunk = *step_rate > 0.0 ? (uint64_t)(*step_rate * TUI_MAX_CHUNK_S) : 0;
            if (chunk < 1) chunk = INITIAL_CHUNK_STEPS;
            double t0 = tui_now();
            advance(a, chunk);
            double t1 = tui_now();
            if (t1 > t0) *step_rate = 0.8 * *step_rate + 0.2 * (double)chunk / (t1 - t0);
            if (t1 >= deadline) break;
        } while (!a->failed);
    }
    return vl_world_steps(a->w) - before;
}

/* ----------------------------------------------------------- command line */

static void usage(FILE *f)
{
    fprintf(f,
            "usage: vlayer [PRESET] [--set section.key=value]... [--seed N] [--record FILE]\n"
            "              [--max-frames N] [--no-color]\n"
            "Watch a vibrated bi-disperse granular layer live. PRESET is a file, or a name\n"
            "looked for in ./presets, $VLAYER_DATA/presets and %s/presets\n"
            "(.ini may be left out); it defaults to %s.\n"
            "  --set k=v       override one preset key (repeatable), e.g. --set drive.gamma=4\n"
            "  --seed N        placement seed (overrides [run] seed)\n"
            "  --record FILE   write a replay file for vlayer-headless --replay\n"
            "  --max-frames N  exit (status 0) after N frames, for scripts\n"
            "  --no-color      monochrome (also when NO_COLOR is set)\n"
            "Press ? inside for the keys.\n",
            vl_front_datadir(), DEFAULT_PRESET);
}

static bool parse_u64(const char *s, uint64_t *out)
{
    if (!s || !*s || *s == '-') return false;
    char *end;
    errno = 0;
    unsigned long long v = strtoull(s, &end, 10);
    if (errno || *end) return false;
    *out = v;
    return true;
}

typedef struct cli {
    const char *preset;
    const char *overrides[MAX_OVERRIDES];
    int n_overrides;
    bool have_seed;
    uint64_t seed;
    const char *record;
    uint64_t max_frames;
    bool no_color;
} cli;

static int parse_cli(int argc, char **argv, cli *c)
{
    memset(c, 0, sizeof *c);
    for (int i = 1; i < argc; i++) {
        const char *s = argv[i];
        const char *val = i + 1 < argc ? argv[i + 1] : NULL;
        if (!strcmp(s, "--help") || !strcmp(s, "-h")) {
            usage(stdout);
            exit(0);
        } else if (!strcmp(s, "--no-color")) {
            c->no_color = true;
        } else if (!strcmp(s, "--set") || !strncmp(s, "--set=", 6)) {
            const char *v = s[5] == '=' ? s + 6 : (i++, val);
            if (!v) return fprintf(stderr, "vlayer: --set needs section.key=value\n"), -1;
            if (c->n_overrides == MAX_OVERRIDES) return fprintf(stderr, "vlayer: too many --set\n"), -1;
            c->overrides[c->n_overrides++] = v;
        } else if (!strcmp(s, "--seed")) {
            i++;
            if (!parse_u64(val, &c->seed))
                return fprintf(stderr, "vlayer: --seed needs a non-negative integer, got '%s'\n",
                               val ? val : ""), -1;
            c->have_seed = true;
        } else if (!strcmp(s, "--record")) {
            i++;
            if (!val) return fprintf(stderr, "vlayer: --record needs a file name\n"), -1;
            c->record = val;
        } else if (!strcmp(s, "--max-frames")) {
            i++;
            if (!parse_u64(val, &c->max_frames) || c->max_frames == 0)
                return fprintf(stderr, "vlayer: --max-frames needs a positive integer, got '%s'\n",
                               val ? val : ""), -1;
        } else if (s[0] == '-' && s[1]) {
            return fprintf(stderr, "vlayer: unknown option '%s' (see --help)\n", s), -1;
        } else if (!c->preset) {
            c->preset = s;
        } else {
            return fprintf(stderr, "vlayer: more than one preset ('%s', '%s')\n", c->preset, s), -1;
        }
    }
    if (!c->preset) c->preset = DEFAULT_PRESET;
    return 0;
}

/* The scene: the set-up both fronts share (front/: the preset found by name,
 * defaults, the preset text, --set, --seed, the check). */
static int build_scene(const cli *c, vl_scene *s, char *path, size_t path_len)
{
    char msg[VL_MSG_LEN * 4];
    vl_setup u = { .sets = c->overrides, .n_sets = c->n_overrides, .have_seed = c->have_seed,
                   .seed = c->seed };
    if (vl_front_scene(s, c->preset, &u, path, path_len, NULL, msg, sizeof msg) != VL_OK) {
        fprintf(stderr, "vlayer: %s\n", msg);
        return EXIT_BAD_INPUT;
    }
    return 0;
}

/* ---------------------------------------------------------------- the loop */

static void handle_key(tui_app *a, int ch)
{
    if (ch == KEY_RESIZE) {
        a->need_clear = true;
        return;
    }
    tui_key_dispatch(a, ch);
}

static void main_loop(tui_app *a)
{
    double step_rate = 0.0;       /* pure stepping rate, for the chunk size [1/s] */
    double last = tui_now();
    double period = 1.0 / TUI_FRAME_RATE_HZ;
    tui_obs o;
    while (!a->quit && !g_stop) {
        double start = tui_now();
        uint64_t ran = 0;
        if (!a->failed && (!a->paused || a->step_request)) {
            if (a->step_request && tui_speeds[a->speed] == TUI_SPEED_MAX) {
                /* a single "max" frame: the steps of the last running frame */
                uint64_t before = vl_world_steps(a->w);
                advance(a, a->last_frame_steps ? a->last_frame_steps : 1);
                ran = vl_world_steps(a->w) - before;
            } else {
                ran = run_frame(a, start, &step_rate);
            }
            if (!a->step_request) a->last_frame_steps = ran;
            a->steps_run += ran;
            a->step_request = 0;
        }

        tui_obs_pull(a, &o);
        if (o.have_seg) tui_obs_trace(a);

        double d0 = tui_now();
        tui_draw(a, &o);
        double d1 = tui_now();
        a->draw_s = 0.9 * a->draw_s + 0.1 * (d1 - d0);

        a->frame++;
        if (a->max_frames && a->frame >= a->max_frames) break;

        /* wait for keys until the frame is due; the first key ends the wait */
        double remain = start + period - tui_now();
        timeout(remain > 0.0 ? (int)(remain * 1e3) : 0);
        int ch = getch();
        if (ch != ERR) {
            handle_key(a, ch);
            nodelay(stdscr, TRUE);
            while ((ch = getch()) != ERR && !a->quit) handle_key(a, ch);
            /* keep the frame rate bound even when keys arrive quickly */
            remain = start + period - tui_now();
            if (remain > 0.0) napms((int)(remain * 1e3));
        }

        double now = tui_now(), dt = now - last;
        last = now;
        if (dt > 0.0) {
            double alpha = 1.0 - exp(-dt / TUI_RATE_SMOOTHING_S);
            double steps_now = (double)ran / dt;
            a->steps_per_s += alpha * (steps_now - a->steps_per_s);
            a->frames_per_s += alpha * (1.0 / dt - a->frames_per_s);
            a->real_time_factor = a->steps_per_s * vl_world_dt(a->w);
        }
    }
}

int main(int argc, char **argv)
{
    cli c;
    if (parse_cli(argc, argv, &c) != 0) return EXIT_BAD_INPUT;
    gsl_set_error_handler_off();

    static tui_app app; /* large (trace, change log): not on the stack */
    tui_app *a = &app;
    static char preset_path[VL_FRONT_PATH_LEN];
    int rc = build_scene(&c, &a->scene, preset_path, sizeof preset_path);
    if (rc) return rc;
    a->preset_name = preset_path;
    a->max_frames = c.max_frames;
    a->record_path = c.record;
    a->speed = tui_n_speeds - 1; /* as fast as possible */
    if (world_open(a) != 0) {
        fprintf(stderr, "vlayer: %s\n", a->fail_msg);
        return EXIT_BAD_INPUT;
    }
    a->record_hash_every = TUI_RECORD_HASH_EVERY;
    if (c.record && tui_record_begin(a, c.record) != 0) {
        fprintf(stderr, "vlayer: %s\n", a->note);
        return EXIT_BAD_INPUT;
    }

    setlocale(LC_ALL, "");
    a->utf8 = strcmp(nl_langinfo(CODESET), "UTF-8") == 0;
    const char *nc = getenv("NO_COLOR");
    a->color = !c.no_color && !(nc && nc[0]);

    install_signals();
    atexit(curses_off);
    if (!initscr()) {
        fprintf(stderr, "vlayer: cannot open the terminal\n");
        return EXIT_BAD_INPUT;
    }
    g_curses_on = true;
    cbreak();     /* Ctrl-C still raises SIGINT */
    noecho();
    keypad(stdscr, TRUE);
    curs_set(0);
    tui_draw_init(a);
    tui_note(a, "%s, seed %llu: press ? for the keys", preset_path, (unsigned long long)a->scene.seed);

    double t_start = tui_now();
    main_loop(a);
    double wall = tui_now() - t_start;

    curses_off();
    /* session totals, for scripts (--max-frames) and measurements */
    double rate = wall > 0.0 ? (double)a->steps_run / wall : 0.0;
    fprintf(stderr, "vlayer: %llu frames in %.2f s (%.1f frames/s), %llu steps (%.4g steps/s, "
            "real-time factor %.3g), now at step %llu\n", (unsigned long long)a->frame, wall,
            wall > 0.0 ? (double)a->frame / wall : 0.0, (unsigned long long)a->steps_run, rate,
            rate * vl_world_dt(a->w), (unsigned long long)vl_world_steps(a->w));
    if (a->record) tui_record_toggle(a);
    int status = 0;
    if (g_stop) {
        fprintf(stderr, "vlayer: stopped by signal %d at step %llu\n", (int)g_stop,
                (unsigned long long)vl_world_steps(a->w));
        status = EXIT_SIGNAL_BASE + (int)g_stop;
    } else if (a->failed) {
        fprintf(stderr, "vlayer: %s\n", a->fail_msg);
        status = EXIT_NUMERIC;
    }
    vl_world_destroy(a->w);
    free(a->mem);
    return status;
}
