/* test_matrix_text.c: the plain-text matrix reader and writer. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <unistd.h>

#include "matrix_text.h"

static int parse(const char *text, gpm_mat_t *m) { return gpm_matrix_text_parse("t.txt", text, strlen(text), m); }

static void test_parse_ok(void **state)
{
    (void)state;
    gpm_mat_t m;
    const char *text = "# a comment\n  1 2.5 -3e-2\r\n\n\t4  5 6\n# another\n7 8 9";
    assert_int_equal(parse(text, &m), 0);
    assert_int_equal(m.rows, 3);
    assert_int_equal(m.cols, 3);
    assert_true(GPM_AT(&m, 0, 1) == 2.5);
    assert_true(GPM_AT(&m, 0, 2) == -3e-2);
    assert_true(GPM_AT(&m, 1, 0) == 4.0);
    assert_true(GPM_AT(&m, 2, 2) == 9.0);
    gpm_mat_destroy(&m);
    /* one long row (the reference gradient file's shape) */
    assert_int_equal(parse(" 1.0000000000000000e+00 -2.5e+01\n", &m), 0);
    assert_int_equal(m.rows, 1);
    assert_int_equal(m.cols, 2);
    gpm_mat_destroy(&m);
}

static void test_parse_errors(void **state)
{
    (void)state;
    gpm_mat_t m;
    assert_int_equal(parse("1 2 3\n4 5\n", &m), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "t.txt:2:"));
    assert_non_null(strstr(gpm_last_error(), "expected 3 values as on line 1, found 2"));
    assert_null(m.data);
    assert_int_equal(parse("1 2\n3 nan\n", &m), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "t.txt:2: expected a number, found 'nan'"));
    assert_int_equal(parse("1 0x10\n", &m), GPM_EDATA);
    assert_int_equal(parse("1 2x\n", &m), GPM_EDATA);
    assert_int_equal(parse("1 1e999\n", &m), GPM_EDATA);
    assert_int_equal(parse("# only comments\n\n", &m), GPM_EDATA);
    assert_non_null(strstr(gpm_last_error(), "expected at least one row"));
    assert_int_equal(parse("", &m), GPM_EDATA);
    assert_int_equal(gpm_matrix_text_read("/nonexistent/dir/m.txt", &m), GPM_EIO);
}

static void test_roundtrip(void **state)
{
    (void)state;
    gpm_mat_t m, r;
    assert_int_equal(gpm_mat_init(&m, 4, 3), 0);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 3; j++) GPM_AT(&m, i, j) = sin(1.0 + i * 3 + j) * pow(10.0, i * 40 - 60);
    GPM_AT(&m, 0, 0) = -0.0;
    GPM_AT(&m, 1, 1) = 0.1;
    char path[64];
    snprintf(path, sizeof path, "/tmp/test_matrix_text_%ld.tmp", (long)getpid());
    assert_int_equal(gpm_matrix_text_write(path, &m), 0);
    assert_int_equal(gpm_matrix_text_read(path, &r), 0);
    assert_int_equal(r.rows, 4);
    assert_int_equal(r.cols, 3);
    for (int i = 0; i < 4; i++)
        for (int j = 0; j < 3; j++) assert_memory_equal(&GPM_AT(&m, i, j), &GPM_AT(&r, i, j), sizeof(double));
    gpm_str_t s = GPM_STR_INIT;
    assert_int_equal(gpm_matrix_text_format(&s, &m), 0);
    assert_non_null(strstr(s.s, "0.1 "));
    assert_true(strncmp(s.s, "-0 ", 3) == 0);
    gpm_str_free(&s);
    GPM_AT(&m, 2, 2) = INFINITY;
    assert_int_equal(gpm_matrix_text_write(path, &m), GPM_EDATA);
    remove(path);
    gpm_mat_destroy(&m);
    gpm_mat_destroy(&r);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_parse_ok),
        cmocka_unit_test(test_parse_errors),
        cmocka_unit_test(test_roundtrip),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
