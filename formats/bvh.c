#include "bvh.h"

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fileio.h"
#include "rotation.h"
#include "textscan.h"

#define MAX_NAME 1024
/* Frames sampled for up-axis and height detection: enough for a stable median, cheap on long clips. */
#define DETECT_FRAMES 256

void gpm_bvh_read_opts_init(gpm_bvh_read_opts_t *o)
{
    o->unit_m = 0.0;
    o->up = -1;
    o->first = 1;
    o->last = 0;
}

void gpm_bvh_write_opts_init(gpm_bvh_write_opts_t *o)
{
    o->order = NULL;
    o->scale = 1.0;
    o->out_unit_m = 0.0;
}

int gpm_bvh_write_scale(const gpm_skeleton_t *skel, const gpm_bvh_write_opts_t *opts, double *factor)
{
    double f = opts->scale, to = opts->out_unit_m;
    if (!(f > 0.0) || !isfinite(f)) return gpm_error(GPM_EUSAGE, "BVH writer: scale must be a positive finite number");
    if (!(to >= 0.0) || !isfinite(to))
        return gpm_error(GPM_EUSAGE, "BVH writer: the output unit must be a positive number of metres");
    if (to == 0.0 && skel->source == GPM_SRC_ASF && skel->unit_m > 0.0) to = 1.0;
    if (to > 0.0) {
        if (!(skel->unit_m > 0.0))
            return gpm_error(GPM_EUSAGE, "BVH writer: the clip's length unit is unknown, so it cannot be converted "
                                         "to %g m units", to);
        f *= skel->unit_m / to;
    }
    *factor = f;
    return 0;
}

/* ------------------------------------------------------------------------------------------ */
/* Strict number parsing for the frame block */

static int is_digit(char c) { return c >= '0' && c <= '9'; }
static int is_blank(char c) { return c == ' ' || c == '\t' || c == '\f' || c == '\v'; }
static int is_eol(char c) { return c == '\n' || c == '\r'; }

/* ------------------------------------------------------------------------------------------ */
/* HIERARCHY */

typedef struct {
    int j;            /* joint index */
    long line;        /* line of its ROOT/JOINT/End Site keyword */
    int seen_offset, seen_chan;
} open_t;

static int next_tok(gpm_scan_t *sc, const char **t, size_t *n)
{
    gpm_scan_space(sc);
    return gpm_scan_token(sc, t, n);
}

static const char *quote(const char *t, size_t n, char *buf) { return gpm_tok_quote(t, n, buf, 48); }

/* The joint name is the rest of the line (names may contain spaces), minus a trailing "{". */
static int read_name(gpm_scan_t *sc, const char *kw, char *name, int *brace)
{
    const char *t, *s0 = NULL, *e0 = NULL;
    size_t n;
    char q[48];
    *brace = 0;
    while (gpm_scan_token(sc, &t, &n)) {
        if (n == 1 && t[0] == '{') {
            *brace = 1;
            if (!gpm_scan_at_eol(sc)) {
                gpm_scan_token(sc, &t, &n);
                return gpm_scan_error(sc, "expected end of line after '{', found %s", quote(t, n, q));
            }
            break;
        }
        if (!s0) s0 = t;
        e0 = t + n;
        /* "Head{": the brace glued to the name opens the block, so no name ends in '{' */
        if (n > 1 && t[n - 1] == '{') {
            *brace = 1;
            e0--;
            if (!gpm_scan_at_eol(sc)) {
                gpm_scan_token(sc, &t, &n);
                return gpm_scan_error(sc, "expected end of line after '{', found %s", quote(t, n, q));
            }
            break;
        }
    }
    if (!s0) return gpm_scan_error(sc, "expected a joint name after %s, found end of line", kw);
    size_t len = (size_t)(e0 - s0);
    if (len >= MAX_NAME)
        return gpm_scan_error(sc, "expected a joint name of at most %d bytes, found %zu", MAX_NAME - 1, len);
    /* Braces are structure, never part of a name, so what the writer emits reads back the same. */
    for (size_t i = 0; i < len; i++) {
        unsigned char c = (unsigned char)s0[i];
        if (c < 32 || c == 127 || c == '{' || c == '}')
            return gpm_scan_error(sc, "expected a joint name after %s, found %s", kw, quote(s0, len, q));
    }
    memcpy(name, s0, len);
    name[len] = '\0';
    return 0;
}

static int expect_open(gpm_scan_t *sc, int brace, const char *kw, const char *name)
{
    const char *t;
    size_t n;
    char q[48];
    if (brace) return 0;
    if (!next_tok(sc, &t, &n))
        return gpm_scan_error(sc, "expected '{' after %s %s, found end of file", kw, name);
    if (!(n == 1 && t[0] == '{'))
        return gpm_scan_error(sc, "expected '{' after %s %s, found %s", kw, name, quote(t, n, q));
    if (!gpm_scan_at_eol(sc)) {
        gpm_scan_token(sc, &t, &n);
        return gpm_scan_error(sc, "expected end of line after '{', found %s", quote(t, n, q));
    }
    return 0;
}

static int parse_channel(const char *t, size_t n, gpm_chan_t *c)
{
    for (int k = GPM_CH_XPOS; k <= GPM_CH_ZROT; k++)
        if (gpm_tok_eq_nocase(t, n, gpm_chan_name((gpm_chan_t)k))) {
            *c = (gpm_chan_t)k;
            return 0;
        }
    return -1;
}

static int end_of_line(gpm_scan_t *sc, const char *after)
{
    const char *t;
    size_t n;
    char q[48];
    if (gpm_scan_at_eol(sc)) return 0;
    gpm_scan_token(sc, &t, &n);
    return gpm_scan_error(sc, "expected end of line after %s, found %s", after, quote(t, n, q));
}

static const char *kind(const gpm_joint_t *j, int parent)
{
    return j->end_site ? "End Site" : parent < 0 ? "ROOT" : "JOINT";
}

static int push(open_t **st, int *depth, int *cap, int j, long line)
{
    if (*depth == *cap) {
        int nc = *cap ? *cap * 2 : 64;
        open_t *p = gpm_realloc(*st, (size_t)nc, sizeof *p);
        if (!p) return GPM_ENOMEM;
        *st = p;
        *cap = nc;
    }
    (*st)[*depth] = (open_t){j, line, 0, 0};
    (*depth)++;
    return 0;
}

static int add_joint(gpm_scan_t *sc, gpm_skeleton_t *s, const char *name, int parent)
{
    if (s->njoints >= GPM_BVH_MAX_JOINTS)
        return gpm_error(GPM_ENOMEM, "%s:%ld: more than %d joints", sc->path, sc->line, GPM_BVH_MAX_JOINTS);
    int j = gpm_skeleton_add_joint(s, name, parent);
    if (j < 0) return j;
    s->joints[j].euler = GPM_EULER_BVH;
    s->joints[j].nchan = 0;
    s->joints[j].end_site = 0;
    return j;
}

static int parse_offset(gpm_scan_t *sc, open_t *o, gpm_joint_t *jj)
{
    double v[3];
    int rc;
    if (o->seen_offset) return gpm_scan_error(sc, "expected one OFFSET per joint, found a second");
    for (int k = 0; k < 3; k++)
        if ((rc = gpm_scan_double(sc, &v[k], "3 OFFSET values")) < 0) return rc;
    if ((rc = end_of_line(sc, "the 3 OFFSET values")) < 0) return rc;
    memcpy(jj->offset, v, sizeof v);
    o->seen_offset = 1;
    return 0;
}

static int parse_channels(gpm_scan_t *sc, open_t *o, gpm_joint_t *jj)
{
    const char *t;
    size_t n;
    char q[48];
    long nc;
    int rc;
    if (jj->end_site) return gpm_scan_error(sc, "expected OFFSET or '}' in End Site, found CHANNELS");
    if (o->seen_chan) return gpm_scan_error(sc, "expected one CHANNELS per joint, found a second");
    if ((rc = gpm_scan_long(sc, &nc, 0, 6, "a channel count")) < 0) return rc;
    for (long k = 0; k < nc; k++) {
        gpm_chan_t c;
        if (!gpm_scan_token(sc, &t, &n)) return gpm_scan_error(sc, "expected %ld channel names, found %ld", nc, k);
        if (parse_channel(t, n, &c) < 0)
            return gpm_scan_error(sc, "expected a channel name (Xposition .. Zrotation), found %s", quote(t, n, q));
        for (long i = 0; i < k; i++)
            if (jj->chan[i] == c) return gpm_scan_error(sc, "expected distinct channels, found %s twice", quote(t, n, q));
        jj->chan[k] = c;
    }
    jj->nchan = (int)nc;
    if ((rc = end_of_line(sc, "the channel names")) < 0) return rc;
    o->seen_chan = 1;
    return 0;
}

static int parse_hierarchy(gpm_scan_t *sc, gpm_skeleton_t *s)
{
    const char *t;
    size_t n;
    char q[48], name[MAX_NAME];
    open_t *st = NULL;
    int depth = 0, cap = 0, rc = 0, brace;

    if (!next_tok(sc, &t, &n)) return gpm_scan_error(sc, "expected HIERARCHY, found end of file");
    if (!gpm_tok_eq_nocase(t, n, "HIERARCHY"))
        return gpm_scan_error(sc, "expected HIERARCHY, found %s", quote(t, n, q));
    if ((rc = end_of_line(sc, "HIERARCHY")) < 0) return rc;

    for (;;) {
        if (!next_tok(sc, &t, &n)) {
            if (depth > 0) {
                open_t *o = &st[depth - 1];
                const gpm_joint_t *jj = &s->joints[o->j];
                rc = gpm_scan_error(sc, "expected '}' closing %s %s (line %ld), found end of file",
                                    kind(jj, jj->parent), jj->end_site ? "" : jj->name, o->line);
            } else {
                rc = gpm_scan_error(sc, "expected ROOT or MOTION, found end of file");
            }
            goto out;
        }
        long line = sc->line;
        if (depth == 0) {
            if (gpm_tok_eq_nocase(t, n, "ROOT")) {
                int j;
                if ((rc = read_name(sc, "ROOT", name, &brace)) < 0) goto out;
                if ((rc = j = add_joint(sc, s, name, -1)) < 0) goto out;
                if ((rc = push(&st, &depth, &cap, j, line)) < 0) goto out;
                if ((rc = expect_open(sc, brace, "ROOT", name)) < 0) goto out;
            } else if (gpm_tok_eq_nocase(t, n, "MOTION")) {
                if (s->njoints == 0) {
                    rc = gpm_scan_error(sc, "expected ROOT before MOTION, found MOTION");
                    goto out;
                }
                rc = end_of_line(sc, "MOTION");
                goto out;
            } else {
                rc = gpm_scan_error(sc, "expected ROOT or MOTION, found %s", quote(t, n, q));
                goto out;
            }
            continue;
        }
        open_t *o = &st[depth - 1];
        int cur = o->j;
        int is_end = s->joints[cur].end_site;
        if (gpm_tok_eq_nocase(t, n, "OFFSET")) {
            if ((rc = parse_offset(sc, o, &s->joints[cur])) < 0) goto out;
        } else if (gpm_tok_eq_nocase(t, n, "CHANNELS")) {
            if ((rc = parse_channels(sc, o, &s->joints[cur])) < 0) goto out;
        } else if (gpm_tok_eq_nocase(t, n, "JOINT") || gpm_tok_eq_nocase(t, n, "End")) {
            int end = !gpm_tok_eq_nocase(t, n, "JOINT"), j;
            if (is_end) {
                rc = gpm_scan_error(sc, "expected OFFSET or '}' in End Site, found %s", quote(t, n, q));
                goto out;
            }
            if (!o->seen_offset) {
                rc = gpm_scan_error(sc, "expected OFFSET in %s %s, found %s",
                                    kind(&s->joints[cur], s->joints[cur].parent), s->joints[cur].name, quote(t, n, q));
                goto out;
            }
            if (end) {
                if (!gpm_scan_token(sc, &t, &n) || !gpm_tok_eq_nocase(t, n, "Site")) {
                    rc = gpm_scan_error(sc, "expected 'Site' after 'End', found %s", quote(t, n, q));
                    goto out;
                }
                /* Some exporters name End Sites ("End Site Head_End"): the name is ignored. */
                brace = 0;
                while (gpm_scan_token(sc, &t, &n)) brace = n == 1 && t[0] == '{';
                if ((rc = j = add_joint(sc, s, "", cur)) < 0) goto out;
                s->joints[j].end_site = 1;
                strcpy(name, "");
            } else {
                if ((rc = read_name(sc, "JOINT", name, &brace)) < 0) goto out;
                if ((rc = j = add_joint(sc, s, name, cur)) < 0) goto out;
            }
            if ((rc = push(&st, &depth, &cap, j, line)) < 0) goto out;
            if ((rc = expect_open(sc, brace, end ? "End Site" : "JOINT", name)) < 0) goto out;
        } else if (n == 1 && t[0] == '}') {
            if (!o->seen_offset) {
                rc = gpm_scan_error(sc, "expected OFFSET in %s %s, found '}'",
                                    kind(&s->joints[cur], s->joints[cur].parent), s->joints[cur].name);
                goto out;
            }
            if ((rc = end_of_line(sc, "'}'")) < 0) goto out;
            depth--;
        } else if (gpm_tok_eq_nocase(t, n, "MOTION")) {
            /* Report the innermost open block: that is where a '}' went missing. */
            const gpm_joint_t *jj = &s->joints[cur];
            rc = gpm_scan_error(sc, "expected '}' closing %s %s (line %ld), found MOTION",
                                kind(jj, jj->parent), jj->end_site ? "" : jj->name, o->line);
            goto out;
        } else {
            rc = gpm_scan_error(sc, "expected OFFSET, CHANNELS, JOINT, End Site or '}', found %s", quote(t, n, q));
            goto out;
        }
    }
out:
    free(st);
    return rc;
}

/* End Sites are named "<parent>_End", with "_2", "_3"... when that name is taken. */
static int name_end_sites(gpm_skeleton_t *s)
{
    char buf[MAX_NAME + 32];
    for (int j = 0; j < s->njoints; j++) {
        gpm_joint_t *jj = &s->joints[j];
        if (!jj->end_site) continue;
        snprintf(buf, sizeof buf, "%s_End", s->joints[jj->parent].name);
        for (int k = 2; gpm_skeleton_find(s, buf) >= 0; k++)
            snprintf(buf, sizeof buf, "%s_End_%d", s->joints[jj->parent].name, k);
        char *nm = gpm_strdup(buf);
        if (!nm) return GPM_ENOMEM;
        free(s->joints[j].name);
        s->joints[j].name = nm;
    }
    return 0;
}

/* ------------------------------------------------------------------------------------------ */
/* MOTION */

/* Match word (ASCII case-insensitive) at the cursor and advance past it. */
static int match_word(gpm_scan_t *sc, const char *w)
{
    size_t n = strlen(w);
    if ((size_t)(sc->end - sc->p) < n || !gpm_tok_eq_nocase(sc->p, n, w)) return 0;
    sc->p += n;
    return 1;
}

static int expect_colon(gpm_scan_t *sc, const char *what)
{
    char q[48];
    const char *t;
    size_t n;
    gpm_scan_blank(sc);
    if (sc->p < sc->end && *sc->p == ':') {
        sc->p++;
        return 0;
    }
    gpm_scan_token(sc, &t, &n);
    return gpm_scan_error(sc, "expected '%s:', found %s", what, quote(t, n, q));
}

static int parse_frames_line(gpm_scan_t *sc, long *nframes)
{
    const char *t;
    size_t n;
    char q[48];
    int rc;
    gpm_scan_space(sc);
    if (!match_word(sc, "Frames")) {
        gpm_scan_token(sc, &t, &n);
        return gpm_scan_error(sc, "expected 'Frames:', found %s", n ? quote(t, n, q) : "end of file");
    }
    if ((rc = expect_colon(sc, "Frames")) < 0) return rc;
    gpm_scan_token(sc, &t, &n);
    size_t i = (n > 0 && t[0] == '+') ? 1 : 0;
    if (i == n) return gpm_scan_error(sc, "expected a frame count, found %s", quote(t, n, q));
    uint64_t v = 0;
    for (size_t k = i; k < n; k++) {
        if (!is_digit(t[k])) return gpm_scan_error(sc, "expected a frame count >= 0, found %s", quote(t, n, q));
        if (v <= (uint64_t)GPM_BVH_MAX_FRAMES) v = v * 10 + (uint64_t)(t[k] - '0');
    }
    if (v > (uint64_t)GPM_BVH_MAX_FRAMES)
        return gpm_error(GPM_ENOMEM, "%s:%ld: expected at most %ld frames, found Frames: %s", sc->path,
                         sc->line, GPM_BVH_MAX_FRAMES, quote(t, n, q));
    *nframes = (long)v;
    return end_of_line(sc, "the frame count");
}

static int parse_frame_time_line(gpm_scan_t *sc, double *ft)
{
    const char *t;
    size_t n;
    char q[48];
    int rc;
    gpm_scan_space(sc);
    if (!match_word(sc, "Frame")) goto bad;
    gpm_scan_blank(sc);
    if (!match_word(sc, "Time")) goto bad;
    if ((rc = expect_colon(sc, "Frame Time")) < 0) return rc;
    gpm_scan_token(sc, &t, &n);
    if (gpm_parse_double(t, n, ft) < 0 || !(*ft > 0.0))
        return gpm_scan_error(sc, "expected a positive Frame Time in seconds, found %s", quote(t, n, q));
    return end_of_line(sc, "the frame time");
bad:
    gpm_scan_token(sc, &t, &n);
    return gpm_scan_error(sc, "expected 'Frame Time:', found %s", n ? quote(t, n, q) : "end of file");
}

/* The frame block: nframes lines of nchan numbers; blank lines are skipped. */
static int parse_frames(gpm_scan_t *sc, long nframes, int nchan, const double *unit, double *data,
                        long frames_line)
{
    const char *p = sc->p, *end = sc->end;
    long line = sc->line;
    char q[48];
    int rc = 0;
    for (long f = 0; f < nframes; f++) {
        /* skip blank lines */
        for (;;) {
            while (p < end && is_blank(*p)) p++;
            if (p < end && is_eol(*p)) {
                if (*p == '\r' && p + 1 < end && p[1] == '\n') p++;
                p++;
                line++;
            } else {
                break;
            }
        }
        if (p >= end) {
            rc = gpm_error(GPM_EDATA, "%s:%ld: expected %ld frames (Frames: on line %ld), found %ld",
                           sc->path, line, nframes, frames_line, f);
            goto out;
        }
        double *row = data + (size_t)f * (size_t)nchan;
        int k = 0;
        for (;;) {
            while (p < end && is_blank(*p)) p++;
            if (p >= end || is_eol(*p)) break;
            if (k == nchan) {
                /* count the extra values for the message */
                int extra = 0;
                while (p < end && !is_eol(*p)) {
                    while (p < end && is_blank(*p)) p++;
                    if (p >= end || is_eol(*p)) break;
                    extra++;
                    while (p < end && !is_blank(*p) && !is_eol(*p)) p++;
                }
                rc = gpm_error(GPM_EDATA, "%s:%ld: expected %d channel values, found %d", sc->path,
                               line, nchan, nchan + extra);
                goto out;
            }
            double v;
            const char *e = gpm_parse_number(p, end, &v);
            if (!e || (e < end && !is_blank(*e) && !is_eol(*e))) {
                const char *te = p;
                while (te < end && !is_blank(*te) && !is_eol(*te)) te++;
                rc = gpm_error(GPM_EDATA, "%s:%ld: expected channel value %d of %d (a finite decimal number), found %s",
                               sc->path, line, k + 1, nchan, quote(p, (size_t)(te - p), q));
                goto out;
            }
            row[k] = v * unit[k];
            k++;
            p = e;
        }
        if (k < nchan) {
            rc = gpm_error(GPM_EDATA, "%s:%ld: expected %d channel values, found %d", sc->path, line, nchan, k);
            goto out;
        }
        if (p < end) {
            if (*p == '\r' && p + 1 < end && p[1] == '\n') p++;
            p++;
            line++;
        }
    }
    /* Only blanks may follow the last frame. */
    for (;;) {
        while (p < end && is_blank(*p)) p++;
        if (p < end && is_eol(*p)) {
            if (*p == '\r' && p + 1 < end && p[1] == '\n') p++;
            p++;
            line++;
        } else {
            break;
        }
    }
    if (p < end)
        rc = gpm_error(GPM_EDATA, "%s:%ld: expected end of file after %ld frames (Frames: on line %ld), found more data",
                       sc->path, line, nframes, frames_line);
out:
    sc->p = p;
    sc->line = line;
    return rc;
}

/* ------------------------------------------------------------------------------------------ */
/* Up axis and unit detection */

/* Median extent per axis of the world positions of the non-root joints over up to DETECT_FRAMES
 * evenly spaced frames (offsets only when there are no frames). */
static int median_extent(const gpm_clip_t *c, double ext[3])
{
    const gpm_skeleton_t *s = c->skel;
    int nj = s->njoints;
    int nf = c->nframes, ns = nf < DETECT_FRAMES ? nf : DETECT_FRAMES, only_roots = 1;
    for (int j = 0; j < nj; j++)
        if (s->joints[j].parent >= 0) only_roots = 0;
    double *pos = gpm_malloc((size_t)nj, 3 * sizeof *pos);
    double *e = gpm_malloc((size_t)(ns ? ns : 1), 3 * sizeof *e);
    if (!pos || !e) {
        free(pos);
        free(e);
        return GPM_ENOMEM;
    }
    if (ns == 0) {
        /* rest pose: offsets only */
        for (int j = 0; j < nj; j++) {
            int p = s->joints[j].parent;
            for (int a = 0; a < 3; a++) pos[3 * j + a] = s->joints[j].offset[a] + (p >= 0 ? pos[3 * p + a] : 0.0);
        }
        for (int a = 0; a < 3; a++) {
            double lo = INFINITY, hi = -INFINITY;
            for (int j = 0; j < nj; j++) {
                if (pos[3 * j + a] < lo) lo = pos[3 * j + a];
                if (pos[3 * j + a] > hi) hi = pos[3 * j + a];
            }
            ext[a] = hi - lo;
        }
    } else {
        for (int i = 0; i < ns; i++) {
            long f = ns == 1 ? 0 : (long)((double)i * (nf - 1) / (ns - 1));
            gpm_skeleton_fk(s, c->data + (size_t)f * (size_t)s->nchan, pos, NULL);
            for (int a = 0; a < 3; a++) {
                double lo = INFINITY, hi = -INFINITY;
                for (int j = 0; j < nj; j++) {
                    /* Roots are skipped: some exporters (Bandai) keep a root at the world origin
                     * above the moving Hips, which would measure the walk, not the figure. */
                    if (s->joints[j].parent < 0 && !only_roots) continue;
                    if (pos[3 * j + a] < lo) lo = pos[3 * j + a];
                    if (pos[3 * j + a] > hi) hi = pos[3 * j + a];
                }
                e[(size_t)a * ns + i] = hi - lo;
            }
        }
        for (int a = 0; a < 3; a++) {
            qsort(e + (size_t)a * ns, (size_t)ns, sizeof *e, gpm_cmp_double);
            ext[a] = ns % 2 ? e[(size_t)a * ns + ns / 2]
                            : 0.5 * (e[(size_t)a * ns + ns / 2 - 1] + e[(size_t)a * ns + ns / 2]);
        }
    }
    free(pos);
    free(e);
    return 0;
}

/* The unit among common ones that makes a figure of height h units closest to 1.7 m. */
static double guess_unit(double h)
{
    static const double units[5] = {1.0, 0.01, 0.001, 0.0254, 0.0254 / 0.45};
    double best = 1.0, bd = INFINITY;
    if (!(h > 0.0) || !isfinite(h)) return 0.0;
    for (int k = 0; k < 5; k++) {
        double d = fabs(log(h * units[k] / 1.7));
        if (d < bd) {
            bd = d;
            best = units[k];
        }
    }
    return best;
}

/* ------------------------------------------------------------------------------------------ */

int gpm_bvh_parse(const char *path, const char *buf, size_t len, const gpm_bvh_read_opts_t *opts,
                  gpm_clip_t **out)
{
    gpm_bvh_read_opts_t def;
    gpm_scan_t sc;
    gpm_skeleton_t *s = NULL;
    gpm_clip_t *c = NULL;
    double *unit = NULL;
    long nframes = 0, frames_line;
    double ft = 0.0;
    int rc;

    *out = NULL;
    if (!opts) {
        gpm_bvh_read_opts_init(&def);
        opts = &def;
    }
    if (opts->up < -1 || opts->up > 2) return gpm_error(GPM_EUSAGE, "%s: up axis must be -1, 0, 1 or 2, not %d", path, opts->up);
    if (!(opts->unit_m >= 0.0) || !isfinite(opts->unit_m))
        return gpm_error(GPM_EUSAGE, "%s: unit must be a finite number of metres >= 0", path);
    if (opts->first < 0 || opts->last < 0 || (opts->last > 0 && opts->first > opts->last))
        return gpm_error(GPM_EUSAGE, "%s: bad frame range %ld..%ld", path, opts->first, opts->last);

    s = gpm_skeleton_init();
    if (!s) return GPM_ENOMEM;
    s->source = GPM_SRC_BVH;
    gpm_scan_init(&sc, path, buf, len);
    if ((rc = parse_hierarchy(&sc, s)) < 0) goto fail;
    if ((rc = name_end_sites(s)) < 0) goto fail;
    if ((rc = gpm_skeleton_finish(s)) < 0) goto fail;
    if (s->nchan == 0) {
        rc = gpm_scan_error(&sc, "expected at least one channel in HIERARCHY, found none");
        goto fail;
    }
    if ((rc = parse_frames_line(&sc, &nframes)) < 0) goto fail;
    frames_line = sc.line;
    if ((rc = parse_frame_time_line(&sc, &ft)) < 0) goto fail;
    if (!gpm_scan_eol(&sc) && !gpm_scan_eof(&sc)) {
        rc = gpm_scan_error(&sc, "expected end of line after the frame time");
        goto fail;
    }

    {
        /* Every value needs a digit and a separator: a count the remaining bytes cannot hold is
         * refused before allocating anything for it. */
        uint64_t nvals = (uint64_t)nframes * (uint64_t)s->nchan;
        uint64_t remain = (uint64_t)(sc.end - sc.p);
        uint64_t cap = (uint64_t)gpm_file_get_max() / 2; /* values fit in max bytes of text */
        if (nvals > 0 && 2 * nvals - 1 > remain) {
            rc = gpm_error(GPM_EDATA, "%s:%ld: Frames: %ld x %d channels needs at least %llu bytes of frame data, found %llu (the file holds fewer frames)",
                           path, frames_line, nframes, s->nchan, (unsigned long long)(2 * nvals - 1),
                           (unsigned long long)remain);
            goto fail;
        }
        if (nvals > cap) {
            rc = gpm_error(GPM_ENOMEM, "%s:%ld: Frames: %ld x %d channels exceeds the cap of %llu values",
                           path, frames_line, nframes, s->nchan, (unsigned long long)cap);
            goto fail;
        }
    }
    unit = gpm_malloc((size_t)s->nchan, sizeof *unit);
    if (!unit) { rc = GPM_ENOMEM; goto fail; }
    for (int j = 0; j < s->njoints; j++)
        for (int k = 0; k < s->joints[j].nchan; k++) {
            gpm_chan_t ch = s->joints[j].chan[k];
            unit[s->joints[j].chan0 + k] = (ch >= GPM_CH_XROT && ch <= GPM_CH_ZROT) ? GPM_DEG2RAD : 1.0;
        }

    c = gpm_clip_init(s, (int)nframes, ft);
    s = NULL;
    if (!c) { rc = GPM_ENOMEM; goto fail; }
    if ((rc = parse_frames(&sc, nframes, c->skel->nchan, unit, c->data, frames_line)) < 0) goto fail;

    {
        long first = opts->first > 0 ? opts->first : 1;
        long last = opts->last > 0 ? opts->last : nframes;
        if (nframes > 0 && (first > nframes || last > nframes)) {
            rc = gpm_error(GPM_EUSAGE, "%s: frame range %ld..%ld outside the file's 1..%ld", path, first, last, nframes);
            goto fail;
        }
        if (nframes > 0 && (first > 1 || last < nframes)) {
            size_t w = (size_t)c->skel->nchan;
            memmove(c->data, c->data + (size_t)(first - 1) * w, (size_t)(last - first + 1) * w * sizeof *c->data);
            c->nframes = (int)(last - first + 1);
        }
    }

    {
        double ext[3];
        gpm_skeleton_t *sk = c->skel;
        if ((rc = median_extent(c, ext)) < 0) goto fail;
        if (opts->up >= 0) {
            sk->up = opts->up;
        } else {
            sk->up = 1;
            if (ext[0] > ext[sk->up]) sk->up = 0;
            if (ext[2] > ext[sk->up]) sk->up = 2;
        }
        sk->unit_m = opts->unit_m > 0.0 ? opts->unit_m : guess_unit(ext[sk->up]);
    }
    if (!c->source && !(c->source = gpm_strdup(path))) { rc = GPM_ENOMEM; goto fail; }
    free(unit);
    *out = c;
    return 0;

fail:
    free(unit);
    gpm_skeleton_destroy(s);
    gpm_clip_destroy(c);
    return rc;
}

int gpm_bvh_read(const char *path, const gpm_bvh_read_opts_t *opts, gpm_clip_t **out)
{
    char *buf;
    size_t len;
    int rc;
    *out = NULL;
    if ((rc = gpm_file_slurp(path, &buf, &len)) < 0) return rc;
    rc = gpm_bvh_parse(path, buf, len, opts, out);
    free(buf);
    return rc;
}

/* ------------------------------------------------------------------------------------------ */
/* Writer */

typedef struct {
    gpm_str_t *o;
    const gpm_skeleton_t *s;
    const int *child, *sib;
    const unsigned char *wpos, *wrot;
    const int (*order)[3];
    const double *off; /* 3 per joint, scaled */
    int *seq, nseq;    /* joints with channels in written order */
    const int *hint;   /* 1: frame 1 starts from the file's own angles (same order) */
    double *ang;       /* 3 per joint: the previous frame's written angles, for continuity */
    double scale;
} wctx_t;

static int put_num(gpm_str_t *o, double x)
{
    char b[64];
    int n;
    if (!isfinite(x)) return gpm_error(GPM_EDATA, "refusing to write a non-finite number to BVH");
    /* Beyond 1e15 "%.6f" would print hundreds of digits: switch to the shortest round-trip form,
     * which every BVH reader parses as a float too. */
    if (fabs(x) >= 1e15) n = gpm_format_double(b, sizeof b, x);
    else n = snprintf(b, sizeof b, "%.6f", x);
    if (n < 0 || (size_t)n >= sizeof b) return gpm_error(GPM_EDATA, "cannot format %g for BVH", x);
    if (strcmp(b, "-0.000000") == 0) return gpm_str_puts(o, "0.000000");
    return gpm_str_putsn(o, b, (size_t)n);
}

static int indent(gpm_str_t *o, int d)
{
    for (int i = 0; i < d; i++)
        if (gpm_str_putc(o, '\t') < 0) return GPM_ENOMEM;
    return 0;
}

/* Names are single tokens in BVH: blanks, control bytes and braces become '_'. */
static int put_name(gpm_str_t *o, const char *nm)
{
    if (!*nm) return gpm_str_putc(o, '_');
    for (const char *p = nm; *p; p++) {
        unsigned char c = (unsigned char)*p;
        if (gpm_str_putc(o, (c <= 32 || c == 127 || c == '{' || c == '}') ? '_' : *p) < 0) return GPM_ENOMEM;
    }
    return 0;
}

static int write_joint(wctx_t *w, int j, int d)
{
    gpm_str_t *o = w->o;
    const gpm_joint_t *jj = &w->s->joints[j];
    static const char *axn = "XYZ";
    int rc = 0, leaf_end = jj->end_site && w->child[j] < 0 && jj->parent >= 0;
    if ((rc = indent(o, d)) < 0) return rc;
    if (leaf_end) {
        rc = gpm_str_puts(o, "End Site\n");
    } else {
        if ((rc = gpm_str_puts(o, jj->parent < 0 ? "ROOT " : "JOINT ")) < 0) return rc;
        if ((rc = put_name(o, jj->name)) < 0) return rc;
        rc = gpm_str_putc(o, '\n');
    }
    if (rc < 0 || (rc = indent(o, d)) < 0 || (rc = gpm_str_puts(o, "{\n")) < 0) return rc;
    if ((rc = indent(o, d + 1)) < 0 || (rc = gpm_str_puts(o, "OFFSET")) < 0) return rc;
    for (int a = 0; a < 3; a++)
        if ((rc = gpm_str_putc(o, ' ')) < 0 || (rc = put_num(o, w->off[3 * j + a])) < 0) return rc;
    if ((rc = gpm_str_putc(o, '\n')) < 0) return rc;
    if (!leaf_end) {
        int nc = (w->wpos[j] ? 3 : 0) + (w->wrot[j] ? 3 : 0);
        if ((rc = indent(o, d + 1)) < 0 || (rc = gpm_str_printf(o, "CHANNELS %d", nc)) < 0) return rc;
        if (w->wpos[j] && (rc = gpm_str_puts(o, " Xposition Yposition Zposition")) < 0) return rc;
        if (w->wrot[j])
            for (int k = 0; k < 3; k++)
                if ((rc = gpm_str_printf(o, " %crotation", axn[w->order[j][k]])) < 0) return rc;
        if ((rc = gpm_str_putc(o, '\n')) < 0) return rc;
        if (nc) w->seq[w->nseq++] = j;
        for (int c = w->child[j]; c >= 0; c = w->sib[c])
            if ((rc = write_joint(w, c, d + 1)) < 0) return rc;
    }
    if ((rc = indent(o, d)) < 0 || (rc = gpm_str_puts(o, "}\n")) < 0) return rc;
    return 0;
}

static int parse_order(const char *str, int order[3])
{
    if (!str || strlen(str) != 3) return -1;
    for (int k = 0; k < 3; k++) {
        char ch = str[k];
        if (ch >= 'a' && ch <= 'z') ch = (char)(ch - 'a' + 'A');
        if (ch < 'X' || ch > 'Z') return -1;
        order[k] = ch - 'X';
    }
    if (order[0] == order[1] || order[1] == order[2] || order[0] == order[2]) return -1;
    return 0;
}

/* The joint's own rotation order when it has exactly 3 distinct rotation channels. */
static int own_order(const gpm_joint_t *j, int order[3])
{
    int n = 0;
    for (int k = 0; k < j->nchan; k++)
        if (j->chan[k] >= GPM_CH_XROT && j->chan[k] <= GPM_CH_ZROT) {
            if (n == 3) return -1;
            order[n++] = (int)(j->chan[k] - GPM_CH_XROT);
        }
    if (n != 3 || order[0] == order[1] || order[1] == order[2] || order[0] == order[2]) return -1;
    return 0;
}

/* One joint's written rotation angles for a frame, continuous with the previous frame's. */
static void frame_angles(wctx_t *w, int j, int f, const double *row, double a3[3])
{
    const gpm_joint_t *jj = &w->s->joints[j];
    double L[9], prev[3];
    const double *pp = NULL;
    gpm_joint_local_rotation(jj, row, L);
    if (f > 0) {
        pp = w->ang + 3 * j;
    } else if (w->hint[j]) {
        /* frame 1: stay near the file's own angles, so a re-written BVH keeps them */
        for (int k = 0; k < jj->nchan; k++)
            if (jj->chan[k] >= GPM_CH_XROT && jj->chan[k] <= GPM_CH_ZROT)
                for (int i = 0; i < 3; i++)
                    if (w->order[j][i] == (int)(jj->chan[k] - GPM_CH_XROT)) prev[i] = row[jj->chan0 + k];
        pp = prev;
        for (int i = 0; i < 3; i++)
            if (!(fabs(prev[i]) < 1e6)) pp = NULL; /* absurd angles: start from (-pi, pi] */
    }
    gpm_mat_to_euler_near(L, w->order[j], GPM_EULER_BVH, pp, a3);
    memcpy(w->ang + 3 * j, a3, 3 * sizeof *a3);
}

static int write_frame(wctx_t *w, int f, const double *row)
{
    const gpm_skeleton_t *s = w->s;
    int rc, first = 1;
    for (int k = 0; k < s->nchan; k++)
        if (!isfinite(row[k]))
            return gpm_error(GPM_EDATA, "BVH writer: frame %d channel %d is not a finite number", f + 1, k + 1);
    for (int q = 0; q < w->nseq; q++) {
        int j = w->seq[q];
        double v[6];
        int nv = 0;
        if (w->wpos[j]) {
            gpm_joint_local_translation(s, j, row, v);
            for (int a = 0; a < 3; a++) v[a] *= w->scale;
            nv = 3;
        }
        if (w->wrot[j]) {
            frame_angles(w, j, f, row, v + nv);
            for (int a = 0; a < 3; a++) v[nv + a] *= GPM_RAD2DEG;
            nv += 3;
        }
        for (int a = 0; a < nv; a++) {
            if (!first && (rc = gpm_str_putc(w->o, ' ')) < 0) return rc;
            if ((rc = put_num(w->o, v[a])) < 0) return rc;
            first = 0;
        }
    }
    return gpm_str_putc(w->o, '\n');
}

/* Which channels each joint gets in the file, its rotation order and its fixed offset. */
static int plan_joints(const gpm_clip_t *clip, const gpm_bvh_write_opts_t *opts, const int *forced, int *child,
                       int *sib, unsigned char *wpos, unsigned char *wrot, int (*order)[3], int *hint, double scale,
                       double *off)
{
    const gpm_skeleton_t *s = clip->skel;
    int nj = s->njoints, has_len_any = 0;
    for (int j = 0; j < nj; j++) child[j] = sib[j] = -1;
    for (int j = nj - 1; j >= 0; j--) {
        int p = s->joints[j].parent;
        if (p >= j || p < -1)
            return gpm_error(GPM_EUSAGE, "BVH writer: joint %d has parent %d (parents must come first)", j, p);
        if (p >= 0) {
            sib[j] = child[p];
            child[p] = j;
        }
    }
    for (int j = 0; j < nj; j++) {
        const gpm_joint_t *jj = &s->joints[j];
        int own[3];
        for (int k = 0; k < jj->nchan; k++) {
            gpm_chan_t ch = jj->chan[k];
            if (ch <= GPM_CH_ZPOS) wpos[j] = 1;
            else if (ch <= GPM_CH_ZROT) wrot[j] = 1;
            else has_len_any = 1;
        }
        if (j == 0) wpos[j] = 1;
        if (jj->end_site && child[j] < 0 && jj->parent >= 0) wpos[j] = wrot[j] = 0;
        if (opts->order) {
            memcpy(order[j], forced, 3 * sizeof *forced);
        } else if (!(s->source == GPM_SRC_BVH && jj->euler == GPM_EULER_BVH && own_order(jj, order[j]) == 0)) {
            order[j][0] = 2, order[j][1] = 0, order[j][2] = 1;
        }
        hint[j] = jj->euler == GPM_EULER_BVH && own_order(jj, own) == 0 && memcmp(own, order[j], sizeof own) == 0;
    }
    if (has_len_any)
        gpm_log(GPM_LOG_WARN, "BVH cannot express bone-length channels: the first frame's lengths are folded into the offsets");
    /* With length channels anywhere, a fixed offset is the first frame's translation. */
    for (int j = 0; j < nj; j++) {
        double t[3];
        if (has_len_any && !wpos[j] && clip->nframes > 0) gpm_joint_local_translation(s, j, clip->data, t);
        else memcpy(t, s->joints[j].offset, sizeof t);
        for (int a = 0; a < 3; a++) off[3 * j + a] = t[a] * scale;
    }
    return 0;
}

int gpm_bvh_write(const gpm_clip_t *clip, const gpm_bvh_write_opts_t *opts, gpm_str_t *out)
{
    gpm_bvh_write_opts_t def;
    int forced[3], rc = 0;
    if (!opts) {
        gpm_bvh_write_opts_init(&def);
        opts = &def;
    }
    if (!clip || !clip->skel || clip->skel->njoints <= 0 || clip->nframes < 0 ||
        (clip->nframes > 0 && !clip->data))
        return gpm_error(GPM_EUSAGE, "BVH writer: empty or incomplete clip");
    double scale;
    if ((rc = gpm_bvh_write_scale(clip->skel, opts, &scale)) < 0) return rc;
    if (opts->order && parse_order(opts->order, forced) < 0)
        return gpm_error(GPM_EUSAGE, "BVH writer: rotation order must be 3 distinct letters of XYZ, not '%s'", opts->order);
    if (!(clip->frame_time > 0.0) || !isfinite(clip->frame_time))
        return gpm_error(GPM_EUSAGE, "BVH writer: frame time must be positive");

    const gpm_skeleton_t *s = clip->skel;
    int nj = s->njoints;
    int *child = gpm_malloc((size_t)nj, sizeof *child), *sib = gpm_malloc((size_t)nj, sizeof *sib);
    int *seq = gpm_malloc((size_t)nj, sizeof *seq), (*order)[3] = gpm_malloc((size_t)nj, sizeof *order);
    int *hint = gpm_calloc((size_t)nj, sizeof *hint);
    unsigned char *wpos = gpm_calloc((size_t)nj, 1), *wrot = gpm_calloc((size_t)nj, 1);
    double *off = gpm_malloc((size_t)nj, 3 * sizeof *off), *ang = gpm_malloc((size_t)nj, 3 * sizeof *ang);
    if (!child || !sib || !seq || !order || !hint || !wpos || !wrot || !off || !ang) {
        rc = GPM_ENOMEM;
        goto out;
    }
    if ((rc = plan_joints(clip, opts, opts->order ? forced : NULL, child, sib, wpos, wrot, order, hint, scale,
                          off)) < 0)
        goto out;

    wctx_t w = {out, s, child, sib, wpos, wrot, (const int (*)[3])order, off, seq, 0, hint, ang, scale};
    if ((rc = gpm_str_puts(out, "HIERARCHY\n")) < 0) goto out;
    for (int j = 0; j < nj; j++)
        if (s->joints[j].parent < 0 && (rc = write_joint(&w, j, 0)) < 0) goto out;
    if ((rc = gpm_str_printf(out, "MOTION\nFrames: %d\nFrame Time: ", clip->nframes)) < 0) goto out;
    /* every digit that reads back: with 8 decimals 1/30 s reads as 30.0000003 fps, which Blender
     * keeps as a frame rate base of 0.99999994 instead of 1 */
    if ((rc = gpm_str_putd(out, clip->frame_time)) == 0) rc = gpm_str_putc(out, '\n');
    for (int f = 0; rc >= 0 && f < clip->nframes; f++)
        rc = write_frame(&w, f, clip->data + (size_t)f * (size_t)s->nchan);
out:
    free(child);
    free(sib);
    free(seq);
    free(order);
    free(hint);
    free(wpos);
    free(wrot);
    free(off);
    free(ang);
    return rc;
}

int gpm_bvh_reread(const gpm_clip_t *clip, const gpm_bvh_write_opts_t *opts, const char *name, gpm_clip_t **out)
{
    gpm_bvh_write_opts_t def;
    gpm_bvh_read_opts_t ro;
    gpm_str_t t = GPM_STR_INIT;
    double k = 1;
    *out = NULL;
    if (!opts) {
        gpm_bvh_write_opts_init(&def);
        opts = &def;
    }
    if (!clip || !clip->skel) return gpm_error(GPM_EUSAGE, "BVH writer: empty or incomplete clip");
    int rc = gpm_bvh_write_scale(clip->skel, opts, &k);
    if (rc >= 0) rc = gpm_bvh_write(clip, opts, &t);
    gpm_bvh_read_opts_init(&ro);
    /* the written unit and up axis, rather than the reader's guesses from the figure's size */
    ro.unit_m = clip->skel->unit_m > 0 && k > 0 ? clip->skel->unit_m / k : 0;
    ro.up = clip->skel->up;
    if (rc >= 0) rc = gpm_bvh_parse(name, t.s, t.l, &ro, out);
    gpm_str_free(&t);
    return rc;
}

int gpm_bvh_save(const char *path, const gpm_clip_t *clip, const gpm_bvh_write_opts_t *opts)
{
    gpm_str_t o = GPM_STR_INIT;
    int rc = gpm_bvh_write(clip, opts, &o);
    if (rc < 0) gpm_error_wrap(rc, "%s", path); /* gpm_file_save's own messages name the path */
    else rc = gpm_file_save(path, o.s ? o.s : "", o.l);
    gpm_str_free(&o);
    return rc;
}
