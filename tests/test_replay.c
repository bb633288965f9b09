/* test_replay.c -- vl_record_open_scene, the header reader of a replay
 * that builds its scene itself (make replay-check's driver, without the
 * INI reader): it accepts the recording of the same scene, reads its
 * events, and refuses one whose seed or any scene field differs. */
#include "helpers.h"

#define VT_TEXT_BYTES 65536

static void test_open_scene_accepts_its_scene_and_refuses_others(void **state)
{
    (void)state;
    vl_scene s = vl_scene_default();
    s.seed = 5;
    static char text[VT_TEXT_BYTES];
    size_t len = vl_record_write_header(&s, 100, text, sizeof text);
    assert_true(len < sizeof text);
    vl_record_event ev[2] = { { VL_RECORD_PARAM, 40, VL_PARAM_GAMMA, 3.7, 0 },
                              { VL_RECORD_END, 100, 0, 0.0, 0x0123456789abcdefull } };
    for (int k = 0; k < 2; k++) len += vl_record_write_event(&ev[k], text + len, sizeof text - len);
    assert_true(len < sizeof text);
    char msg[VL_MSG_LEN];
    vl_record_reader r;
    assert_int_equal(vl_record_open_scene(&r, text, "t.rec", &s, msg, sizeof msg), VL_OK);
    assert_int_equal(r.hash_every, 100);
    vl_record_event e;
    assert_int_equal(vl_record_next(&r, &e, msg, sizeof msg), VL_OK);
    assert_true(e.kind == VL_RECORD_PARAM && e.step == 40 && e.value == 3.7);
    assert_int_equal(vl_record_next(&r, &e, msg, sizeof msg), VL_OK);
    assert_true(e.kind == VL_RECORD_END && e.hash == 0x0123456789abcdefull);
    /* the same header through the INI reader gives the same scene */
    vl_scene back;
    assert_int_equal(vl_record_open(&r, text, "t.rec", &back, msg, sizeof msg), VL_OK);
    assert_true(vl_scene_hash(&back) == vl_scene_hash(&s));
    vl_scene other = s;
    other.seed = 6;
    assert_int_equal(vl_record_open_scene(&r, text, "t.rec", &other, msg, sizeof msg), VL_ERR_INPUT);
    printf("  another seed: %s\n", msg);
    assert_non_null(strstr(msg, "scene hash"));
    other = s;
    other.gamma = 3.6;
    assert_int_equal(vl_record_open_scene(&r, text, "t.rec", &other, msg, sizeof msg), VL_ERR_INPUT);
    other = s;
    other.lx_m = -1.0; /* invalid: named, not compared */
    assert_int_equal(vl_record_open_scene(&r, text, "t.rec", &other, msg, sizeof msg), VL_ERR_INPUT);
    assert_non_null(strstr(msg, "box.lx"));
    assert_int_equal(vl_record_open_scene(&r, "not a recording\n", "t.rec", &s, msg, sizeof msg),
                     VL_ERR_INPUT);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_open_scene_accepts_its_scene_and_refuses_others),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
