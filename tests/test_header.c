/* test_header.c -- core/vlayer.h says what is true: its usage example
 * compiles and runs (the Makefile cuts it out of the header's opening
 * comment into vlayer_example.inc), the version and layout its recording
 * example shows are this build's, and vl_version() is the header's. */
#include "vlayer.h"

#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <setjmp.h>
#include <cmocka.h>

#include "vlayer_example.h"

/* The header's example, verbatim: 0 when every call it makes succeeded. */
static int header_example(void)
{
#include "vlayer_example.inc"
}

static void test_header_usage_example_compiles_and_runs(void **state)
{
    (void)state;
    assert_int_equal(header_example(), 0);
}

static void test_header_recording_example_shows_this_version_and_layout(void **state)
{
    (void)state;
    assert_string_equal(EXAMPLE_VERSION, VL_VERSION);
    assert_int_equal(EXAMPLE_LAYOUT, VL_LAYOUT_VERSION);
}

static void test_runtime_version_is_the_headers(void **state)
{
    (void)state;
    assert_non_null(vl_version());
    assert_string_equal(vl_version(), VL_VERSION);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_header_usage_example_compiles_and_runs),
        cmocka_unit_test(test_header_recording_example_shows_this_version_and_layout),
        cmocka_unit_test(test_runtime_version_is_the_headers),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
