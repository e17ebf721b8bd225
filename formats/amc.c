#include "amc.h"

#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <unistd.h>

#include "fileio.h"
#include "textscan.h"


void gpm_amc_read_opts_init(gpm_amc_read_opts_t *o)
{
    o->input_fps = 120.0;
    o->first = 1;
    o->last = 0;
    o->asf_name = NULL;
}

/* A frame-number line is one token of decimal digits. */
static int frame_number(const char *tok, size_t len, long *n)
{
    long v = 0;
    if (len == 0 || len > 9) return 0;
    for (size_t i = 0; i < len; i++) {
        if (tok[i] < '0' || tok[i] > '9') return 0;
        v = v * 10 + (tok[i] - '0');
    }
    *n = v;
    return 1;
}

/* The joint an AMC line names: bones (and root), never end sites. hint is where the previous line's
 * bone was; frames list bones in the same order, so the next joint usually matches at once. */
static int find_bone(const gpm_skeleton_t *s, const char *tok, size_t len, int hint)
{
    for (int k = 0; k < s->njoints; k++) {
        int j = (hint + k) % s->njoints;
        const gpm_joint_t *jt = &s->joints[j];
        if (!jt->end_site && strncmp(jt->name, tok, len) == 0 && jt->name[len] == '\0') return j;
    }
    return -1;
}

static const char *chan_name(gpm_chan_t c)
{
    static const char *const names[] = {"tx", "ty", "tz", "rx", "ry", "rz", "l"};
    return (unsigned)c < 7 ? names[c] : "?";
}

static int bone_line(gpm_scan_t *sc, const gpm_skeleton_t *s, int j, int deg, double *row)
{
    const gpm_joint_t *jt = &s->joints[j];
    const char *tok;
    size_t len;
    char q[48];
    for (int k = 0; k < jt->nchan; k++) {
        double v;
        if (!gpm_scan_token(sc, &tok, &len))
            return gpm_scan_error(sc, "expected %d values for bone '%s', found %d", jt->nchan,
                                  jt->name, k);
        if (gpm_parse_double(tok, len, &v) < 0)
            return gpm_scan_error(sc, "expected a number for %s of bone '%s', found %s",
                                  chan_name(jt->chan[k]), jt->name, gpm_tok_quote(tok, len, q, sizeof q));
        gpm_chan_t c = jt->chan[k];
        if (c >= GPM_CH_XROT && c <= GPM_CH_ZROT) {
            if (deg) v *= GPM_DEG2RAD;
        } else if (c <= GPM_CH_ZPOS && jt->parent >= 0) {
            /* A bone's translation dof moves it from its rest place; the channel replaces the
             * offset, so store rest + delta. */
            v += jt->offset[c];
        }
        row[jt->chan0 + k] = v;
    }
    if (!gpm_scan_at_eol(sc)) {
        int extra = 0;
        while (gpm_scan_token(sc, &tok, &len)) extra++;
        return gpm_scan_error(sc, "expected %d values for bone '%s', found %d", jt->nchan, jt->name,
                              jt->nchan + extra);
    }
    return 0;
}

/* ":DEGREES", ":RADIANS" and ":FULLY-SPECIFIED" mean something; any other header is noted and skipped. */
static void header_line(gpm_scan_t *sc, int *deg)
{
    const char *tok;
    size_t tlen;
    char q[48];
    gpm_scan_token(sc, &tok, &tlen);
    if (gpm_tok_eq_nocase(tok, tlen, ":DEGREES")) *deg = 1;
    else if (gpm_tok_eq_nocase(tok, tlen, ":RADIANS")) *deg = 0;
    else if (!gpm_tok_eq_nocase(tok, tlen, ":FULLY-SPECIFIED"))
        gpm_log(GPM_LOG_WARN, "%s:%ld: ignoring AMC header %s", sc->path, sc->line,
                gpm_tok_quote(tok, tlen, q, sizeof q));
    gpm_scan_skip_line(sc);
}

/* Room for more kept frames, up to the GPM_AMC_MAX_VALUES cap. */
static int grow_rows(gpm_scan_t *sc, double **data, size_t *cap, size_t rowsz, size_t nch)
{
    size_t maxrows = GPM_AMC_MAX_VALUES / rowsz, nc = *cap ? *cap * 2 : 256;
    if (nc > maxrows) nc = maxrows;
    if (*cap >= nc) return gpm_scan_error(sc, "more than %zu frames of %zu channels (cap)", maxrows, nch);
    double *nd = gpm_realloc(*data, nc, rowsz * sizeof *nd);
    if (!nd) return GPM_ENOMEM;
    *data = nd;
    *cap = nc;
    return 0;
}

static int make_clip(const char *path, const gpm_skeleton_t *skel, const double *data, size_t kept, double fps,
                     gpm_clip_t **out)
{
    size_t nch = (size_t)skel->nchan;
    gpm_skeleton_t *copy = gpm_skeleton_dup(skel);
    if (!copy) return GPM_ENOMEM;
    gpm_clip_t *c = gpm_clip_init(copy, (int)kept, 1.0 / fps);
    if (!c) return GPM_ENOMEM;
    if (nch) {
        if (!c->data) {
            c->data = gpm_malloc(kept, nch * sizeof *c->data);
            if (!c->data) { gpm_clip_destroy(c); return GPM_ENOMEM; }
        }
        memcpy(c->data, data, kept * nch * sizeof *data);
    }
    free(c->source);
    c->source = gpm_strdup(path);
    if (!c->source) { gpm_clip_destroy(c); return GPM_ENOMEM; }
    *out = c;
    return 0;
}

int gpm_amc_parse(const char *path, const char *buf, size_t len, const gpm_skeleton_t *skel,
                  const gpm_amc_read_opts_t *opts, gpm_clip_t **out)
{
    gpm_amc_read_opts_t def;
    gpm_scan_t scan, *sc = &scan;
    const char *tok;
    size_t tlen;
    char q[48];
    int rc = 0, deg = 1;
    double *data = NULL, *scratch = NULL;
    int *seen = NULL;
    size_t cap = 0, kept = 0;
    long nframes = 0, prev_no = -1;
    *out = NULL;
    if (!opts) {
        gpm_amc_read_opts_init(&def);
        opts = &def;
    }
    if (!(opts->input_fps > 0.0 && opts->input_fps < 1e6))
        return gpm_error(GPM_EUSAGE, "AMC input frame rate must be positive, got %g", opts->input_fps);
    if (opts->first < 1 || opts->last < 0 || (opts->last && opts->last < opts->first))
        return gpm_error(GPM_EUSAGE, "AMC frame range %ld..%ld is invalid (1-based, last 0 = end)",
                         opts->first, opts->last);
    if (!skel || skel->njoints < 1) return gpm_error(GPM_EUSAGE, "AMC read needs a skeleton");
    const char *asf_name = opts->asf_name ? opts->asf_name : "the ASF";
    size_t nch = (size_t)skel->nchan, rowsz = nch ? nch : 1;
    if (memchr(buf, '\0', len))
        return gpm_error(GPM_EDATA, "%s:1: expected AMC text, found NUL bytes (binary file?)", path);
    scratch = gpm_malloc(rowsz, sizeof *scratch);
    seen = gpm_malloc((size_t)skel->njoints, sizeof *seen);
    if (!scratch || !seen) { rc = GPM_ENOMEM; goto done; }
    gpm_scan_init(sc, path, buf, len);

    double *row = NULL; /* the current frame's row: in data when kept, else scratch */
    int hint = 0;
    while (gpm_scan_next_content(sc)) {
        long no;
        if (*sc->p == ':') {
            if (nframes) {
                gpm_scan_token(sc, &tok, &tlen);
                rc = gpm_scan_error(sc, "expected a bone line or frame number, found header %s",
                                    gpm_tok_quote(tok, tlen, q, sizeof q));
                goto done;
            }
            header_line(sc, &deg);
            continue;
        }
        gpm_scan_token(sc, &tok, &tlen);
        if (frame_number(tok, tlen, &no) && gpm_scan_at_eol(sc)) {
            if (nframes && no != prev_no + 1) {
                rc = gpm_scan_error(sc, "expected frame number %ld, found %ld", prev_no + 1, no);
                goto done;
            }
            prev_no = no;
            nframes++;
            if (nframes >= opts->first && (opts->last == 0 || nframes <= opts->last)) {
                if (kept == cap && (rc = grow_rows(sc, &data, &cap, rowsz, nch)) < 0) goto done;
                row = data + kept * rowsz;
                kept++;
            } else {
                row = scratch;
            }
            gpm_skeleton_rest_frame(skel, row); /* for bones the frame omits */
            for (int j = 0; j < skel->njoints; j++) seen[j] = 0;
            continue;
        }
        if (!nframes) {
            rc = gpm_scan_error(sc, "expected a frame number, found %s",
                                gpm_tok_quote(tok, tlen, q, sizeof q));
            goto done;
        }
        int j = find_bone(skel, tok, tlen, hint);
        if (j < 0) {
            rc = gpm_scan_error(sc, "unknown bone %s (not in %s)", gpm_tok_quote(tok, tlen, q, sizeof q),
                                asf_name);
            goto done;
        }
        if (seen[j]) {
            rc = gpm_scan_error(sc, "bone '%s' listed twice in frame %ld", skel->joints[j].name, prev_no);
            goto done;
        }
        seen[j] = 1;
        hint = j + 1;
        if ((rc = bone_line(sc, skel, j, deg, row)) < 0) goto done;
    }
    if (nframes == 0) {
        rc = gpm_error(GPM_EDATA, "%s:%ld: expected AMC frames, found none", path, sc->line);
        goto done;
    }
    if (kept == 0) {
        rc = gpm_error(GPM_EUSAGE, "%s: frame range %ld..%ld is outside its %ld frames", path,
                       opts->first, opts->last, nframes);
        goto done;
    }
    /* as the BVH reader does: a range past the end is the caller's mistake, not a clamp */
    if (opts->last && opts->last > nframes) {
        rc = gpm_error(GPM_EUSAGE, "%s: frame range %ld..%ld outside the file's 1..%ld", path, opts->first,
                       opts->last, nframes);
        goto done;
    }
    if (kept > (size_t)0x7fffffff) { rc = gpm_error(GPM_ENOMEM, "%s: too many frames", path); goto done; }

    rc = make_clip(path, skel, data, kept, opts->input_fps, out);
done:
    free(data);
    free(scratch);
    free(seen);
    return rc;
}

int gpm_amc_read(const char *path, const gpm_skeleton_t *skel, const gpm_amc_read_opts_t *opts,
                 gpm_clip_t **out)
{
    char *buf;
    size_t len;
    *out = NULL;
    int rc = gpm_file_slurp(path, &buf, &len);
    if (rc < 0) return rc;
    rc = gpm_amc_parse(path, buf, len, skel, opts, out);
    free(buf);
    return rc;
}

static int ends_with(const char *s, size_t n, const char *suf)
{
    size_t m = strlen(suf);
    if (n < m) return 0;
    for (size_t i = 0; i < m; i++) {
        char a = s[n - m + i], b = suf[i];
        if (a >= 'A' && a <= 'Z') a = (char)(a - 'A' + 'a');
        if (a != b) return 0;
    }
    return 1;
}

int gpm_amc_find_asf(const char *amc_path, char *buf, size_t size)
{
    const char *slash = strrchr(amc_path, '/');
    const char *base = slash ? slash + 1 : amc_path;
    size_t dirlen = (size_t)(base - amc_path);
    size_t n = strlen(base);
    if (ends_with(base, n, ".gz")) n -= 3;
    if (ends_with(base, n, ".amc")) n -= 4;
    const char *us = memchr(base, '_', n);
    if (us) n = (size_t)(us - base);
    if (n == 0)
        return gpm_error(GPM_EDATA, "%s: cannot derive the subject's ASF from this name; give it "
                         "with --asf", amc_path);
    int w = snprintf(buf, size, "%.*s%.*s.asf", (int)dirlen, amc_path, (int)n, base);
    if (w < 0 || (size_t)w >= size)
        return gpm_error(GPM_EUSAGE, "%s: ASF path too long", amc_path);
    if (access(buf, R_OK) != 0)
        return gpm_error(GPM_EDATA, "%s: no skeleton '%s' next to it (CMU layout NN_TT.amc -> "
                         "NN.asf); give the ASF with --asf", amc_path, buf);
    return 0;
}
