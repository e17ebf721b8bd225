/* textdiff.c: line-by-line comparison, text exact and numbers within a tolerance (textdiff.h). */
#include "textdiff.h"

#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int word_char(int c) { return isalnum(c) || c == '_' || c == '.'; }

/* Length of the number starting at s[i] of the line [s, e), or 0 when none starts there. */
static size_t number_at(const char *s, size_t i, const char *e)
{
    if (i > 0 && word_char((unsigned char)s[i - 1])) return 0;
    const char *p = s + i, *q = p;
    if (q < e && (*q == '+' || *q == '-')) q++;
    size_t digits = 0;
    while (q < e && isdigit((unsigned char)*q)) q++, digits++;
    if (q < e && *q == '.') {
        q++;
        while (q < e && isdigit((unsigned char)*q)) q++, digits++;
    }
    if (!digits) return 0;
    if (q < e && (*q == 'e' || *q == 'E')) {
        const char *x = q + 1;
        if (x < e && (*x == '+' || *x == '-')) x++;
        if (x < e && isdigit((unsigned char)*x)) {
            while (x < e && isdigit((unsigned char)*x)) x++;
            q = x;
        }
    }
    return (size_t)(q - p);
}

static double number_value(const char *p, size_t n)
{
    char buf[64];
    if (n >= sizeof buf) n = sizeof buf - 1; /* a longer literal differs only past double precision */
    memcpy(buf, p, n);
    buf[n] = '\0';
    return strtod(buf, NULL);
}

/* The differences found so far: their count, up to max, each a line of msg (as many as fit). */
typedef struct {
    int n, max;
    char *msg;
    size_t size, used;
} found_t;

/* Record one difference; returns 1 when that reaches max (the comparison stops). */
static int say(found_t *f, const char *fmt, ...) GPM_FORMAT(2, 3);
static int say(found_t *f, const char *fmt, ...)
{
    if (f->size && f->used + 1 < f->size) {
        va_list ap;
        if (f->n) f->msg[f->used++] = '\n';
        va_start(ap, fmt);
        int k = vsnprintf(f->msg + f->used, f->size - f->used, fmt, ap);
        va_end(ap);
        f->used = k < 0 ? f->used : f->used + (size_t)k < f->size ? f->used + (size_t)k : f->size - 1;
        f->msg[f->used] = '\0';
    }
    return ++f->n >= f->max;
}

/* For a message: the line [s, e) from offset i backed up to the start of its word, at most 40
 * bytes, as *p and the returned length. */
static int excerpt(const char *s, size_t i, const char *e, size_t back, const char **p)
{
    *p = s + i - back;
    return e - *p > 40 ? 40 : (int)(e - *p);
}

/* Compare one line pair: every number outside the tolerance is a difference, the first text
 * difference one more and the end of the line's comparison (past it the lines no longer align).
 * Returns 1 when max is reached. */
static int diff_line(long line, const char *a, const char *ea, const char *b, const char *eb, double tol,
                     double rtol, found_t *f)
{
    size_t i = 0, j = 0, la = (size_t)(ea - a), lb = (size_t)(eb - b);
    int k = 0;
    while (i < la || j < lb) {
        size_t na = i < la ? number_at(a, i, ea) : 0, nb = j < lb ? number_at(b, j, eb) : 0;
        if (na && nb) {
            double x = number_value(a + i, na), y = number_value(b + j, nb), d = fabs(x - y);
            double lim = tol + rtol * fabs(y);
            k++;
            if (x != y && !(d <= lim) &&
                say(f, "line %ld, number %d: %.*s vs %.*s (|diff| %g > %g = atol %g + rtol %g x |b|)", line, k, (int)na,
                    a + i, (int)nb, b + j, d, lim, tol, rtol))
                return 1;
            i += na;
            j += nb;
            continue;
        }
        if (na || nb || i >= la || j >= lb || a[i] != b[j]) {
            size_t back = 0; /* the same text precedes both: show the word from its start */
            while (back < i && back < j && !isspace((unsigned char)a[i - back - 1])) back++;
            const char *sa, *sb;
            int ka = excerpt(a, i, ea, back, &sa), kb = excerpt(b, j, eb, back, &sb);
            return say(f, "line %ld: '%.*s' vs '%.*s'", line, ka, sa, kb, sb);
        }
        i++;
        j++;
    }
    return 0;
}

/* Lines left in [p, e) from line number `line` on. */
static long count_lines(const char *p, const char *e)
{
    long n = 0;
    for (; p < e; n++) {
        const char *q = memchr(p, '\n', (size_t)(e - p));
        p = q ? q + 1 : e;
    }
    return n;
}

int gpm_text_diff(const char *a, size_t la, const char *b, size_t lb, double tol, double rtol, int max, char *msg,
                  size_t msgsize)
{
    if (!(tol >= 0) || !(rtol >= 0) || max < 1)
        return gpm_error(GPM_EUSAGE, "text diff: tolerance atol %g rtol %g, max %d", tol, rtol, max);
    found_t f = {0, max, msg, msgsize, 0};
    if (msgsize) msg[0] = '\0';
    const char *pa = a, *ea = a + la, *pb = b, *eb = b + lb;
    for (long line = 1; pa < ea || pb < eb; line++) {
        if (pa >= ea || pb >= eb) { /* the rest of one file: one difference */
            long n = pa >= ea ? count_lines(pb, eb) : count_lines(pa, ea);
            const char *which = pa >= ea ? "second" : "first";
            if (n == 1) say(&f, "line %ld: only in the %s file", line, which);
            else say(&f, "lines %ld-%ld: only in the %s file", line, line + n - 1, which);
            break;
        }
        const char *na = memchr(pa, '\n', (size_t)(ea - pa)), *nb = memchr(pb, '\n', (size_t)(eb - pb));
        if (!na) na = ea;
        if (!nb) nb = eb;
        if (diff_line(line, pa, na, pb, nb, tol, rtol, &f)) break;
        /* a missing final newline is a difference of text */
        if ((na < ea) != (nb < eb) && say(&f, "line %ld: a newline ends only one file's line", line)) break;
        pa = na + (na < ea);
        pb = nb + (nb < eb);
    }
    return f.n;
}
