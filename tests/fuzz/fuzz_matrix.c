/* fuzz_matrix.c: libFuzzer target for the text matrix reader (gpm_matrix_text_parse, from memory).
 *
 * A matrix that parses has rows and columns, finite values, and survives format + parse bit for
 * bit (gpm_str_putd is round-trip; GPM_FUZZ_LAX=1 skips that). On failure the matrix is empty. */
#include "fuzz_common.h"

#include "matrix.h"
#include "matrix_text.h"
#include "strbuf.h"

int LLVMFuzzerInitialize(int *argc, char ***argv)
{
    (void)argc;
    (void)argv;
    fuzz_setup();
    return 0;
}

int LLVMFuzzerTestOneInput(const uint8_t *data, size_t size)
{
    static const char *path = "fuzz-input.txt";
    gpm_mat_t m = {-7, -7, -7, (double *)(uintptr_t)1}; /* must be reset on every path */
    if (size > FUZZ_MAX_INPUT) return 0;
    gpm_error_clear();
    int rc = gpm_matrix_text_parse(path, (const char *)data, size, &m);
    if (rc < 0) {
        fuzz_check_failure(rc, m.data, path);
        FUZZ_CHECK(m.rows == 0 && m.cols == 0, "failed parse left a %d x %d matrix", m.rows, m.cols);
        if (m.data == NULL) gpm_mat_destroy(&m);
        return 0;
    }
    FUZZ_CHECK(rc == 0, "status %d", rc);
    FUZZ_CHECK(m.rows >= 1 && m.cols >= 1 && m.ld >= m.rows && m.data != NULL, "%d x %d ld %d",
               m.rows, m.cols, m.ld);
    if (m.rows < 1 || m.cols < 1 || !m.data) return 0;
    /* reading every element lets ASan catch a data array shorter than rows x cols */
    for (int j = 0; j < m.cols; j++)
        for (int i = 0; i < m.rows; i++) FUZZ_CHECK(isfinite(GPM_AT(&m, i, j)), "(%d,%d) not finite", i, j);
    if (!fuzz_lax) {
        gpm_str_t s = GPM_STR_INIT;
        gpm_mat_t b = GPM_MAT_INIT;
        int rc1 = gpm_matrix_text_format(&s, &m);
        FUZZ_CHECK(rc1 == 0 || rc1 == GPM_ENOMEM, "a parsed matrix cannot be formatted: %s", gpm_last_error());
        if (rc1 == 0) {
            int rc2 = gpm_matrix_text_parse("roundtrip.txt", s.s, s.l, &b);
            FUZZ_CHECK(rc2 == 0, "formatted matrix does not parse: %s", gpm_last_error());
            if (rc2 == 0) {
                FUZZ_CHECK(b.rows == m.rows && b.cols == m.cols, "%dx%d -> %dx%d", m.rows, m.cols, b.rows, b.cols);
                for (int j = 0; j < m.cols && j < b.cols; j++)
                    for (int i = 0; i < m.rows && i < b.rows; i++)
                        FUZZ_CHECK(memcmp(&GPM_AT(&m, i, j), &GPM_AT(&b, i, j), sizeof(double)) == 0,
                                   "(%d,%d) %.17g -> %.17g", i, j, GPM_AT(&m, i, j), GPM_AT(&b, i, j));
            }
        }
        gpm_mat_destroy(&b);
        gpm_str_free(&s);
    }
    gpm_mat_destroy(&m);
    return 0;
}
