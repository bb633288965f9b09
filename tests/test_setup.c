/* test_setup.c -- the set-up both fronts share: where a preset name is looked
 * for (vl_preset_candidate) and the order in which a scene is assembled
 * (defaults, preset, --set, seed, threads, check; vl_scene_assemble), with
 * messages that name the --set or the preset line a bad value came from. */
#include "helpers.h"

#define MSG 512
#define PATH 256

/* every candidate of a name, in order, joined by '|' */
static void candidates(const char *name, const char *data, const char *inst, char *out, size_t len)
{
    char buf[PATH];
    out[0] = '\0';
    for (int i = 0; vl_preset_candidate(name, data, inst, i, buf, sizeof buf) == 1; i++) {
        if (i) strncat(out, "|", len - strlen(out) - 1);
        strncat(out, buf, len - strlen(out) - 1);
    }
}

static void test_bare_name_is_looked_for_as_given_then_presets_data_installed(void **state)
{
    (void)state;
    char got[1024];
    candidates("fig3b-gr", "/d", "/p/share/vlayer", got, sizeof got);
    assert_string_equal(got, "fig3b-gr|presets/fig3b-gr.ini|presets/fig3b-gr|"
                             "/d/presets/fig3b-gr.ini|/d/presets/fig3b-gr|"
                             "/p/share/vlayer/presets/fig3b-gr.ini|/p/share/vlayer/presets/fig3b-gr");
    /* a name that ends in .ini is not given a second one */
    candidates("a.ini", NULL, "/p", got, sizeof got);
    assert_string_equal(got, "a.ini|presets/a.ini|/p/presets/a.ini");
    /* an empty $VLAYER_DATA is no directory */
    candidates("a", "", NULL, got, sizeof got);
    assert_string_equal(got, "a|presets/a.ini|presets/a");
}

static void test_a_name_with_a_slash_is_a_path_only(void **state)
{
    (void)state;
    char got[1024];
    candidates("x/fig2.ini", "/d", "/p", got, sizeof got);
    assert_string_equal(got, "x/fig2.ini");
    char buf[8];
    /* a buffer too short is said, not a truncated path tried */
    assert_int_equal(vl_preset_candidate("longer-than-8", NULL, NULL, 0, buf, sizeof buf), -1);
    assert_int_equal(vl_preset_candidate("", NULL, NULL, 0, buf, sizeof buf), 0);
}

static const char *preset_text = "[drive]\n"
                                 "gamma = 2.5\n"
                                 "[run]\n"
                                 "seed = 7\n";

static void test_assembly_order_preset_then_sets_then_seed(void **state)
{
    (void)state;
    const char *sets[] = { "drive.gamma=3", "drive.gamma=4", "run.seed=9" };
    vl_setup u = { .text = preset_text, .name = "p.ini", .sets = sets, .n_sets = 3,
                   .have_seed = 1, .seed = 11, .threads = 2 };
    vl_scene s = vl_scene_default();
    s.lx_m = 1.0; /* a preset starts from the defaults, not from *s */
    char msg[MSG];
    assert_int_equal(vl_scene_assemble(&s, &u, msg, sizeof msg), VL_OK);
    assert_true(s.gamma == 4.0);               /* the last --set wins over the preset */
    assert_int_equal((int)s.seed, 11);         /* --seed wins over run.seed and its --set */
    assert_int_equal(s.threads, 2);
    assert_true(s.lx_m == vl_scene_default().lx_m);
    /* no text: the overrides apply to the scene given (a recording's) */
    vl_setup v = { .sets = sets, .n_sets = 1 };
    vl_scene t = s;
    assert_int_equal(vl_scene_assemble(&t, &v, msg, sizeof msg), VL_OK);
    assert_true(t.gamma == 3.0 && t.seed == 11 && t.threads == 2);
}

static void test_check_error_names_the_set_or_the_preset_line(void **state)
{
    (void)state;
    char msg[MSG];
    const char *bad_text = "[box]\n"
                           "lx = 96 mm\n"
                           "gap = 7 mm\n";
    vl_scene s = vl_scene_default();
    vl_scene before = s;
    vl_setup u = { .text = bad_text, .name = "g.ini" };
    assert_int_equal(vl_scene_assemble(&s, &u, msg, sizeof msg), VL_ERR_INPUT);
    assert_non_null(strstr(msg, "g.ini:3: box.gap"));
    assert_int_equal(memcmp(&s, &before, sizeof s), 0); /* all or nothing */
    const char *sets[] = { "box.gap=7mm" };
    vl_setup w = { .text = preset_text, .name = "p.ini", .sets = sets, .n_sets = 1 };
    assert_int_equal(vl_scene_assemble(&s, &w, msg, sizeof msg), VL_ERR_INPUT);
    assert_non_null(strstr(msg, "--set box.gap=7mm: box.gap"));
    /* a bad --set is refused by the reader itself, naming it */
    const char *unknown[] = { "large.spin=3" };
    vl_setup x = { .text = preset_text, .name = "p.ini", .sets = unknown, .n_sets = 1 };
    assert_int_equal(vl_scene_assemble(&s, &x, msg, sizeof msg), VL_ERR_INPUT);
    assert_non_null(strstr(msg, "unknown key spin in [large]"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_bare_name_is_looked_for_as_given_then_presets_data_installed),
        cmocka_unit_test(test_a_name_with_a_slash_is_a_path_only),
        cmocka_unit_test(test_assembly_order_preset_then_sets_then_seed),
        cmocka_unit_test(test_check_error_names_the_set_or_the_preset_line),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
