/* run.c -- vlayer-headless's run: world, checkpoint resume, the step loop
 * with its thermo rows, progress and signals, and the outputs at the end.
 *
 * Everything is validated before the output directory is created, so bad
 * input (exit 2) leaves nothing behind. */
#define _GNU_SOURCE
#include "headless.h"

#include <errno.h>
#include <inttypes.h>
#include <libgen.h>
#include <math.h>
#include <signal.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <time.h>
#include <unistd.h>

#define THERMO_ROWS_TARGET 20  /* at least this many thermo rows in a short run */
#define CHUNK_STEPS 256        /* steps between checks for signals and progress */
#define PROGRESS_TTY_S 0.2     /* tty bar refresh [s] */
#define SKIN_HINT_STEPS 20     /* rebuilds more often than this many steps: suggest a larger skin */
#define SKIN_HINT_MIN_STEPS 2000 /* ... in a run at least this long */
#define PROGRESS_PLAIN_S 10.0  /* plain progress lines at most this often [s] ... */
#define PROGRESS_PLAIN_FRACTION 0.1 /* ... and at every tenth of the run */

static volatile sig_atomic_t g_stop; /* signal number that asked us to stop */

static void on_signal(int sig) { g_stop = sig; }

double hl_now_s(void)
{
    struct timespec ts;
    clock_gettime(CLOCK_MONOTONIC, &ts);
    return (double)ts.tv_sec + 1e-9 * (double)ts.tv_nsec;
}


int hl_alloc_world(hl_run *r)
{
    size_t bytes = vl_world_size(&r->scene);
    if (!bytes) return hl_fail(HL_EXIT_INPUT, "the scene is invalid");
    size_t rounded = (bytes + VL_WORLD_ALIGN - 1) / VL_WORLD_ALIGN * VL_WORLD_ALIGN;
    r->mem = aligned_alloc(VL_WORLD_ALIGN, rounded);
    if (!r->mem) return hl_fail(HL_EXIT_INPUT, "cannot allocate %zu bytes for the world", bytes);
    vl_status st;
    r->w = vl_world_init(r->mem, rounded, &r->scene, &st);
    if (!r->w) return hl_fail(HL_EXIT_INPUT, "%s: %s", r->preset_path, st.message);
    r->snap = malloc(vl_world_snapshot_size(r->w));
    if (!r->snap) return hl_fail(HL_EXIT_INPUT, "cannot allocate the snapshot buffer");
    return 0;
}

static int load_checkpoint(hl_run *r)
{
    char msg[HL_MSG_LEN];
    size_t len;
    /* a checkpoint is the world block plus texts: bound it by the block */
    size_t max = vl_world_snapshot_size(r->w) + 64u * HL_SCENE_TEXT_MAX + (size_t)(1u << 30);
    unsigned char *buf = (unsigned char *)hl_read_file(r->a.resume, max, 0, &len, msg, sizeof msg);
    if (!buf) return hl_fail(HL_EXIT_INPUT, "--resume: %s", msg);
    hl_ckpt ck;
    vl_code c = hl_ckpt_parse(buf, len, &ck, msg, sizeof msg);
    if (c != VL_OK) {
        free(buf);
        return hl_fail(HL_EXIT_INPUT, "--resume %s refused: %s", r->a.resume, msg);
    }
    if (ck.h.scene_hash != vl_scene_hash(&r->scene)) {
        char diff[HL_MSG_LEN];
        hl_scene_diff(ck.scene_text, ck.h.scene_len, r->scene_text, diff, sizeof diff);
        free(buf);
        return hl_fail(HL_EXIT_INPUT, "--resume %s refused: the checkpoint is of another scene "
                    "(scene hash %016" PRIx64 ", this scene %016" PRIx64 "): %s", r->a.resume,
                    ck.h.scene_hash, vl_scene_hash(&r->scene), diff);
    }
    vl_status st;
    if (vl_world_restore(r->w, ck.snapshot, ck.h.snapshot_len, &st) != VL_OK) {
        free(buf);
        return hl_fail(HL_EXIT_INPUT, "--resume %s refused: %s", r->a.resume, st.message);
    }
    if (vl_world_hash(r->w) != ck.h.world_hash) {
        free(buf);
        return hl_fail(HL_EXIT_INPUT, "--resume %s refused: restored state hashes to %016" PRIx64
                    ", the checkpoint says %016" PRIx64, r->a.resume, vl_world_hash(r->w),
                    ck.h.world_hash);
    }
    if (vl_world_steps(r->w) > r->target) {
        free(buf);
        return hl_fail(HL_EXIT_INPUT, "--resume %s: the checkpoint is at step %" PRIu64
                    ", beyond the requested last step %" PRIu64, r->a.resume,
                    vl_world_steps(r->w), r->target);
    }
    hl_text_add(&r->thermo, ck.thermo_text, ck.h.thermo_len);
    free(buf);
    r->resumed_from = r->a.resume;
    return 0;
}

/* Output directory checks, before anything is created. */
static int check_out_dir(hl_run *r)
{
    if (r->a.out) snprintf(r->out_dir, sizeof r->out_dir, "%s", r->a.out);
    else snprintf(r->out_dir, sizeof r->out_dir, "runs/%s-%" PRIu64, r->preset_name, r->scene.seed);
    size_t n = strlen(r->out_dir);
    while (n > 1 && r->out_dir[n - 1] == '/') r->out_dir[--n] = '\0';
    struct stat st;
    if (stat(r->out_dir, &st) == 0) {
        if (!S_ISDIR(st.st_mode)) return hl_fail(HL_EXIT_INPUT, "--out %s: exists and is not a directory", r->out_dir);
        if (access(r->out_dir, W_OK | X_OK) != 0)
            return hl_fail(HL_EXIT_INPUT, "--out %s: directory not writable: %s", r->out_dir, strerror(errno));
        if (!r->a.force) {
            const char *clash = hl_outputs_existing(r->out_dir, r->a.resume);
            if (clash)
                return hl_fail(HL_EXIT_INPUT, "%s/%s exists: not overwritten without --force", r->out_dir, clash);
            /* a resumed run continues its trajectory; any other run would replace it */
            char tp[4200];
            hl_trajectory_path(r, tp, sizeof tp);
            if (!r->a.resume && access(tp, F_OK) == 0)
                return hl_fail(HL_EXIT_INPUT, "%s exists: not overwritten without --force", tp);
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
        return hl_fail(HL_EXIT_INPUT, "--out %s: cannot be created: %s is not a directory", r->out_dir, parent);
    if (access(parent, W_OK | X_OK) != 0)
        return hl_fail(HL_EXIT_INPUT, "--out %s: cannot be created in %s: %s", r->out_dir, parent, strerror(errno));
    return 0;
}

static int write_checkpoint(hl_run *r, char *msg, size_t msg_len)
{
    char path[4200];
    snprintf(path, sizeof path, "%s/checkpoint.bin", r->out_dir);
    return hl_ckpt_save(path, r->w, r->target, r->scene_text, r->scene_len, r->thermo.buf,
                        r->thermo.len, r->snap, msg, msg_len);
}

static void progress(const hl_run *r, double t0, int final)
{
    static double last;
    static uint64_t last_plain_step;
    if (r->a.quiet) return;
    double now = hl_now_s();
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

static void record_event(hl_run *r, vl_record_kind kind)
{
    vl_record_event e = { .kind = kind, .step = vl_world_steps(r->w), .hash = vl_world_hash(r->w) };
    char line[256];
    size_t n = vl_record_write_event(&e, line, sizeof line);
    hl_text_add(&r->record, line, n);
}

static size_t g_printed; /* thermo bytes already on stdout */

/* Steps to the target in chunks; thermo rows, hashes and trajectory frames
 * at their steps. */
static int step_loop(hl_run *r, double *loop_s, char *msg, size_t msg_len)
{
    double t0 = hl_now_s();
    double last_ckpt = t0;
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
        if (r->a.dump_every) {
            uint64_t nd = (n / r->a.dump_every + 1) * r->a.dump_every;
            if (nd < next) next = nd;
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
        if (r->a.dump_every && n % r->a.dump_every == 0 && hl_trajectory_frame(r, msg, msg_len)) {
            *loop_s = hl_now_s() - t0;
            return HL_EXIT_INPUT;
        }
        progress(r, t0, 0);
        if (g_stop) break;
        if (r->a.checkpoint_every_s > 0.0 && hl_now_s() - last_ckpt >= r->a.checkpoint_every_s) {
            char why[HL_MSG_LEN - 32];
            if (write_checkpoint(r, why, sizeof why) != 0) {
                snprintf(msg, msg_len, "periodic checkpoint: %s", why);
                *loop_s = hl_now_s() - t0;
                return HL_EXIT_INPUT;
            }
            last_ckpt = hl_now_s();
        }
    }
    *loop_s = hl_now_s() - t0;
    if (c != VL_OK) return HL_EXIT_NUMERIC;
    if (g_stop) return HL_EXIT_INTERRUPT;
    progress(r, t0, 1);
    return 0;
}

static void log_header(const hl_run *r)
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

int hl_run_main(hl_run *r)
{
    char msg[HL_MSG_LEN];
    int rc = hl_scene_build(&r->a, &r->scene, r->a.threads, r->preset_path,
                            sizeof r->preset_path, &r->preset_text);
    if (rc) return rc;
    /* preset name for the default output directory */
    char tmp[4096];
    snprintf(tmp, sizeof tmp, "%s", r->preset_path);
    snprintf(r->preset_name, sizeof r->preset_name, "%s", basename(tmp));
    char *dot = strstr(r->preset_name, ".ini");
    if (dot && dot[4] == '\0') *dot = '\0';
    r->scene_len = vl_preset_write(&r->scene, r->scene_text, sizeof r->scene_text);
    if (r->scene_len >= sizeof r->scene_text) return hl_fail(HL_EXIT_INPUT, "scene text too long");
    if (hl_run_steps(&r->a, &r->scene, &r->target)) return HL_EXIT_INPUT;
    double dt = vl_scene_dt(&r->scene);
    uint64_t per_cycle = r->scene.frequency_Hz > 0.0
                             ? (uint64_t)fmax(1.0, round(1.0 / (r->scene.frequency_Hz * dt)))
                             : r->target;
    r->thermo_every = per_cycle;
    if (r->target / THERMO_ROWS_TARGET < r->thermo_every)
        r->thermo_every = r->target / THERMO_ROWS_TARGET ? r->target / THERMO_ROWS_TARGET : 1;

    rc = hl_alloc_world(r);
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
        char head[HL_SCENE_TEXT_MAX + 512];
        size_t n = vl_record_write_header(&r->scene, r->a.hash_every, head, sizeof head);
        hl_text_add(&r->record, head, n);
        if (r->start_step % r->a.hash_every == 0) record_event(r, VL_RECORD_HASH);
    }
    rc = check_out_dir(r);
    if (rc) return rc;
    /* everything is valid: from here on, files may appear */
    if (hl_make_dirs(r->out_dir) != 0)
        return hl_fail(HL_EXIT_INPUT, "--out %s: cannot create: %s", r->out_dir, strerror(errno));

    struct sigaction sa;
    memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, NULL);
    sigaction(SIGTERM, &sa, NULL);

    char tp[4200];
    hl_trajectory_path(r, tp, sizeof tp);
    if (r->a.dump_every) {
        if (hl_trajectory_open(r, msg, sizeof msg)) return hl_fail(HL_EXIT_INPUT, "%s", msg);
    } else if (r->a.force && !r->a.resume && unlink(tp) != 0 && errno != ENOENT) {
        /* --force replaces a whole set: no stale trajectory beside new outputs */
        return hl_fail(HL_EXIT_INPUT, "cannot remove %s: %s", tp, strerror(errno));
    }
    log_header(r);
    g_printed = r->thermo.len;
    /* with --checkpoint-every, a kill from here on finds a checkpoint */
    if (r->a.checkpoint_every_s > 0.0 && !r->a.resume && write_checkpoint(r, msg, sizeof msg) != 0)
        return hl_fail(HL_EXIT_INPUT, "%s", msg);
    double loop_s = 0.0;
    double wall0 = hl_now_s();
    rc = step_loop(r, &loop_s, msg, sizeof msg);
    double wall = hl_now_s() - wall0;
    if (rc == HL_EXIT_INPUT) return hl_fail(rc, "%s", msg);
    if (hl_trajectory_close(r, msg, sizeof msg)) return hl_fail(HL_EXIT_INPUT, "%s", msg);
    if (rc == HL_EXIT_INTERRUPT) {
        if (write_checkpoint(r, msg, sizeof msg) != 0)
            return hl_fail(HL_EXIT_INTERRUPT, "interrupted by signal %d; %s", (int)g_stop, msg);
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
                      .resumed_from = r->resumed_from, .status = st,
                      .trajectory = r->a.dump_every ? "trajectory.xyz" : NULL };
    if (r->a.hash_every) record_event(r, VL_RECORD_END);
    if (hl_write_outputs(r->w, &res, &r->thermo, r->a.hash_every ? &r->record : NULL, msg, sizeof msg))
        return hl_fail(HL_EXIT_INPUT, "%s", msg);
    if (write_checkpoint(r, msg, sizeof msg) != 0) return hl_fail(HL_EXIT_INPUT, "%s", msg);
    if (rc == HL_EXIT_NUMERIC)
        return hl_fail(HL_EXIT_NUMERIC, "%s at step %" PRIu64 ": %s (outputs of the last good step "
                    "are in %s)", vl_code_name(st->code), st->step, st->message, r->out_dir);
    return 0;
}

