/* trajectory.c -- vlayer-headless --dump-every N: DIR/trajectory.xyz, one
 * extended-XYZ frame (front/xyz.c, the final.xyz format) every N steps,
 * appended and flushed frame by frame, so a killed run loses at most the
 * frame it was writing. A resumed run first cuts the file back to the frames
 * at or before its checkpoint's step (and any half-written frame), so an
 * interrupted and resumed run's trajectory is the uninterrupted one's. */
#define _GNU_SOURCE
#include "headless.h"

#include <errno.h>
#include <inttypes.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define TRAJECTORY_NAME "trajectory.xyz"

void hl_trajectory_path(const hl_run *r, char *path, size_t len)
{
    snprintf(path, len, "%s/" TRAJECTORY_NAME, r->out_dir);
}

/* Byte length of the frames of `path` whose Step= is at most last_step;
 * *kept_step the last of them (*have 0 when none). The file is read frame by
 * frame, never whole. -1 when it cannot be read. */
static int kept_length(const char *path, uint64_t last_step, off_t *keep, uint64_t *kept_step,
                       int *have)
{
    *keep = 0;
    *have = 0;
    FILE *f = fopen(path, "r");
    if (!f) return errno == ENOENT ? 0 : -1;
    char *line = NULL;
    size_t cap = 0;
    for (;;) {
        char *end;
        if (getline(&line, &cap, f) < 0) break;
        unsigned long long n = strtoull(line, &end, 10);
        if (end == line || (*end != '\n' && *end != '\0')) break;
        if (getline(&line, &cap, f) < 0) break;
        const char *st = strstr(line, " Step=");
        if (!st) break;
        unsigned long long step = strtoull(st + 6, &end, 10);
        if (step > last_step) break;
        unsigned long long k = 0;
        while (k < n && getline(&line, &cap, f) >= 0 && strchr(line, '\n')) k++;
        if (k < n) break; /* a frame cut short */
        *keep = ftello(f);
        *kept_step = step;
        *have = 1;
    }
    free(line);
    fclose(f);
    return 0;
}

int hl_trajectory_open(hl_run *r, char *msg, size_t msg_len)
{
    char path[4200];
    hl_trajectory_path(r, path, sizeof path);
    int write_first = r->start_step % r->a.dump_every == 0;
    if (r->resumed_from) {
        off_t keep;
        uint64_t kept_step = 0;
        int have;
        if (kept_length(path, r->start_step, &keep, &kept_step, &have) != 0 ||
            (access(path, F_OK) == 0 && truncate(path, keep) != 0)) {
            snprintf(msg, msg_len, "cannot continue %s: %s", path, strerror(errno));
            return -1;
        }
        if (have && kept_step == r->start_step) write_first = 0; /* written before the stop */
        r->trajectory = fopen(path, "a");
    } else {
        r->trajectory = fopen(path, "w");
    }
    if (!r->trajectory) {
        snprintf(msg, msg_len, "cannot write %s: %s", path, strerror(errno));
        return -1;
    }
    return write_first ? hl_trajectory_frame(r, msg, msg_len) : 0;
}

int hl_trajectory_frame(hl_run *r, char *msg, size_t msg_len)
{
    if (vl_front_xyz_frame(r->trajectory, r->w) != 0 || fflush(r->trajectory) != 0) {
        snprintf(msg, msg_len, "cannot write %s/" TRAJECTORY_NAME ": %s", r->out_dir,
                 errno ? strerror(errno) : "write error");
        return -1;
    }
    return 0;
}

int hl_trajectory_close(hl_run *r, char *msg, size_t msg_len)
{
    if (!r->trajectory) return 0;
    int bad = fclose(r->trajectory) != 0;
    r->trajectory = NULL;
    if (bad) snprintf(msg, msg_len, "cannot write %s/" TRAJECTORY_NAME ": %s", r->out_dir, strerror(errno));
    return bad ? -1 : 0;
}
