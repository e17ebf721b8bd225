/* matrix_text.h: plain-text dense matrices: one row per line, numbers separated by blanks.
 *
 * Lines whose first non-blank character is '#' are comments; blank lines are skipped. Every row
 * must have the same number of values; numbers are strict (formats/textscan.h: no NaN, inf or
 * hex). This is the format of the reference GPDM files (%.16e) and of `gpmgm fit --matrix`. The
 * writer prints each value with gpm_str_putd (shortest round-trip form), separated by one space. */
#ifndef GPM_MATRIX_TEXT_H
#define GPM_MATRIX_TEXT_H

#include <stddef.h>
#include "matrix.h"
#include "strbuf.h"

/* Largest number of values accepted in one matrix (rows x cols). */
#define GPM_MATRIX_TEXT_MAX_VALUES ((size_t)1 << 28)

/* Parse len bytes of text (path names it in messages) into *m (initialised here; free with
 * gpm_mat_destroy). Returns 0, GPM_EDATA ("path:line: expected ..., found ...": a bad number,
 * a ragged row, no rows at all) or GPM_ENOMEM. On failure *m is empty. */
int gpm_matrix_text_parse(const char *path, const char *buf, size_t len, gpm_mat_t *m) GPM_RESULT_USED;
/* Read the file at path (gzip transparent, "-" for standard input) with gpm_matrix_text_parse.
 * Adds GPM_EIO for an unreadable file. */
int gpm_matrix_text_read(const char *path, gpm_mat_t *m) GPM_RESULT_USED;
/* Append m as text to s. Returns 0, GPM_ENOMEM, or GPM_EDATA for a non-finite value. */
int gpm_matrix_text_format(gpm_str_t *s, const gpm_mat_t *m) GPM_RESULT_USED;
/* Write m to path atomically (gpm_file_save; ".gz" compresses). Returns 0 or a gpm status. */
int gpm_matrix_text_write(const char *path, const gpm_mat_t *m) GPM_RESULT_USED;

#endif
