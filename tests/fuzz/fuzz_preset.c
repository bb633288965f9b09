/* fuzz_preset.c -- libFuzzer target: the preset reader, --set, and the
 * recording reader on arbitrary bytes. Properties checked beyond "no crash,
 * no sanitizer report": a text that applies writes back to text that
 * applies to the same scene hash, and a failed apply leaves the scene as it
 * was. */
#include "vlayer.h"

#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define FUZZ_MAX_INPUT 65536 /* bytes looked at */

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    if (size > FUZZ_MAX_INPUT) return 0;
    char *text = malloc(size + 1);
    if (!text) return 0;
    memcpy(text, data, size);
    text[size] = '\0';
    char msg[VL_MSG_LEN];

    vl_scene s = vl_scene_default();
    vl_scene before = s;
    if (vl_preset_apply(&s, text, "fuzz.ini", msg, sizeof msg) == VL_OK) {
        static char out[16384];
        size_t n = vl_preset_write(&s, out, sizeof out);
        if (n >= sizeof out) abort();
        vl_scene t = vl_scene_default();
        if (vl_preset_apply(&t, out, "written", msg, sizeof msg) != VL_OK) abort();
        if (vl_scene_hash(&t) != vl_scene_hash(&s)) abort();
        (void)vl_scene_check(&s, msg, sizeof msg);
    } else if (memcmp(&s, &before, sizeof s) != 0) {
        abort(); /* all or nothing */
    }

    /* the same bytes as one --set assignment */
    vl_scene u = vl_scene_default();
    (void)vl_preset_set(&u, text, msg, sizeof msg);

    /* and as a recording */
    vl_record_reader r;
    vl_scene rs;
    if (vl_record_open(&r, text, "fuzz.rec", &rs, msg, sizeof msg) == VL_OK) {
        vl_record_event e;
        for (int i = 0; i < 100000 && !r.ended; i++)
            if (vl_record_next(&r, &e, msg, sizeof msg) != VL_OK) break;
    }
    free(text);
    return 0;
}
