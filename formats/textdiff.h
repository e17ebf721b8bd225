/* textdiff.h: numeric comparison of two text files (BVH clips, index.tsv, eval lines).
 *
 * The files agree when they have the same lines and each pair of lines is the same text but for
 * its numbers, which must agree within a tolerance: joint names, keywords, column headers,
 * separators and the count of numbers are compared exactly, so a renamed joint or key, a dropped
 * column or a missing frame is a difference however small the tolerance. A number is
 * [+-]digits[.digits][e[+-]digits] (or starting at the point) not preceded by a letter, digit, '_'
 * or '.', so "x2", "LeftUpLeg1" and "v1.2.3" stay text; "nan" and "inf" are text too. The model
 * file has its own structural comparison (model.h: gpm_model_diff). */
#ifndef GPM_TEXTDIFF_H
#define GPM_TEXTDIFF_H

#include <stddef.h>
#include "util.h"

/* Compare texts a (la bytes) and b (lb bytes): numbers x of a and y of b agree when
 * |x - y| <= tol + rtol |y|, the model diff's rule. Returns the number of differences found, up to
 * max (>= 1; the comparison stops there), 0 when the texts agree, each difference a line of msg
 * (if msgsize > 0; as many as fit), e.g.
 * "line 12, number 3: 0.5 vs 0.50001 (|diff| 1e-05 > 1e-06 = atol 1e-06 + rtol 0 x |b|)" or
 * "line 3: 'Hips {' vs 'Hip {'". Every number of a line is compared; a text difference is the
 * last one counted on its line (past it the lines no longer align); lines only one file has are
 * one difference ("lines 40-52: only in the first file"). GPM_EUSAGE for a negative or NaN
 * tolerance or max < 1. */
int gpm_text_diff(const char *a, size_t la, const char *b, size_t lb, double tol, double rtol, int max, char *msg,
                  size_t msgsize);

#endif
