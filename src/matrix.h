/* matrix.h: the one dense matrix type (column-major, as LAPACK wants it). */
#ifndef GPM_MATRIX_H
#define GPM_MATRIX_H

#include <stddef.h>
#include "util.h"

typedef struct {
    int rows, cols;
    int ld;       /* leading dimension (>= rows) */
    double *data; /* owned; element (i,j) at data[j*ld + i] */
} gpm_mat_t;

#define GPM_MAT_INIT {0, 0, 0, NULL}
#define GPM_AT(m, i, j) ((m)->data[(size_t)(j) * (size_t)(m)->ld + (size_t)(i)])

/* Allocate a zeroed rows x cols matrix (ld = rows). Returns 0 or GPM_ENOMEM. Free with
 * gpm_mat_destroy. A 0 x n matrix is valid and owns no data. */
int gpm_mat_init(gpm_mat_t *m, int rows, int cols) GPM_RESULT_USED;
/* Free the data and reset to GPM_MAT_INIT; accepts an already-destroyed matrix. */
void gpm_mat_destroy(gpm_mat_t *m);
/* dst = deep copy of src (dst must be uninitialised or destroyed). */
int gpm_mat_dup(gpm_mat_t *dst, const gpm_mat_t *src) GPM_RESULT_USED;
/* 1 when every element is finite. */
int gpm_mat_all_finite(const gpm_mat_t *m);

#endif
