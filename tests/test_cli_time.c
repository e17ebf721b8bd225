/* test_cli_time.c: the CLI's one reading of time flags (src/cli/cli.h): "1.5s" or frames, and the
 * seconds turned into frames once the model's frame rate is known. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <stdio.h>

#include "cli.h"

static void test_time_frames(void **state)
{
    (void)state;
    int f = 7, fr = -2;
    double s = 0;
    assert_int_equal(gpm_cli_time_opt("test", "lead", "1.5s", 0, 100, 10, &f, &s), 0);
    assert_int_equal(f, 7); /* seconds leave the frames as they were */
    assert_true(s == 1.5);
    assert_int_equal(gpm_cli_time_frames(s, 1.0 / 30, 0, &f), 0);
    assert_int_equal(f, 45);
    assert_int_equal(gpm_cli_time_opt("test", "lead", "12", 0, 100, 10, &fr, &s), 0);
    assert_int_equal(fr, 12);
    assert_true(s < 0);
    assert_int_equal(gpm_cli_time_frames(s, 1.0 / 30, 0, &fr), 0);
    assert_int_equal(fr, 12); /* given in frames: untouched */
    /* rounded, and never below the flag's least count */
    assert_int_equal(gpm_cli_time_frames(0.01, 1.0 / 30, 1, &f), 0);
    assert_int_equal(f, 1);
    assert_int_equal(gpm_cli_time_frames(0.01, 1.0 / 30, 0, &f), 0);
    assert_int_equal(f, 0);
    assert_int_equal(gpm_cli_time_frames(0.05, 0.1, 0, &f), 0);
    assert_int_equal(f, 1); /* 0.5 frames rounds away from zero */
    /* a model that does not record its rate */
    f = 3;
    assert_int_equal(gpm_cli_time_frames(1.0, 0, 0, &f), -1);
    assert_int_equal(f, 3);
    assert_int_equal(gpm_cli_time_frames(-1, 0, 0, &f), 0);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_time_frames),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
