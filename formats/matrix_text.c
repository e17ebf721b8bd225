/* matrix_text.c: plain-text matrix reader and writer. Rows are collected row-major while the
 * width is not yet known, then transposed once into the column-major gpm_mat_t. */
#include "matrix_text.h"

#include <stdlib.h>
#include <string.h>

#include "fileio.h"
#include "textscan.h"

int gpm_matrix_text_parse(const char *path, const char *buf, size_t len, gpm_mat_t *m)
{
    gpm_scan_t sc;
    double *v = NULL;
    size_t n = 0, cap = 0;
    long rows = 0, cols = -1, first_line = 0;
    int rc = 0;
    m->rows = m->cols = m->ld = 0;
    m->data = NULL;
    gpm_scan_init(&sc, path, buf, len);
    while (gpm_scan_next_content(&sc)) {
        long k = 0;
        while (!gpm_scan_at_eol(&sc)) {
            double x;
            if ((rc = gpm_scan_double(&sc, &x, "a number")) < 0) goto fail;
            if (n == cap) {
                if (cap >= GPM_MATRIX_TEXT_MAX_VALUES) {
                    rc = gpm_scan_error(&sc, "expected at most %zu values in a matrix, found more",
                                        (size_t)GPM_MATRIX_TEXT_MAX_VALUES);
                    goto fail;
                }
                size_t nc = cap ? cap * 2 : 1024;
                double *t = gpm_realloc(v, nc, sizeof *v);
                if (!t) {
                    rc = GPM_ENOMEM;
                    goto fail;
                }
                v = t;
                cap = nc;
            }
            v[n++] = x;
            k++;
        }
        if (cols < 0) {
            cols = k;
            first_line = sc.line;
        } else if (k != cols) {
            rc = gpm_scan_error(&sc, "expected %ld values as on line %ld, found %ld", cols, first_line, k);
            goto fail;
        }
        if (++rows > 0x7fffffffL) {
            rc = gpm_scan_error(&sc, "expected fewer than 2^31 rows");
            goto fail;
        }
        gpm_scan_eol(&sc);
    }
    if (rows == 0) {
        rc = gpm_error(GPM_EDATA, "%s:%ld: expected at least one row of numbers, found none", path, sc.line);
        goto fail;
    }
    if ((rc = gpm_mat_init(m, (int)rows, (int)cols)) < 0) goto fail;
    for (long i = 0; i < rows; i++)
        for (long j = 0; j < cols; j++) GPM_AT(m, i, j) = v[(size_t)i * (size_t)cols + (size_t)j];
    free(v);
    return 0;
fail:
    free(v);
    gpm_mat_destroy(m);
    return rc;
}

int gpm_matrix_text_read(const char *path, gpm_mat_t *m)
{
    char *buf;
    size_t len;
    m->rows = m->cols = m->ld = 0;
    m->data = NULL;
    int rc = gpm_file_slurp(path, &buf, &len);
    if (rc < 0) return rc;
    rc = gpm_matrix_text_parse(path, buf, len, m);
    free(buf);
    return rc;
}

int gpm_matrix_text_format(gpm_str_t *s, const gpm_mat_t *m)
{
    int rc;
    for (int i = 0; i < m->rows; i++) {
        for (int j = 0; j < m->cols; j++) {
            if (j && (rc = gpm_str_putc(s, ' ')) < 0) return rc;
            if ((rc = gpm_str_putd(s, GPM_AT(m, i, j))) < 0)
                return gpm_error(rc, "matrix element (%d, %d) is not finite", i + 1, j + 1);
        }
        if ((rc = gpm_str_putc(s, '\n')) < 0) return rc;
    }
    return 0;
}

int gpm_matrix_text_write(const char *path, const gpm_mat_t *m)
{
    gpm_str_t s = GPM_STR_INIT;
    int rc = gpm_matrix_text_format(&s, m);
    if (rc == 0) rc = gpm_file_save(path, s.s ? s.s : "", s.l);
    gpm_str_free(&s);
    return rc;
}
