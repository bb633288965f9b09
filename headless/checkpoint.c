/* checkpoint.c -- checkpoint.bin: header, scene text, thermo rows, snapshot,
 * checksum (see headless.h). Parsing is pure, so it can be fuzzed; saving
 * makes a kill at any moment leave the previous checkpoint or the new one. */
#include "headless.h"

#include <errno.h>
#include <fcntl.h>
#include <inttypes.h>
#include <libgen.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#define FNV_OFFSET 0xcbf29ce484222325ull
#define FNV_PRIME 0x100000001b3ull

static uint64_t fnv(uint64_t h, const void *p, size_t n)
{
    const unsigned char *c = p;
    for (size_t i = 0; i < n; i++) {
        h ^= c[i];
        h *= FNV_PRIME;
    }
    return h;
}

vl_code hl_ckpt_parse(const void *buf, size_t len, hl_ckpt *out, char *msg, size_t msg_len)
{
    memset(out, 0, sizeof *out);
    const unsigned char *b = buf;
    hl_ckpt_header h;
    if (len < sizeof h + sizeof(uint64_t)) {
        snprintf(msg, msg_len, "truncated: %zu bytes is shorter than the %zu-byte header", len,
                 sizeof h + sizeof(uint64_t));
        return VL_ERR_INPUT;
    }
    memcpy(&h, b, sizeof h);
    if (memcmp(h.magic, HL_CKPT_MAGIC, sizeof HL_CKPT_MAGIC) != 0) {
        snprintf(msg, msg_len, "not a vlayer checkpoint (bad magic)");
        return VL_ERR_INPUT;
    }
    if (h.format != HL_CKPT_FORMAT) {
        snprintf(msg, msg_len, "checkpoint format %" PRIu32 ", this build reads format %u",
                 h.format, HL_CKPT_FORMAT);
        return VL_ERR_SNAPSHOT;
    }
    char ver[sizeof h.version + 1];
    memcpy(ver, h.version, sizeof h.version);
    ver[sizeof h.version] = '\0';
    if (strcmp(ver, VL_VERSION) != 0) {
        snprintf(msg, msg_len, "written by version %s, this is version %s", ver, VL_VERSION);
        return VL_ERR_SNAPSHOT;
    }
    if (h.layout != VL_LAYOUT_VERSION) {
        snprintf(msg, msg_len, "written with layout %" PRIu32 ", this build has layout %u",
                 h.layout, VL_LAYOUT_VERSION);
        return VL_ERR_SNAPSHOT;
    }
    /* lengths: checked one by one so their sum cannot wrap */
    size_t room = len - sizeof h - sizeof(uint64_t);
    if (h.scene_len > room || h.thermo_len > room - h.scene_len ||
        h.snapshot_len != room - h.scene_len - h.thermo_len) {
        snprintf(msg, msg_len, "truncated or damaged: %zu bytes do not match the header's "
                 "lengths (scene %" PRIu64 ", thermo %" PRIu64 ", snapshot %" PRIu64 ")",
                 len, h.scene_len, h.thermo_len, h.snapshot_len);
        return VL_ERR_INPUT;
    }
    uint64_t want;
    memcpy(&want, b + len - sizeof want, sizeof want);
    uint64_t got = fnv(FNV_OFFSET, b, len - sizeof want);
    if (got != want) {
        snprintf(msg, msg_len, "damaged: checksum %016" PRIx64 ", expected %016" PRIx64, got, want);
        return VL_ERR_INPUT;
    }
    if (h.step > h.target_step) {
        snprintf(msg, msg_len, "damaged: step %" PRIu64 " is beyond the run's last step %" PRIu64,
                 h.step, h.target_step);
        return VL_ERR_INPUT;
    }
    const char *scene = (const char *)b + sizeof h;
    const char *thermo = scene + h.scene_len;
    if (memchr(scene, '\0', h.scene_len) || memchr(thermo, '\0', h.thermo_len)) {
        snprintf(msg, msg_len, "damaged: a NUL byte in the text sections");
        return VL_ERR_INPUT;
    }
    out->h = h;
    out->scene_text = scene;
    out->thermo_text = thermo;
    out->snapshot = (const unsigned char *)thermo + h.thermo_len;
    return VL_OK;
}

int hl_ckpt_write(FILE *f, const vl_world *w, uint64_t target_step, const char *scene_text,
                  size_t scene_len, const char *thermo, size_t thermo_len, void *snap_buf)
{
    hl_ckpt_header h;
    memset(&h, 0, sizeof h);
    memcpy(h.magic, HL_CKPT_MAGIC, sizeof HL_CKPT_MAGIC);
    h.format = HL_CKPT_FORMAT;
    h.layout = VL_LAYOUT_VERSION;
    snprintf(h.version, sizeof h.version, "%s", VL_VERSION);
    h.scene_hash = vl_scene_hash(vl_world_scene(w));
    h.world_hash = vl_world_hash(w);
    h.step = vl_world_steps(w);
    h.target_step = target_step;
    h.scene_len = scene_len;
    h.thermo_len = thermo_len;
    h.snapshot_len = vl_world_snapshot_size(w);
    if (vl_world_snapshot(w, snap_buf, h.snapshot_len) != VL_OK) return -1;
    uint64_t sum = fnv(FNV_OFFSET, &h, sizeof h);
    sum = fnv(sum, scene_text, scene_len);
    sum = fnv(sum, thermo, thermo_len);
    sum = fnv(sum, snap_buf, h.snapshot_len);
    if (fwrite(&h, sizeof h, 1, f) != 1) return -1;
    if (scene_len && fwrite(scene_text, scene_len, 1, f) != 1) return -1;
    if (thermo_len && fwrite(thermo, thermo_len, 1, f) != 1) return -1;
    if (fwrite(snap_buf, h.snapshot_len, 1, f) != 1) return -1;
    if (fwrite(&sum, sizeof sum, 1, f) != 1) return -1;
    return 0;
}

/* The temporary has one fixed name, so the leftover of a killed write is
 * replaced by the next one instead of piling up. */
#define CKPT_TMP_SUFFIX ".tmp"

static int fsync_dir_of(const char *path)
{
    char d[4200];
    snprintf(d, sizeof d, "%s", path);
    int fd = open(dirname(d), O_RDONLY | O_DIRECTORY);
    if (fd < 0) return -1;
    int rc = fsync(fd);
    close(fd);
    return rc;
}

int hl_ckpt_save(const char *path, const vl_world *w, uint64_t target_step, const char *scene_text,
                 size_t scene_len, const char *thermo, size_t thermo_len, void *snap_buf,
                 char *msg, size_t msg_len)
{
    char tmp[4200];
    if (snprintf(tmp, sizeof tmp, "%s" CKPT_TMP_SUFFIX, path) >= (int)sizeof tmp) {
        snprintf(msg, msg_len, "cannot write %s: path too long", path);
        return -1;
    }
    int fd = open(tmp, O_WRONLY | O_CREAT | O_TRUNC, 0666);
    FILE *f = fd >= 0 ? fdopen(fd, "wb") : NULL;
    if (!f) {
        snprintf(msg, msg_len, "cannot write %s: %s", tmp, strerror(errno));
        if (fd >= 0) close(fd);
        return -1;
    }
    /* the data on disk before the name: a crash after the rename cannot
     * leave a checkpoint.bin whose blocks were never written */
    int bad = hl_ckpt_write(f, w, target_step, scene_text, scene_len, thermo, thermo_len, snap_buf);
    bad = bad || fflush(f) != 0 || fsync(fd) != 0;
    int err = errno;
    bad |= fclose(f) != 0;
    if (bad) {
        snprintf(msg, msg_len, "cannot write %s: %s", tmp, err ? strerror(err) : "write error");
        remove(tmp);
        return -1;
    }
    if (rename(tmp, path) != 0) {
        snprintf(msg, msg_len, "cannot rename %s into %s: %s", tmp, path, strerror(errno));
        remove(tmp);
        return -1;
    }
    /* and the rename itself on disk */
    if (fsync_dir_of(path) != 0) {
        snprintf(msg, msg_len, "cannot sync the directory of %s: %s", path, strerror(errno));
        return -1;
    }
    return 0;
}
