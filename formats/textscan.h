/* textscan.h: the line-tracking cursor every text reader in formats/ parses with.
 *
 * It knows path and line, so every diagnostic reads "path:line: expected X, found Y". Lines may end
 * in LF, CRLF or CR (mixed within a file); spaces and tabs separate tokens. Numbers are parsed
 * strictly: no NaN/inf/hex, no trailing junk, finite results only. */
#ifndef GPM_TEXTSCAN_H
#define GPM_TEXTSCAN_H

#include <stddef.h>
#include "util.h"

typedef struct {
    const char *path; /* for messages; borrowed */
    const char *p;    /* current position */
    const char *end;  /* one past the last byte */
    long line;        /* 1-based line of p */
} gpm_scan_t;

void gpm_scan_init(gpm_scan_t *sc, const char *path, const char *buf, size_t len);
/* Skip spaces and tabs (not line ends). */
void gpm_scan_blank(gpm_scan_t *sc);
/* Skip blanks and line ends; counts lines. */
void gpm_scan_space(gpm_scan_t *sc);
/* 1 at end of input (after skipping nothing). */
int gpm_scan_eof(const gpm_scan_t *sc);
/* 1 when the cursor (after blanks) is at a line end or end of input. */
int gpm_scan_at_eol(gpm_scan_t *sc);
/* Consume blanks and one line end if present; returns 1 if a line end was consumed. */
int gpm_scan_eol(gpm_scan_t *sc);
/* Skip to the start of the next line. */
void gpm_scan_skip_line(gpm_scan_t *sc);
/* Move to the first token of the next line that is neither blank nor a '#' comment (the
 * comment rule every text format here shares); 0 at end of input. */
int gpm_scan_next_content(gpm_scan_t *sc);
/* Next blank-separated token on the current line: sets tok and len and returns 1, or 0 at line end. */
int gpm_scan_token(gpm_scan_t *sc, const char **tok, size_t *len);
/* 1 when the token equals word (case-sensitive). */
int gpm_tok_eq(const char *tok, size_t len, const char *word);
/* 1 when equal ignoring ASCII case. */
int gpm_tok_eq_nocase(const char *tok, size_t len, const char *word);
/* Parse one number on the current line into *x. Returns 0, or GPM_EDATA with
 * "path:line: expected WHAT, found '...'" recorded (what names the value being read). */
int gpm_scan_double(gpm_scan_t *sc, double *x, const char *what) GPM_RESULT_USED;
/* Parse an integer in [lo, hi] on the current line. */
int gpm_scan_long(gpm_scan_t *sc, long *x, long lo, long hi, const char *what) GPM_RESULT_USED;
/* Record "path:line: MESSAGE" and return GPM_EDATA. */
int gpm_scan_error(const gpm_scan_t *sc, const char *fmt, ...) GPM_FORMAT(2, 3);
/* Parse a decimal number [+-]digits[.digits][(e|E)[+-]digits] starting at p (not beyond end):
 * the end of the number, or NULL when there is none or it is not finite. nan, inf and hex are
 * never numbers here. Correctly rounded (Clinger's fast path, strtod otherwise). The caller checks
 * what follows. */
const char *gpm_parse_number(const char *p, const char *end, double *out);
/* Parse a whole token as a finite double (strict). Returns 0 or -1 (no message). */
int gpm_parse_double(const char *tok, size_t len, double *x);
/* Quote up to 24 bytes of a token for messages, into buf of size >= 40. */
const char *gpm_tok_quote(const char *tok, size_t len, char *buf, size_t size);

#endif
