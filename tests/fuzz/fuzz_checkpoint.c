/* fuzz_checkpoint.c -- libFuzzer target: the checkpoint reader of
 * vlayer-headless (hl_ckpt_parse) on arbitrary bytes, and for a checkpoint
 * that passes, the core's restore into a world of the scene it names. */
#include "headless.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    hl_ckpt ck;
    char msg[HL_MSG_LEN];
    if (hl_ckpt_parse(data, size, &ck, msg, sizeof msg) != VL_OK) return 0;
    /* a checkpoint that passes: its scene text must be a scene */
    char *text = malloc(ck.h.scene_len + 1);
    if (!text) return 0;
    memcpy(text, ck.scene_text, ck.h.scene_len);
    text[ck.h.scene_len] = '\0';
    vl_scene s = vl_scene_default();
    if (vl_preset_apply(&s, text, "checkpoint", msg, sizeof msg) == VL_OK &&
        vl_scene_check(&s, msg, sizeof msg) == VL_OK && vl_scene_hash(&s) == ck.h.scene_hash &&
        vl_world_size(&s) < ((size_t)64 << 20)) {
        size_t bytes = (vl_world_size(&s) + VL_WORLD_ALIGN - 1) / VL_WORLD_ALIGN * VL_WORLD_ALIGN;
        void *mem = aligned_alloc(VL_WORLD_ALIGN, bytes);
        vl_status st;
        vl_world *w = mem ? vl_world_init(mem, bytes, &s, &st) : NULL;
        if (w) {
            if (vl_world_restore(w, ck.snapshot, ck.h.snapshot_len, &st) == VL_OK)
                (void)vl_world_hash(w);
            vl_world_destroy(w);
        }
        free(mem);
    }
    free(text);
    return 0;
}
