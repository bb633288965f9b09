/* test_preset.c -- the preset reader (INI text <-> scene) and the recording
 * format: round trips, every error naming line, key and range, and a
 * recorded run with a live parameter change replaying to the same hashes. */
#include "helpers.h"
#include "keys.h"

#include <dirent.h>
#include <inttypes.h>

#define MSG 512

static int has(const char *msg, const char *part)
{
    if (strstr(msg, part)) return 1;
    print_error("message \"%s\" lacks \"%s\"\n", msg, part);
    return 0;
}

/* Applies text onto the default; asserts failure with each needle in the message. */
static void expect_error(const char *text, const char *const *needles)
{
    vl_scene s = vl_scene_default();
    vl_scene before = s;
    char msg[MSG];
    assert_int_equal(vl_preset_apply(&s, text, "t.ini", msg, sizeof msg), VL_ERR_INPUT);
    for (int i = 0; needles[i]; i++) assert_true(has(msg, needles[i]));
    /* all or nothing: a failed text leaves the scene as it was */
    assert_int_equal(memcmp(&s, &before, sizeof s), 0);
}

static void test_written_default_reads_back_to_same_scene_hash_and_text(void **state)
{
    (void)state;
    vl_scene s = vl_scene_default();
    char a[16384], b[16384], msg[MSG];
    size_t na = vl_preset_write(&s, a, sizeof a);
    assert_true(na > 0 && na < sizeof a);
    vl_scene t = vl_scene_default();
    t.lx_m = 1.0; /* changed, so the text must set it back */
    assert_int_equal(vl_preset_apply(&t, a, "w.ini", msg, sizeof msg), VL_OK);
    assert_true(vl_scene_hash(&t) == vl_scene_hash(&s));
    assert_true(t.lx_m == s.lx_m);
    size_t nb = vl_preset_write(&t, b, sizeof b);
    assert_int_equal(na, nb);
    assert_string_equal(a, b);
    /* the length is reported like snprintf when the buffer is short */
    char small[8];
    assert_int_equal(vl_preset_write(&s, small, sizeof small), na);
}

static void test_every_shipped_preset_parses_checks_and_round_trips(void **state)
{
    (void)state;
    DIR *d = opendir("presets");
    assert_non_null(d);
    int count = 0;
    struct dirent *e;
    while ((e = readdir(d))) {
        size_t n = strlen(e->d_name);
        if (n < 5 || strcmp(e->d_name + n - 4, ".ini")) continue;
        char path[512];
        snprintf(path, sizeof path, "presets/%s", e->d_name);
        FILE *f = fopen(path, "rb");
        assert_non_null(f);
        static char text[65536];
        size_t len = fread(text, 1, sizeof text - 1, f);
        fclose(f);
        text[len] = '\0';
        vl_scene s = vl_scene_default();
        char msg[MSG];
        vl_code c = vl_preset_apply(&s, text, path, msg, sizeof msg);
        if (c != VL_OK) print_error("%s\n", msg);
        assert_int_equal(c, VL_OK);
        c = vl_scene_check(&s, msg, sizeof msg);
        if (c != VL_OK) print_error("%s: %s\n", path, msg);
        assert_int_equal(c, VL_OK);
        char out[16384];
        vl_preset_write(&s, out, sizeof out);
        vl_scene t = vl_scene_default();
        assert_int_equal(vl_preset_apply(&t, out, "written", msg, sizeof msg), VL_OK);
        assert_true(vl_scene_hash(&t) == vl_scene_hash(&s));
        count++;
    }
    closedir(d);
    assert_true(count >= 12); /* docs/presets.md: twelve named presets */
}

static void test_lammps_parity_preset_is_the_peer_scene(void **state)
{
    (void)state;
    FILE *f = fopen("presets/lammps-parity.ini", "rb");
    assert_non_null(f);
    static char text[65536];
    size_t len = fread(text, 1, sizeof text - 1, f);
    fclose(f);
    text[len] = '\0';
    vl_scene s = vl_scene_default();
    char msg[MSG];
    assert_int_equal(vl_preset_apply(&s, text, "lammps-parity.ini", msg, sizeof msg), VL_OK);
    assert_true(s.lx_m == 0.180 && s.ly_m == 0.180);
    assert_int_equal(vl_scene_count(&s, 0), 147);
    assert_int_equal(vl_scene_count(&s, 1), 3285);
    assert_true(s.stiffness_N_m == 4e6);
    assert_int_equal(s.tangential, VL_TANGENTIAL_HISTORY);
    assert_true(fabs(s.tangential_stiffness - 2.0 / 7.0) < 1e-15);
    assert_true(s.tangential_damping == 0.5);
    assert_true(s.friction == 0.2 && s.friction_wall == 0.2);
    assert_true(vl_scene_dt(&s) == 4.17920427950518e-7);
    /* 79,760 steps per drive period */
    assert_true(fabs(1.0 / (s.frequency_Hz * vl_scene_dt(&s)) - 79760.0) < 1e-6);
}

static void test_unit_suffixes_scale_to_si_and_wrong_dimensions_are_refused(void **state)
{
    (void)state;
    vl_scene s = vl_scene_default();
    char msg[MSG];
    assert_int_equal(vl_preset_apply(&s, "[large]\nradius = 3 mm\n[contact]\ncontact_time = 40 us\n"
                                         "[drive]\nfrequency = 0.05 kHz\n[large]\ndensity = 7.8 g/cm3\n",
                                     "u.ini", msg, sizeof msg), VL_OK);
    assert_true(fabs(s.species[0].radius_m - 3e-3) < 1e-18);
    assert_true(fabs(s.contact_time_s - 40e-6) < 1e-20);
    assert_true(fabs(s.frequency_Hz - 50.0) < 1e-12);
    assert_true(fabs(s.species[0].density_kg_m3 - 7800.0) < 1e-9);
    expect_error("[large]\nradius = 4 Hz\n", (const char *[]){ "t.ini:2:", "radius", "wrong dimension", "allowed (0", NULL });
    expect_error("[drive]\ngamma = 3 mm\n", (const char *[]){ "t.ini:2:", "gamma", "takes no unit", NULL });
    expect_error("[box]\nlx = 10 furlongs\n", (const char *[]){ "t.ini:2:", "lx", "unknown unit", NULL });
}

static void test_each_bad_line_is_named_with_file_line_key_and_range(void **state)
{
    (void)state;
    expect_error("[box]\nlx = 0.1\nwidth = 3\n", (const char *[]){ "t.ini:3:", "width", "unknown key", NULL });
    expect_error("# c\n[boxes]\nlx = 1\n", (const char *[]){ "t.ini:3:", "[boxes]", "unknown section", NULL });
    expect_error("lx = 1\n", (const char *[]){ "t.ini:1:", "outside a section", NULL });
    expect_error("[small]\n\nradius = abc\n", (const char *[]){ "t.ini:3:", "radius", "not a number", "allowed (0, 1000] m", NULL });
    expect_error("[large]\nradius = -4 mm\n", (const char *[]){ "t.ini:2:", "radius", "out of range", "allowed (0", NULL });
    expect_error("[large]\ncount = 3.5\n", (const char *[]){ "t.ini:2:", "count", "not an integer", NULL });
    expect_error("[contact]\ntangential = sticky\n", (const char *[]){ "t.ini:2:", "tangential", "coulomb | history", NULL });
    expect_error("[measure]\ngr = yes\n", (const char *[]){ "t.ini:2:", "gr", "none | LL | LL+Ls | all", NULL });
    expect_error("[measure]\nvdist = maybe\n", (const char *[]){ "t.ini:2:", "vdist", "yes or no", NULL });
    expect_error("[run]\nseed = -1\n", (const char *[]){ "t.ini:2:", "seed", "unsigned", NULL });
    expect_error("[drive]\ngamma = nan\n", (const char *[]){ "t.ini:2:", "gamma", "finite", NULL });
    expect_error("[drive]\ngamma = 1e999\n", (const char *[]){ "t.ini:2:", "gamma", "too large", NULL });
    expect_error("[run]\nthreads = 0\n", (const char *[]){ "t.ini:2:", "threads", "allowed an integer in [1, 64]", NULL });
    expect_error("[box]\nlx =\n", (const char *[]){ "t.ini:2:", "empty value", NULL });
}

static void test_syntax_errors_long_lines_and_duplicates_name_their_line(void **state)
{
    (void)state;
    expect_error("[box]\nlx 0.1\n", (const char *[]){ "t.ini:2:", "syntax error", NULL });
    expect_error("[box\nlx = 0.1\n", (const char *[]){ "t.ini:1:", "syntax error", NULL });
    /* a syntax error before a bad value: the earlier line is reported */
    expect_error("[box]\nlx 0.1\nly = -1\n", (const char *[]){ "t.ini:2:", NULL });
    char long_text[600];
    snprintf(long_text, sizeof long_text, "[box]\nlx = 0.1 ; %0400d\n", 0);
    expect_error(long_text, (const char *[]){ "t.ini:2:", "longer than", NULL });
    expect_error("[box]\nlx = 0.1\n\nlx = 0.2\n", (const char *[]){ "t.ini:4:", "given twice", "line 2", NULL });
}

static void test_either_or_pairs_conflict_in_one_text_and_later_assignment_wins(void **state)
{
    (void)state;
    expect_error("[large]\ncount = 10\nvolume_fraction = 0.1\n",
                 (const char *[]){ "t.ini:3:", "conflicts with count", NULL });
    expect_error("[run]\nduration = 2 s\ncycles = 60\n", (const char *[]){ "t.ini:3:", "conflicts", NULL });
    expect_error("[run]\ndt = 1 us\nsteps_per_contact = 30\n", (const char *[]){ "t.ini:3:", NULL });
    expect_error("[contact]\nstiffness = 1e6\ncontact_time = 50 us\n", (const char *[]){ "t.ini:3:", NULL });
    vl_scene s = vl_scene_default();
    char msg[MSG];
    assert_int_equal(vl_preset_apply(&s, "[large]\ncount = 10\n[run]\ndt = 2 us\n", "a", msg, sizeof msg), VL_OK);
    assert_int_equal(vl_scene_count(&s, 0), 10);
    assert_true(vl_scene_dt(&s) == 2e-6);
    /* an override switches the pair to the member it names */
    assert_int_equal(vl_preset_set(&s, "large.volume_fraction=0.132", msg, sizeof msg), VL_OK);
    assert_true(s.species[0].count < 0);
    vl_scene def = vl_scene_default();
    assert_int_equal(vl_scene_count(&s, 0), vl_scene_count(&def, 0));
    assert_int_equal(vl_preset_set(&s, "run.steps_per_contact=25", msg, sizeof msg), VL_OK);
    assert_true(vl_scene_dt(&s) == s.contact_time_s / 25.0);
}

static void test_set_overrides_one_key_and_refuses_malformed_assignments(void **state)
{
    (void)state;
    vl_scene s = vl_scene_default();
    char msg[MSG];
    assert_int_equal(vl_preset_set(&s, "large.radius = 3 mm", msg, sizeof msg), VL_OK);
    assert_true(fabs(s.species[0].radius_m - 3e-3) < 1e-18);
    assert_int_equal(vl_preset_set(&s, "measure.gr=all", msg, sizeof msg), VL_OK);
    assert_int_equal(s.measure.gr, VL_GR_ALL);
    vl_scene before = s;
    static const char *const bad[][2] = {
        { "box.lx", "expected section.key=value" }, { "lx=1", "expected section.key=value" },
        { "box.width=1", "unknown key width" }, { "boxes.lx=1", "unknown section [boxes]" },
        { "box.lx=-1", "out of range" }, { "box.lx=", "empty value" },
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        assert_int_equal(vl_preset_set(&s, bad[i][0], msg, sizeof msg), VL_ERR_INPUT);
        assert_true(has(msg, bad[i][1]));
        assert_int_equal(memcmp(&s, &before, sizeof s), 0);
    }
}

static void test_keys_list_names_every_key_the_writer_writes(void **state)
{
    (void)state;
    vl_scene s = vl_scene_default();
    char text[16384];
    vl_preset_write(&s, text, sizeof text);
    const char *keys = vl_preset_keys();
    char section[64] = "";
    int checked = 0;
    for (char *line = strtok(text, "\n"); line; line = strtok(NULL, "\n")) {
        if (line[0] == '[') {
            snprintf(section, sizeof section, "%.*s", (int)strlen(line) - 2, line + 1);
            continue;
        }
        char key[64], full[160];
        if (sscanf(line, "%63s =", key) != 1) continue;
        snprintf(full, sizeof full, "\n%s.%s ", section, key);
        /* the first key has no newline before it */
        int found = strstr(keys, full) || !strncmp(keys, full + 1, strlen(full) - 1);
        if (!found) print_error("%s.%s missing from vl_preset_keys()\n", section, key);
        assert_true(found);
        checked++;
    }
    assert_true(checked >= 40);
}

/* ------------------------------------------------------------- recording */

static vl_scene small_scene(void)
{
    vl_scene s = vt_scene_counts(6, 40);
    s.lx_m = s.ly_m = 0.04;
    s.seed = 7;
    s.steps_per_contact = 20;
    return s;
}

/* Records a run with a Gamma change, then replays the text in a new world:
 * every hash must match, and a changed value must be caught. */
static void test_recorded_run_with_param_change_replays_to_same_hashes(void **state)
{
    (void)state;
    vl_scene s = small_scene();
    vt_world a = vt_world_must(&s);
    static char rec[65536];
    size_t n = vl_record_write_header(&s, 100, rec, sizeof rec);
    const uint64_t change_at = 250, end_at = 600;
    while (vl_world_steps(a.w) < end_at) {
        uint64_t k = vl_world_steps(a.w);
        if (k == change_at) {
            assert_int_equal(vl_world_set_param(a.w, VL_PARAM_GAMMA, 4.25), VL_OK);
            vl_record_event e = { .kind = VL_RECORD_PARAM, .step = k, .param = VL_PARAM_GAMMA, .value = 4.25 };
            n += vl_record_write_event(&e, rec + n, sizeof rec - n);
        }
        if (k % 100 == 0) {
            vl_record_event e = { .kind = VL_RECORD_HASH, .step = k, .hash = vl_world_hash(a.w) };
            n += vl_record_write_event(&e, rec + n, sizeof rec - n);
        }
        assert_int_equal(vl_world_step(a.w, 50), VL_OK);
    }
    vl_record_event end = { .kind = VL_RECORD_END, .step = end_at, .hash = vl_world_hash(a.w) };
    n += vl_record_write_event(&end, rec + n, sizeof rec - n);
    assert_true(n < sizeof rec);

    for (int tamper = 0; tamper < 2; tamper++) {
        static char text[65536];
        memcpy(text, rec, n + 1);
        if (tamper) {
            /* the Gamma of the change, 4.25 -> 4.26: the hash after it must differ */
            char *p = strstr(text, "param gamma 4.25");
            assert_non_null(p);
            p[strlen("param gamma 4.2")] = '6';
        }
        vl_record_reader r;
        vl_scene rs;
        char msg[MSG];
        assert_int_equal(vl_record_open(&r, text, "rec", &rs, msg, sizeof msg), VL_OK);
        assert_true(vl_scene_hash(&rs) == vl_scene_hash(&s));
        assert_true(r.hash_every == 100);
        vt_world b = vt_world_must(&rs);
        int hashes = 0, mismatches = 0, params = 0;
        for (;;) {
            vl_record_event e;
            vl_code c = vl_record_next(&r, &e, msg, sizeof msg);
            if (c != VL_OK) print_error("%s\n", msg);
            assert_int_equal(c, VL_OK);
            assert_true(e.step >= vl_world_steps(b.w));
            assert_int_equal(vl_world_step(b.w, e.step - vl_world_steps(b.w)), VL_OK);
            if (e.kind == VL_RECORD_PARAM) {
                assert_int_equal(vl_world_set_param(b.w, e.param, e.value), VL_OK);
                params++;
                continue;
            }
            hashes++;
            mismatches += vl_world_hash(b.w) != e.hash;
            if (e.kind == VL_RECORD_END) break;
        }
        assert_int_equal(params, 1);
        assert_int_equal(hashes, 7); /* steps 0..500 every 100, and the end */
        if (tamper) assert_true(mismatches >= 3); /* 300, 400, 500, end */
        else assert_int_equal(mismatches, 0);
        vt_world_free(&b);
    }
    vt_world_free(&a);
}

static void test_recording_reader_refuses_damaged_text_naming_the_line(void **state)
{
    (void)state;
    vl_scene s = small_scene();
    static char head[32768];
    size_t n = vl_record_write_header(&s, 10, head, sizeof head);
    int head_lines = 0;
    for (size_t i = 0; i < n; i++) head_lines += head[i] == '\n';
    static const char *const bodies[][2] = {
        { "step 10 hash 12345\nend 20 hash 0000000000000000\n", "not 16 hex digits" },
        { "step 20 hash 0000000000000000\nstep 10 hash 0000000000000000\n", "comes after step 20" },
        { "step 10 param spin 1\n", "unknown parameter 'spin'" },
        { "step 10 param gamma x\n", "not a finite number" },
        { "step 10 hash 0000000000000000\n", "without an 'end" },
        { "stride 10 hash 0000000000000000\n", "expected 'step N" },
        { "step 10 dance\n", "unknown event" },
    };
    for (size_t k = 0; k < sizeof bodies / sizeof bodies[0]; k++) {
        static char text[40000];
        snprintf(text, sizeof text, "%s%s", head, bodies[k][0]);
        vl_record_reader r;
        vl_scene rs;
        char msg[MSG];
        assert_int_equal(vl_record_open(&r, text, "rec", &rs, msg, sizeof msg), VL_OK);
        vl_code c = VL_OK;
        vl_record_event e;
        while (c == VL_OK && !r.ended) c = vl_record_next(&r, &e, msg, sizeof msg);
        assert_int_equal(c, VL_ERR_INPUT);
        assert_true(has(msg, bodies[k][1]));
        assert_true(has(msg, "rec:"));
    }
    /* an edited scene no longer matches its scene_hash */
    static char text[40000];
    snprintf(text, sizeof text, "%s", head);
    char *g = strstr(text, "gamma = ");
    assert_non_null(g);
    g[strlen("gamma = ")] = '4';
    vl_record_reader r;
    vl_scene rs;
    char msg[MSG];
    assert_int_equal(vl_record_open(&r, text, "rec", &rs, msg, sizeof msg), VL_ERR_INPUT);
    assert_true(has(msg, "hashes to"));
    /* another version is refused as such */
    snprintf(text, sizeof text, "%s", head);
    char *v = strstr(text, "version " VL_VERSION);
    assert_non_null(v);
    v[strlen("version ")] = '9';
    assert_int_equal(vl_record_open(&r, text, "rec", &rs, msg, sizeof msg), VL_ERR_SNAPSHOT);
    assert_true(has(msg, "this is version"));
    (void)head_lines;
}

/* Sets key k of s to v (the field's own type) with its pair switched to k. */
static void put_active(vl_scene *s, const key_def *k, double v)
{
    vl__key_select(s, k);
    vl__key_put(s, k, 0, v);
}

/* Expects vl_scene_check to refuse s naming k's field, its value and "out of range". */
static void expect_range_error(const vl_scene *s, const key_def *k, double v)
{
    char msg[VL_MSG_LEN], field[64], value[64];
    snprintf(field, sizeof field, "%s.%s = ", k->section, k->name);
    snprintf(value, sizeof value, k->kind == KK_REAL ? "%g" : "%.15g", v);
    vl_code c = vl_scene_check(s, msg, sizeof msg);
    if (c != VL_ERR_INPUT || !strstr(msg, field) || !strstr(msg, value) ||
        !strstr(msg, "out of range"))
        print_error("%s%s: check gave %d, \"%s\"\n", field, value, (int)c, msg);
    assert_int_equal(c, VL_ERR_INPUT);
    assert_non_null(strstr(msg, field));
    assert_non_null(strstr(msg, value));
    assert_non_null(strstr(msg, "out of range"));
}

/* The scene check reads its ranges from the key table: for a scene built in
 * C (no INI text), every key set just beyond either end of its table range,
 * or to a choice or yes/no value that does not exist, is refused by
 * vl_scene_check with a message naming the key and the value. */
static void test_every_table_range_is_enforced_by_scene_check_of_a_c_scene(void **state)
{
    (void)state;
    int checked = 0;
    for (size_t i = 0; i < VL_KEY_COUNT; i++) {
        const key_def *k = &vl__keys[i];
        const vl_scene def = vl_scene_default();
        vl_scene s = def;
        switch (k->kind) {
        case KK_U64: continue; /* every seed is allowed */
        case KK_BOOL: put_active(&s, k, 2.0); expect_range_error(&s, k, 2.0); checked++; continue;
        case KK_ENUM: {
            int n = 0;
            while (k->enums[n]) n++;
            put_active(&s, k, n);
            expect_range_error(&s, k, n);
            checked++;
            continue;
        }
        case KK_REAL: case KK_INT: case KK_I64: break;
        }
        const int integer = k->kind != KK_REAL;
        const double above = integer ? k->hi + 1.0 : nextafter(k->hi, INFINITY);
        put_active(&s, k, above);
        expect_range_error(&s, k, above);
        /* below: the bound itself where it is open, else the next value down;
         * a count below 0 is not a count (the pair then uses volume_fraction) */
        if (k->is_switch && integer) { checked++; continue; }
        const double below = k->lo_open ? k->lo : integer ? k->lo - 1.0 : nextafter(k->lo, -INFINITY);
        if (k->is_switch && below == 0.0) { checked++; continue; } /* 0 is "not given" */
        s = def;
        put_active(&s, k, below);
        expect_range_error(&s, k, below);
        checked++;
    }
    printf("  %d keys' ranges refused by vl_scene_check\n", checked);
    assert_int_equal(checked, VL_KEY_COUNT - 1); /* all but run.seed */

    /* species 2 and 3, which no preset names, go through the [large] rows */
    vl_scene s = vl_scene_default();
    s.n_species = 3;
    s.species[2] = s.species[1];
    s.species[2].density_kg_m3 = -1.0;
    char msg[VL_MSG_LEN];
    assert_int_equal(vl_scene_check(&s, msg, sizeof msg), VL_ERR_INPUT);
    printf("  %s\n", msg);
    assert_non_null(strstr(msg, "species2.density = -1 kg/m^3 is out of range: allowed (0, 1000000] kg/m^3"));
    /* a NaN is out of every range, and the message says which field */
    s = vl_scene_default();
    s.measure.vdist_range = NAN;
    assert_int_equal(vl_scene_check(&s, msg, sizeof msg), VL_ERR_INPUT);
    assert_non_null(strstr(msg, "measure.vdist_range = nan"));
}

/* measure.gr_rmax is held to half the box only when G(r) is measured: a box
 * smaller than twice the default range runs without G(r) as it is. */
static void test_gr_range_is_checked_only_when_gr_is_measured(void **state)
{
    (void)state;
    char msg[VL_MSG_LEN];
    vl_scene s = vl_scene_default();
    s.lx_m = s.ly_m = 1.5 * s.measure.gr_rmax_m; /* half the box is below the range */
    s.measure.gr = VL_GR_NONE;
    s.measure.depletion_fit = false; /* it needs G(r) */
    assert_int_equal(vl_scene_check(&s, msg, sizeof msg), VL_OK);
    s.measure.gr = VL_GR_LL;
    assert_int_equal(vl_scene_check(&s, msg, sizeof msg), VL_ERR_INPUT);
    assert_non_null(strstr(msg, "measure.gr_rmax"));
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_written_default_reads_back_to_same_scene_hash_and_text),
        cmocka_unit_test(test_every_shipped_preset_parses_checks_and_round_trips),
        cmocka_unit_test(test_lammps_parity_preset_is_the_peer_scene),
        cmocka_unit_test(test_unit_suffixes_scale_to_si_and_wrong_dimensions_are_refused),
        cmocka_unit_test(test_each_bad_line_is_named_with_file_line_key_and_range),
        cmocka_unit_test(test_syntax_errors_long_lines_and_duplicates_name_their_line),
        cmocka_unit_test(test_either_or_pairs_conflict_in_one_text_and_later_assignment_wins),
        cmocka_unit_test(test_set_overrides_one_key_and_refuses_malformed_assignments),
        cmocka_unit_test(test_keys_list_names_every_key_the_writer_writes),
        cmocka_unit_test(test_every_table_range_is_enforced_by_scene_check_of_a_c_scene),
        cmocka_unit_test(test_gr_range_is_checked_only_when_gr_is_measured),
        cmocka_unit_test(test_recorded_run_with_param_change_replays_to_same_hashes),
        cmocka_unit_test(test_recording_reader_refuses_damaged_text_naming_the_line),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
