#include "matrix.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

int gpm_mat_init(gpm_mat_t *m, int rows, int cols)
{
    m->rows = m->cols = m->ld = 0;
    m->data = NULL;
    if (rows < 0 || cols < 0) return gpm_error(GPM_EUSAGE, "negative matrix size %d x %d", rows, cols);
    if ((size_t)rows * (size_t)cols > 0) {
        m->data = gpm_calloc((size_t)rows * (size_t)cols, sizeof(double));
        if (!m->data) return GPM_ENOMEM;
    }
    m->rows = rows;
    m->cols = cols;
    m->ld = rows > 0 ? rows : 1;
    return 0;
}

void gpm_mat_destroy(gpm_mat_t *m)
{
    if (!m) return;
    free(m->data);
    m->data = NULL;
    m->rows = m->cols = m->ld = 0;
}

int gpm_mat_dup(gpm_mat_t *dst, const gpm_mat_t *src)
{
    int rc = gpm_mat_init(dst, src->rows, src->cols);
    if (rc < 0) return rc;
    for (int j = 0; j < src->cols; j++)
        memcpy(dst->data + (size_t)j * (size_t)dst->ld, src->data + (size_t)j * (size_t)src->ld,
               (size_t)src->rows * sizeof(double));
    return 0;
}

int gpm_mat_all_finite(const gpm_mat_t *m)
{
    for (int j = 0; j < m->cols; j++)
        for (int i = 0; i < m->rows; i++)
            if (!isfinite(GPM_AT(m, i, j))) return 0;
    return 1;
}
