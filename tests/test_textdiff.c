/* test_textdiff.c: the numeric text comparison behind `gpmgm diff` on clips and eval lines
 * (formats/textdiff.h): text exact, numbers within the tolerance, every difference named up to max. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <string.h>

#include "textdiff.h"

static int td(const char *a, const char *b, double tol, double rtol, char *msg, size_t n)
{
    return gpm_text_diff(a, strlen(a), b, strlen(b), tol, rtol, 1, msg, n);
}

static void test_numbers_within_tolerance(void **state)
{
    (void)state;
    char msg[256];
    assert_int_equal(td("OFFSET 1.000000 -5.0 2e-3\n", "OFFSET 1.000001 -5.0000004 0.002\n", 1e-5, 0, msg, sizeof msg), 0);
    assert_int_equal(td("x=0.5\n", "x=0.50002\n", 1e-5, 0, msg, sizeof msg), 1);
    assert_string_equal(msg, "line 1, number 1: 0.5 vs 0.50002 (|diff| 2e-05 > 1e-05 = atol 1e-05 + rtol 0 x |b|)");
    /* relative: 1e6 vs 1e6 + 1 is within 1e-5 of |b|; near zero the absolute part decides */
    assert_int_equal(td("1000000\n", "1000001\n", 0, 1e-5, msg, sizeof msg), 0);
    assert_int_equal(td("1\n", "1.001\n", 0, 1e-5, msg, sizeof msg), 1);
    assert_non_null(strstr(msg, "rtol 1e-05"));
    assert_int_equal(td("0.0017\n", "-0.0003\n", 0.01, 1, msg, sizeof msg), 0);
    /* the count of numbers is structure: 3 numbers vs 2 */
    assert_int_equal(td("a 1 2 3\n", "a 1 2\n", 1, 0, msg, sizeof msg), 1);
    assert_int_equal(gpm_text_diff("a", 1, "a", 1, -1, 0, 1, msg, sizeof msg), GPM_EUSAGE);
    assert_int_equal(gpm_text_diff("a", 1, "a", 1, 0, -1, 1, msg, sizeof msg), GPM_EUSAGE);
}

static void test_text_exact(void **state)
{
    (void)state;
    char msg[256];
    assert_int_equal(td("JOINT LeftLeg\n", "JOINT LeftKnee\n", 1e9, 0, msg, sizeof msg), 1);
    assert_string_equal(msg, "line 1: 'LeftLeg' vs 'LeftKnee'");
    /* digits inside names are text, so a huge tolerance does not hide a renamed joint */
    assert_int_equal(td("JOINT Spine1\n", "JOINT Spine2\n", 1e9, 0, msg, sizeof msg), 1);
    assert_int_equal(td("v1.2.3\n", "v1.2.4\n", 1e9, 0, msg, sizeof msg), 1);
    assert_int_equal(td("plaus_3dof=nan\n", "plaus_3dof=nan\n", 0, 0, msg, sizeof msg), 0);
    assert_int_equal(td("k=nan\n", "k=0.5\n", 1e9, 0, msg, sizeof msg), 1);
    assert_int_equal(td("a\tb\n", "a b\n", 0, 0, msg, sizeof msg), 1);
}

static void test_lines(void **state)
{
    (void)state;
    char msg[256];
    assert_int_equal(td("a\nb\n", "a\nb\nc\n", 0, 0, msg, sizeof msg), 1);
    assert_string_equal(msg, "line 3: only in the second file");
    assert_int_equal(td("a\nb\nc\n", "a\nb\n", 0, 0, msg, sizeof msg), 1);
    assert_string_equal(msg, "line 3: only in the first file");
    assert_int_equal(td("a\n1\n", "a\n1", 0, 0, msg, sizeof msg), 1);
    assert_int_equal(td("Frames: 46\n", "Frames: 47\n", 0.5, 0, msg, sizeof msg), 1);
    assert_int_equal(td("", "", 0, 0, msg, sizeof msg), 0);
    assert_int_equal(td("same\n", "same\n", 0, 0, NULL, 0), 0);
}

static void test_every_difference(void **state)
{
    (void)state;
    char msg[1024];
    const char *a = "Frames: 3\n1 2 3\n4 5 6\nJOINT Hips 7\n", *b = "Frames: 3\n1 2.5 3.5\n4 5 6\nJOINT Hip 7\nx\ny\n";
    /* two numbers on line 2, the text of line 4, the two lines only b has: 4 differences */
    assert_int_equal(gpm_text_diff(a, strlen(a), b, strlen(b), 0.1, 0, 100, msg, sizeof msg), 4);
    assert_string_equal(msg, "line 2, number 2: 2 vs 2.5 (|diff| 0.5 > 0.1 = atol 0.1 + rtol 0 x |b|)\n"
                             "line 2, number 3: 3 vs 3.5 (|diff| 0.5 > 0.1 = atol 0.1 + rtol 0 x |b|)\n"
                             "line 4: 'Hips 7' vs 'Hip 7'\n"
                             "lines 5-6: only in the second file");
    /* max stops the comparison; a short buffer still holds whole leading lines */
    assert_int_equal(gpm_text_diff(a, strlen(a), b, strlen(b), 0.1, 0, 2, msg, sizeof msg), 2);
    assert_null(strstr(msg, "line 4"));
    char small[20];
    assert_int_equal(gpm_text_diff(a, strlen(a), b, strlen(b), 0.1, 0, 100, small, sizeof small), 4);
    assert_int_equal(strlen(small), sizeof small - 1);
    assert_int_equal(gpm_text_diff(a, strlen(a), a, strlen(a), 0, 0, 100, msg, sizeof msg), 0);
    assert_string_equal(msg, "");
    assert_int_equal(gpm_text_diff("a", 1, "a", 1, 0, 0, 0, msg, sizeof msg), GPM_EUSAGE);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_numbers_within_tolerance),
        cmocka_unit_test(test_text_exact),
        cmocka_unit_test(test_lines),
        cmocka_unit_test(test_every_difference),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
