/* rec.c -- `--record FILE` and the R key: the core's recording format
 * (vl_record_write_*), written by the front. A recording always describes the
 * run from step 0 of the current seed: when it starts mid-run, the live
 * changes made so far are written first, then a state hash every
 * record_hash_every steps from then on, and an end line with the final hash.
 * `vlayer-headless --replay FILE` re-runs it and stops at the first hash that
 * differs. */
#include "tui.h"

#include <errno.h>
#include <stdlib.h>
#include <string.h>

#define HEADER_BUF 32768 /* bytes for the header (the scene as INI text) */
#define EVENT_BUF 256    /* bytes for one event line */

static void write_event(tui_app *a, const vl_record_event *e)
{
    char line[EVENT_BUF];
    size_t n = vl_record_write_event(e, line, sizeof line);
    if (n >= sizeof line || fwrite(line, 1, n, a->record) != n) {
        tui_note(a, "recording %s: write failed, stopped", a->record_open_path);
        fclose(a->record);
        a->record = NULL;
    }
}

static void log_event(tui_app *a, const vl_record_event *e)
{
    if (a->n_changes < TUI_PARAM_LOG_CAP) a->changes[a->n_changes++] = *e;
    else a->changes_lost = true;
    if (a->record) write_event(a, e);
}

void tui_record_param(tui_app *a, vl_param p, double value)
{
    vl_record_event e = { .kind = VL_RECORD_PARAM, .step = vl_world_steps(a->w), .param = p,
                          .value = value };
    log_event(a, &e);
}

void tui_record_clear(tui_app *a)
{
    vl_record_event e = { .kind = VL_RECORD_CLEAR, .step = vl_world_steps(a->w) };
    log_event(a, &e);
}

static int record_start(tui_app *a, const char *path)
{
    if (a->changes_lost) {
        tui_note(a, "cannot record: more than %d live changes since the reset", TUI_PARAM_LOG_CAP);
        return EOVERFLOW;
    }
    FILE *f = fopen(path, "w");
    if (!f) {
        int err = errno;
        tui_note(a, "recording %s: %s", path, strerror(err));
        return err;
    }
    char *hdr = malloc(HEADER_BUF);
    size_t n = hdr ? vl_record_write_header(vl_world_scene(a->w), a->record_hash_every, hdr, HEADER_BUF) : 0;
    if (!hdr || n >= HEADER_BUF || fwrite(hdr, 1, n, f) != n) {
        free(hdr);
        fclose(f);
        tui_note(a, "recording %s: header could not be written", path);
        return EIO;
    }
    free(hdr);
    a->record = f;
    snprintf(a->record_open_path, sizeof a->record_open_path, "%s", path);
    /* the run so far: every change since step 0 */
    for (int i = 0; i < a->n_changes && a->record; i++) write_event(a, &a->changes[i]);
    /* a first hash now, so even a short recording checks something */
    vl_record_event h = { .kind = VL_RECORD_HASH, .step = vl_world_steps(a->w),
                          .hash = vl_world_hash(a->w) };
    if (a->record) write_event(a, &h);
    a->record_last_hash_step = vl_world_steps(a->w);
    tui_note(a, "recording to %s", path);
    return 0;
}

static void record_stop(tui_app *a)
{
    vl_record_event e = { .kind = VL_RECORD_END, .step = vl_world_steps(a->w),
                          .hash = vl_world_hash(a->w) };
    write_event(a, &e);
    if (!a->record) return; /* the write failed and closed it */
    bool ok = fclose(a->record) == 0;
    a->record = NULL;
    tui_note(a, ok ? "recording %s written (up to step %llu)" : "recording %s: close failed",
             a->record_open_path, (unsigned long long)e.step);
}

int tui_record_begin(tui_app *a, const char *path)
{
    a->record_count++;
    return record_start(a, path);
}

void tui_record_toggle(tui_app *a)
{
    if (a->record) {
        record_stop(a);
        return;
    }
    char path[sizeof a->record_open_path];
    a->record_count++;
    if (a->record_path && a->record_count == 1)
        snprintf(path, sizeof path, "%s", a->record_path);
    else if (a->record_path)
        snprintf(path, sizeof path, "%s.%d", a->record_path, a->record_count);
    else
        snprintf(path, sizeof path, "vlayer-%llu-%d.rec", (unsigned long long)a->scene.seed,
                 a->record_count);
    record_start(a, path);
}

/* Steps n, stopping at every multiple of record_hash_every while recording
 * to write the hash there. Returns the core's code. */
vl_code tui_record_step(tui_app *a, uint64_t n)
{
    if (!a->record) return vl_world_step(a->w, n);
    uint64_t k = a->record_hash_every;
    while (n) {
        uint64_t s = vl_world_steps(a->w);
        uint64_t to_next = k - s % k;
        uint64_t chunk = n < to_next ? n : to_next;
        vl_code c = vl_world_step(a->w, chunk);
        if (c != VL_OK) return c;
        n -= chunk;
        s += chunk;
        if (s % k == 0 && a->record && s != a->record_last_hash_step) {
            vl_record_event h = { .kind = VL_RECORD_HASH, .step = s, .hash = vl_world_hash(a->w) };
            write_event(a, &h);
            a->record_last_hash_step = s;
        }
        if (!a->record) return vl_world_step(a->w, n);
    }
    if (a->record) fflush(a->record);
    return VL_OK;
}
