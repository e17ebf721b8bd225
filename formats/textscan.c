#include "textscan.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

void gpm_scan_init(gpm_scan_t *sc, const char *path, const char *buf, size_t len)
{
    sc->path = path;
    sc->p = buf;
    sc->end = buf + len;
    sc->line = 1;
}

static int is_blank(char c) { return c == ' ' || c == '\t' || c == '\f' || c == '\v'; }
static int is_eol(char c) { return c == '\n' || c == '\r'; }

void gpm_scan_blank(gpm_scan_t *sc)
{
    while (sc->p < sc->end && is_blank(*sc->p)) sc->p++;
}

/* Consume exactly one line end (LF, CRLF or CR) at p. */
static void take_eol(gpm_scan_t *sc)
{
    if (*sc->p == '\r') {
        sc->p++;
        if (sc->p < sc->end && *sc->p == '\n') sc->p++;
    } else {
        sc->p++;
    }
    sc->line++;
}

void gpm_scan_space(gpm_scan_t *sc)
{
    for (;;) {
        gpm_scan_blank(sc);
        if (sc->p < sc->end && is_eol(*sc->p)) take_eol(sc);
        else break;
    }
}

int gpm_scan_eof(const gpm_scan_t *sc) { return sc->p >= sc->end; }

int gpm_scan_at_eol(gpm_scan_t *sc)
{
    gpm_scan_blank(sc);
    return sc->p >= sc->end || is_eol(*sc->p);
}

int gpm_scan_eol(gpm_scan_t *sc)
{
    gpm_scan_blank(sc);
    if (sc->p < sc->end && is_eol(*sc->p)) {
        take_eol(sc);
        return 1;
    }
    return 0;
}

void gpm_scan_skip_line(gpm_scan_t *sc)
{
    while (sc->p < sc->end && !is_eol(*sc->p)) sc->p++;
    if (sc->p < sc->end) take_eol(sc);
}

int gpm_scan_token(gpm_scan_t *sc, const char **tok, size_t *len)
{
    gpm_scan_blank(sc);
    const char *s = sc->p;
    while (sc->p < sc->end && !is_blank(*sc->p) && !is_eol(*sc->p)) sc->p++;
    *tok = s;
    *len = (size_t)(sc->p - s);
    return *len > 0;
}

int gpm_tok_eq(const char *tok, size_t len, const char *word)
{
    size_t n = strlen(word);
    return n == len && memcmp(tok, word, n) == 0;
}

int gpm_tok_eq_nocase(const char *tok, size_t len, const char *word)
{
    size_t n = strlen(word);
    if (n != len) return 0;
    for (size_t i = 0; i < n; i++) {
        char a = tok[i], b = word[i];
        if (a >= 'A' && a <= 'Z') a = (char)(a - 'A' + 'a');
        if (b >= 'A' && b <= 'Z') b = (char)(b - 'A' + 'a');
        if (a != b) return 0;
    }
    return 1;
}

const char *gpm_tok_quote(const char *tok, size_t len, char *buf, size_t size)
{
    size_t n = len > 24 ? 24 : len, o = 0;
    if (size < 40) return "";
    if (len == 0) {
        snprintf(buf, size, "end of line");
        return buf;
    }
    buf[o++] = '\'';
    for (size_t i = 0; i < n; i++) {
        unsigned char c = (unsigned char)tok[i];
        buf[o++] = (c >= 32 && c < 127) ? (char)c : '?';
    }
    if (len > n) { buf[o++] = '.'; buf[o++] = '.'; buf[o++] = '.'; }
    buf[o++] = '\'';
    buf[o] = '\0';
    return buf;
}

int gpm_parse_double(const char *tok, size_t len, double *x)
{
    char tmp[64];
    char *endp;
    if (len == 0 || len >= sizeof tmp) return -1;
    /* Only decimal notation: this refuses nan, inf and hex floats, which strtod would accept. */
    for (size_t i = 0; i < len; i++) {
        char c = tok[i];
        if (!((c >= '0' && c <= '9') || c == '.' || c == '-' || c == '+' || c == 'e' || c == 'E'))
            return -1;
    }
    memcpy(tmp, tok, len);
    tmp[len] = '\0';
    errno = 0;
    double v = strtod(tmp, &endp);
    if (endp != tmp + len) return -1;
    if (!isfinite(v) || (errno == ERANGE && fabs(v) > 1.0)) return -1;
    *x = v;
    return 0;
}

int gpm_scan_error(const gpm_scan_t *sc, const char *fmt, ...)
{
    char msg[1536];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(msg, sizeof msg, fmt, ap);
    va_end(ap);
    return gpm_error(GPM_EDATA, "%s:%ld: %s", sc->path, sc->line, msg);
}

int gpm_scan_double(gpm_scan_t *sc, double *x, const char *what)
{
    const char *tok;
    size_t len;
    char q[48];
    gpm_scan_token(sc, &tok, &len);
    if (gpm_parse_double(tok, len, x) < 0)
        return gpm_scan_error(sc, "expected %s, found %s", what, gpm_tok_quote(tok, len, q, sizeof q));
    return 0;
}

int gpm_scan_long(gpm_scan_t *sc, long *x, long lo, long hi, const char *what)
{
    const char *tok;
    size_t len;
    char q[48], tmp[32], *endp;
    gpm_scan_token(sc, &tok, &len);
    if (len == 0 || len >= sizeof tmp)
        return gpm_scan_error(sc, "expected %s, found %s", what, gpm_tok_quote(tok, len, q, sizeof q));
    memcpy(tmp, tok, len);
    tmp[len] = '\0';
    errno = 0;
    long v = strtol(tmp, &endp, 10);
    if (endp != tmp + len || errno == ERANGE)
        return gpm_scan_error(sc, "expected %s, found %s", what, gpm_tok_quote(tok, len, q, sizeof q));
    if (v < lo || v > hi)
        return gpm_scan_error(sc, "expected %s in [%ld, %ld], found %ld", what, lo, hi, v);
    *x = v;
    return 0;
}
