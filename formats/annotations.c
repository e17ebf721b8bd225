#include "annotations.h"

#include <stdlib.h>
#include <string.h>

#include "fileio.h"
#include "textscan.h"

void gpm_annotations_destroy(gpm_annotations_t *a)
{
    if (!a) return;
    for (int i = 0; i < a->n; i++) {
        free(a->ph[i].subject);
        free(a->ph[i].trial);
        free(a->ph[i].phase);
    }
    free(a->ph);
    free(a);
}

static char *tokdup(const char *t, size_t n)
{
    char *s = gpm_malloc(n + 1, 1);
    if (s) {
        memcpy(s, t, n);
        s[n] = 0;
    }
    return s;
}

static const char *const header[5] = {"subject", "trial", "phase", "first_frame", "last_frame"};

int gpm_annotations_parse(const char *path, const char *buf, size_t len, gpm_annotations_t **out)
{
    gpm_scan_t sc;
    gpm_annotations_t *a = gpm_calloc(1, sizeof *a);
    int cap = 0, rc = 0, have_header = 0;
    char q[40];
    *out = NULL;
    if (!a) return GPM_ENOMEM;
    gpm_scan_init(&sc, path, buf, len);
    while (gpm_scan_next_content(&sc)) {
        const char *tok[5];
        size_t tl[5];
        int k = 0;
        for (; k < 5 && gpm_scan_token(&sc, &tok[k], &tl[k]); k++) {}
        if (k < 5 || !gpm_scan_at_eol(&sc)) {
            rc = gpm_scan_error(&sc, "expected 5 columns (subject trial phase first_frame last_frame), found %s",
                                k < 5 ? "fewer" : "more");
            goto fail;
        }
        if (!have_header) {
            for (int c = 0; c < 5; c++)
                if (!gpm_tok_eq(tok[c], tl[c], header[c])) {
                    rc = gpm_scan_error(&sc, "expected the header column '%s', found %s", header[c],
                                        gpm_tok_quote(tok[c], tl[c], q, sizeof q));
                    goto fail;
                }
            have_header = 1;
            gpm_scan_eol(&sc);
            continue;
        }
        long fr[2];
        for (int c = 0; c < 2; c++) {
            double x;
            if (gpm_parse_double(tok[3 + c], tl[3 + c], &x) < 0 || x != (double)(long)x || x < 1 || x > 1e9) {
                rc = gpm_scan_error(&sc, "expected %s as a frame number >= 1, found %s", header[3 + c],
                                    gpm_tok_quote(tok[3 + c], tl[3 + c], q, sizeof q));
                goto fail;
            }
            fr[c] = (long)x;
        }
        if (fr[1] < fr[0]) {
            rc = gpm_scan_error(&sc, "expected last_frame >= first_frame, found %ld < %ld", fr[1], fr[0]);
            goto fail;
        }
        if (a->n && gpm_tok_eq(tok[1], tl[1], a->ph[a->n - 1].trial) && fr[0] <= a->ph[a->n - 1].last) {
            rc = gpm_scan_error(&sc, "expected trial %s's phases in frame order without overlap, found first_frame %ld after last_frame %d",
                                a->ph[a->n - 1].trial, fr[0], a->ph[a->n - 1].last);
            goto fail;
        }
        if (a->n == cap) {
            int nc = cap ? 2 * cap : 64;
            gpm_phase_t *t = gpm_realloc(a->ph, (size_t)nc, sizeof *t);
            if (!t) goto nomem;
            a->ph = t;
            cap = nc;
        }
        gpm_phase_t *p = &a->ph[a->n];
        memset(p, 0, sizeof *p);
        a->n++;
        if (!(p->subject = tokdup(tok[0], tl[0])) || !(p->trial = tokdup(tok[1], tl[1])) ||
            !(p->phase = tokdup(tok[2], tl[2])))
            goto nomem;
        p->first = (int)fr[0];
        p->last = (int)fr[1];
        gpm_scan_eol(&sc);
    }
    if (!have_header) {
        rc = gpm_error(GPM_EDATA, "%s:%ld: expected the header line 'subject trial phase first_frame last_frame', found none",
                       path, sc.line);
        goto fail;
    }
    *out = a;
    return 0;
nomem:
    rc = GPM_ENOMEM;
fail:
    gpm_annotations_destroy(a);
    return rc;
}

int gpm_annotations_load(const char *path, gpm_annotations_t **out)
{
    char *buf;
    size_t len;
    *out = NULL;
    int rc = gpm_file_slurp(path, &buf, &len);
    if (rc < 0) return rc;
    rc = gpm_annotations_parse(path, buf, len, out);
    free(buf);
    return rc;
}

int gpm_annotations_trial_of(const char *path, char *buf, size_t size)
{
    const char *b = strrchr(path, '/');
    b = b ? b + 1 : path;
    size_t n = strcspn(b, ".");
    if (n + 1 > size) return gpm_error(GPM_EUSAGE, "trial name of '%s' longer than %zu bytes", path, size - 1);
    memcpy(buf, b, n);
    buf[n] = 0;
    return 0;
}
