#include "textscan.h"

#include <errno.h>
#include <stdint.h>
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

int gpm_scan_next_content(gpm_scan_t *sc)
{
    for (;;) {
        gpm_scan_space(sc);
        if (gpm_scan_eof(sc)) return 0;
        if (*sc->p != '#') return 1;
        gpm_scan_skip_line(sc);
    }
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

static const double pow10_exact[23] = {
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11,
    1e12, 1e13, 1e14, 1e15, 1e16, 1e17, 1e18, 1e19, 1e20, 1e21, 1e22};

static int digit(char c) { return c >= '0' && c <= '9'; }

/* Parse a decimal number [+-]digits[.digits][(e|E)[+-]digits] at p (at least one mantissa digit).
 * Returns the end of the number or NULL. Only decimal syntax is accepted, so nan, inf and hex never
 * get through. Up to 19 significant digits and |exponent| <= 22 the result is m * 10^e or m / 10^e
 * with both operands exact (Clinger's fast path), i.e. correctly rounded like strtod; anything else
 * goes to strtod on a copy. The caller checks what follows the number. */
const char *gpm_parse_number(const char *p, const char *end, double *out)
{
    const char *s = p;
    int neg = 0, nd = 0, exact = 1, ndig = 0;
    uint64_t m = 0;
    long e10 = 0;
    if (p < end && (*p == '-' || *p == '+')) neg = *p++ == '-';
    while (p < end && digit(*p)) {
        int d = *p++ - '0';
        ndig++;
        if (m == 0 && d == 0) continue;
        if (nd < 19) { m = m * 10 + (uint64_t)d; nd++; }
        else { e10++; if (d) exact = 0; }
    }
    if (p < end && *p == '.') {
        p++;
        while (p < end && digit(*p)) {
            int d = *p++ - '0';
            ndig++;
            if (m == 0 && d == 0) { e10--; continue; }
            if (nd < 19) { m = m * 10 + (uint64_t)d; nd++; e10--; }
            else if (d) exact = 0;
        }
    }
    if (ndig == 0) return NULL;
    if (p < end && (*p == 'e' || *p == 'E')) {
        long ex = 0;
        int eneg = 0;
        p++;
        if (p < end && (*p == '-' || *p == '+')) eneg = *p++ == '-';
        if (p >= end || !digit(*p)) return NULL;
        while (p < end && digit(*p)) {
            if (ex < 100000) ex = ex * 10 + (*p - '0');
            p++;
        }
        e10 += eneg ? -ex : ex;
    }
    double v;
    if (m == 0) {
        v = 0.0;
    } else if (exact && m <= ((uint64_t)1 << 53) && e10 >= -22 && e10 <= 22) {
        v = e10 < 0 ? (double)m / pow10_exact[-e10] : (double)m * pow10_exact[e10];
    } else {
        char tmp[128];
        size_t n = (size_t)(p - s);
        if (n >= sizeof tmp) return NULL;
        memcpy(tmp, s, n);
        tmp[n] = '\0';
        v = strtod(tmp, NULL);
        if (!isfinite(v)) return NULL;
        *out = v; /* strtod applied the sign */
        return p;
    }
    *out = neg ? -v : v;
    return p;
}

int gpm_parse_double(const char *tok, size_t len, double *x)
{
    double v;
    if (len == 0) return -1;
    const char *e = gpm_parse_number(tok, tok + len, &v);
    if (e != tok + len) return -1;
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
