/* snapshot.c -- the state hash, and snapshots of the whole world block. */
#include "internal.h"

#include <assert.h>
#include <stdio.h>
#include <string.h>

uint64_t vl_world_hash(const vl_world *w)
{
    assert(w->magic == VL_WORLD_MAGIC); /* not a destroyed or foreign block */
    const vl_arrays *a = &w->a;
    const size_t n = w->n;
    uint64_t h = VL_HASH_SEED;
    h = vl_hash_bytes(h, &w->scene_hash, sizeof w->scene_hash);
    h = vl_hash_bytes(h, &w->step, sizeof w->step);
    h = vl_hash_bytes(h, w->rng, sizeof w->rng);
    h = vl_hash_bytes(h, w->param, sizeof w->param);
    h = vl_hash_bytes(h, &w->drive, sizeof w->drive);
    const double *arr[] = { a->x, a->y, a->z, a->vx, a->vy, a->vz, a->wx, a->wy, a->wz };
    for (size_t k = 0; k < sizeof arr / sizeof arr[0]; k++)
        h = vl_hash_bytes(h, arr[k], n * sizeof(double));
    h = vl_hash_bytes(h, a->id, n * sizeof(uint32_t));
    h = vl_hash_bytes(h, a->image_x, n * sizeof(int32_t));
    h = vl_hash_bytes(h, a->image_y, n * sizeof(int32_t));
    if (a->plate_xi) {
        h = vl_hash_bytes(h, a->plate_xi, 6 * n * sizeof(double));
        h = vl_hash_bytes(h, &w->n_pairs, sizeof w->n_pairs);
        h = vl_hash_bytes(h, a->pair_first, (n + 1) * sizeof(uint32_t));
        h = vl_hash_bytes(h, a->pair_j, w->n_pairs * sizeof(uint32_t));
        h = vl_hash_bytes(h, a->pair_xi, 3 * w->n_pairs * sizeof(double));
    }
    return vl__obs_hash(w, h);
}

/* A snapshot is a header, then the whole block with its pointers zeroed. */
typedef struct snap_header {
    uint64_t magic;
    uint32_t layout;
    uint32_t pad;
    uint64_t scene_hash;
    uint64_t bytes;
    char version[16];
} snap_header;

size_t vl_world_snapshot_size(const vl_world *w) { return sizeof(snap_header) + w->bytes; }

vl_code vl_world_snapshot(const vl_world *w, void *buf, size_t len)
{
    if (len < vl_world_snapshot_size(w)) return VL_ERR_MEMORY;
    snap_header h;
    memset(&h, 0, sizeof h);
    h.magic = VL_WORLD_MAGIC;
    h.layout = VL_LAYOUT_VERSION;
    h.scene_hash = w->scene_hash;
    h.bytes = w->bytes;
    snprintf(h.version, sizeof h.version, "%s", VL_VERSION);
    unsigned char *out = buf;
    memcpy(out, &h, sizeof h);
    memcpy(out + sizeof h, w, w->bytes);
    struct vl_world *copy = (struct vl_world *)(void *)(out + sizeof h);
    memset(&copy->a, 0, sizeof copy->a);
    return VL_OK;
}

vl_code vl_world_restore(vl_world *w, const void *buf, size_t len, vl_status *st)
{
    vl_status local;
    if (!st) st = &local;
    snap_header h;
    if (len < sizeof h) {
        *st = vl__status_of(VL_ERR_SNAPSHOT, "snapshot: %s", "truncated header");
        return VL_ERR_SNAPSHOT;
    }
    memcpy(&h, buf, sizeof h);
    char why[VL_MSG_LEN];
    why[0] = '\0';
    if (h.magic != VL_WORLD_MAGIC)
        snprintf(why, sizeof why, "not a vlayer snapshot");
    else if (h.layout != VL_LAYOUT_VERSION || strncmp(h.version, VL_VERSION, sizeof h.version))
        snprintf(why, sizeof why, "written by version %.15s layout %u, this is version %s layout %u",
                 h.version, h.layout, VL_VERSION, VL_LAYOUT_VERSION);
    else if (h.scene_hash != w->scene_hash)
        snprintf(why, sizeof why, "of another scene (scene hash %016llx, this scene %016llx)",
                 (unsigned long long)h.scene_hash, (unsigned long long)w->scene_hash);
    else if (h.bytes != w->bytes || len != sizeof h + h.bytes)
        snprintf(why, sizeof why, "truncated or of another size (%zu bytes, expected %zu)", len,
                 sizeof h + w->bytes);
    if (why[0]) {
        *st = vl__status_of(VL_ERR_SNAPSHOT, "snapshot refused: %s", why);
        return VL_ERR_SNAPSHOT;
    }
    vl_arrays keep = w->a;
    int threads = w->scene.threads;
    memcpy(w, (const unsigned char *)buf + sizeof h, h.bytes);
    w->a = keep;
    w->scene.threads = threads; /* same bits at any thread count */
    memset(st, 0, sizeof *st);
    st->particle = st->other = -1;
    return VL_OK;
}
