#include "export.h"

#include <errno.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>
#include <unistd.h>

#include "bvh.h"
#include "fileio.h"
#include "footplant.h"
#include "model_lookup.h"
#include "prior.h"
#include "rotation.h"

/* The pose of refit node r (kept dims): a training row of Y below nbase, else a row of refit.Y. */
static int node_row(const gpm_model_t *m, int r, const gpm_mat_t **Y)
{
    if (r >= 0 && r < m->refit.nbase && r < m->Y.rows) {
        *Y = &m->Y;
        return 0;
    }
    if (r >= m->refit.nbase && r < m->refit.Y.rows) {
        *Y = &m->refit.Y;
        return 0;
    }
    return -1;
}

/* Trajectory joint position and heading of sequence s at frame f, from its own decode. */
static int seq_state(const gpm_model_t *m, int s, int f, gpm_seq_start_t *st)
{
    const gpm_model_seq_t *S = &m->seq[s];
    gpm_clip_t *c = NULL;
    int rc = gpm_feature_decode(&m->layout, m->skel, &m->Y, S->start, f + 1, &S->origin, &c);
    if (rc < 0) return rc;
    int nj = c->skel->njoints, traj = m->layout.traj_joint;
    double *pos = gpm_malloc((size_t)nj, 3 * sizeof *pos), *rot = gpm_malloc((size_t)nj, 9 * sizeof *rot);
    if (!pos || !rot) {
        free(pos);
        free(rot);
        gpm_clip_destroy(c);
        return GPM_ENOMEM;
    }
    gpm_skeleton_fk(c->skel, c->data + (size_t)f * (size_t)c->skel->nchan, pos, rot);
    int u = m->skel->up, fw = (u + 1) % 3, l = (u + 2) % 3;
    double ef[3] = {0, 0, 0}, d[3];
    ef[fw] = 1;
    gpm_mat3_apply(rot + 9 * traj, ef, d);
    memcpy(st->pos, pos + 3 * traj, sizeof st->pos);
    st->heading = atan2(d[l], d[fw]);
    free(pos);
    free(rot);
    gpm_clip_destroy(c);
    return 0;
}

int gpm_export_path_clip(const gpm_model_t *m, int p, int lead_in, int lead_out, gpm_clip_t **out,
                         gpm_export_info_t *info)
{
    return gpm_export_path_clip_fo(m, p, lead_in, lead_out, NULL, out, info);
}

int gpm_export_path_clip_fo(const gpm_model_t *m, int p, int lead_in, int lead_out, const gpm_prior_t *fo,
                            gpm_clip_t **out, gpm_export_info_t *info)
{
    *out = NULL;
    if (!m || p < 0 || p >= m->npaths) return gpm_error(GPM_EUSAGE, "export: path %d out of range", p);
    if (!m->skel || m->layout.nfull == 0)
        return gpm_error(GPM_EUSAGE, "export: the model has no skeleton and layout, so no BVH can be written");
    if (m->Y.rows == 0 || m->Y.rows != m->X.rows)
        return gpm_error(GPM_EUSAGE, "export: the model holds no training poses (Y)");
    if (lead_in < 0 || lead_out < 0) return gpm_error(GPM_EUSAGE, "export: negative lead-in/out");
    const gpm_model_path_t *P = &m->paths[p];
    if (P->nnodes < 1) return gpm_error(GPM_EDATA, "export: path %d has no nodes", p);
    int r0 = P->nodes[0], r1 = P->nodes[P->nnodes - 1];
    int s0 = r0 < m->refit.nbase ? gpm_model_row_seq(m, r0, NULL) : -1, s1 = r1 < m->refit.nbase ? gpm_model_row_seq(m, r1, NULL) : -1;
    if (s0 != P->from || s1 != P->to)
        return gpm_error(GPM_EDATA, "export: path %d (sequence %d -> %d) runs from row %d to row %d, which are "
                                    "not training rows of those sequences", p, P->from, P->to, r0, r1);
    const gpm_model_seq_t *A = &m->seq[s0], *B = &m->seq[s1];
    int f0 = r0 - A->start, f1 = r1 - B->start;
    int nin = f0 < lead_in ? f0 : lead_in, nout = B->nframes - 1 - f1 < lead_out ? B->nframes - 1 - f1 : lead_out;
    int total = nin + P->nnodes + nout, D = m->D, rc;
    gpm_mat_t R = GPM_MAT_INIT;
    if ((rc = gpm_mat_init(&R, total, D)) < 0) return rc;
    int t = 0;
    for (int k = 0; k < nin; k++, t++)
        for (int d = 0; d < D; d++) GPM_AT(&R, t, d) = GPM_AT(&m->Y, A->start + f0 - nin + k, d);
    for (int k = 0; k < P->nnodes; k++, t++) {
        const gpm_mat_t *Y = NULL;
        if (node_row(m, P->nodes[k], &Y) < 0 || Y->cols != D) {
            gpm_mat_destroy(&R);
            return gpm_error(GPM_EDATA, "export: path %d node %d (%d) outside the refit set of %d rows", p, k,
                             P->nodes[k], m->refit.Y.rows);
        }
        if (fo) {
            /* the model's own pose at the node's latent point */
            double *x = gpm_malloc((size_t)m->refit.X.cols + 1, sizeof *x), *y = gpm_malloc((size_t)D + 1, sizeof *y);
            gpm_prior_ws_t *ws = NULL;
            int r2 = x && y ? gpm_prior_ws_init(fo, 1, &ws) : GPM_ENOMEM;
            if (r2 >= 0 && P->nodes[k] >= m->refit.X.rows) r2 = gpm_error(GPM_EDATA, "export: node %d has no latent row", P->nodes[k]);
            if (r2 >= 0) {
                for (int d = 0; d < m->refit.X.cols; d++) x[d] = GPM_AT(&m->refit.X, P->nodes[k], d);
                r2 = gpm_prior_observe(fo, ws, x, y, NULL);
            }
            if (r2 >= 0)
                for (int d = 0; d < D; d++) GPM_AT(&R, t, d) = y[d];
            gpm_prior_ws_destroy(ws);
            free(x);
            free(y);
            if (r2 < 0) {
                gpm_mat_destroy(&R);
                return gpm_error_wrap(r2, "export: path %d, f_O at node %d", p, k);
            }
        } else {
            for (int d = 0; d < D; d++) GPM_AT(&R, t, d) = GPM_AT(Y, P->nodes[k], d);
        }
    }
    for (int k = 0; k < nout; k++, t++)
        for (int d = 0; d < D; d++) GPM_AT(&R, t, d) = GPM_AT(&m->Y, B->start + f1 + 1 + k, d);
    gpm_seq_start_t st;
    if ((rc = seq_state(m, s0, f0 - nin, &st)) < 0 ||
        (rc = gpm_feature_decode(&m->layout, m->skel, &R, 0, total, &st, out)) < 0) {
        gpm_mat_destroy(&R);
        return gpm_error_wrap(rc, "export: path %d", p);
    }
    gpm_mat_destroy(&R);
    if (info) {
        info->source_seq = s0;
        info->source_frame = f0;
        info->target_seq = s1;
        info->target_frame = f1;
        info->lead_in = nin;
        info->path_frames = P->nnodes;
        info->lead_out = nout;
    }
    return 0;
}

int gpm_export_source_clip(const gpm_model_t *m, int q, gpm_clip_t **out)
{
    *out = NULL;
    if (!m || q < 0 || q >= m->nseq) return gpm_error(GPM_EUSAGE, "source clip %d out of range", q);
    if (!m->skel || m->layout.nfull == 0 || m->Y.rows == 0)
        return gpm_error(GPM_EUSAGE, "the model holds no skeleton, layout or training poses");
    const gpm_model_seq_t *S = &m->seq[q];
    return gpm_feature_decode(&m->layout, m->skel, &m->Y, S->start, S->nframes, &S->origin, out);
}

int gpm_export_feet(const gpm_model_t *m, const char *spec, const gpm_contact_opts_t *co, gpm_feet_t *f,
                    double *floor)
{
    for (int p = 0; p < GPM_CONTACT_MAX_POINTS; p++) floor[p] = INFINITY;
    int rc = gpm_feet_find(m->skel, spec, f);
    if (rc <= 0) return rc;
    for (int q = 0; q < m->nseq; q++) {
        gpm_clip_t *c = NULL;
        double *pts = NULL;
        if ((rc = gpm_export_source_clip(m, q, &c)) < 0) return rc;
        rc = gpm_contact_track(c, f, &pts);
        if (rc >= 0) gpm_contact_floor_add(pts, c->nframes, f->npoints, c->skel->up, co, floor);
        free(pts);
        gpm_clip_destroy(c);
        if (rc < 0) return rc;
    }
    return f->nfeet;
}

int gpm_export_same_actions(const gpm_model_t *m, int q, int a, int b)
{
    const char *la = a >= 0 && a < m->nseq ? m->seq[a].action : NULL, *lb = b >= 0 && b < m->nseq ? m->seq[b].action : NULL;
    return (!la && !lb) || (la && strcmp(m->seq[q].action, la) == 0) || (lb && strcmp(m->seq[q].action, lb) == 0);
}

int gpm_export_slide_ref_of(const gpm_model_t *m, const gpm_slide_t *ep, const int *off, int a, int b,
                            const gpm_contact_opts_t *co, double ref[2])
{
    gpm_slide_t *sel = gpm_malloc((size_t)off[m->nseq] + 1, sizeof *sel);
    int n = 0;
    if (!sel) return GPM_ENOMEM;
    for (int q = 0; q < m->nseq; q++)
        if (gpm_export_same_actions(m, q, a, b))
            for (int u = off[q]; u < off[q + 1]; u++) sel[n++] = ep[u];
    int rc = gpm_contact_slide_ref(sel, n, co, ref);
    free(sel);
    return rc;
}

int gpm_export_slide_ref(const gpm_model_t *m, const gpm_feet_t *f, const double *floor, const gpm_contact_opts_t *co,
                         int a, int b, double ref[2])
{
    gpm_slide_t *all = NULL;
    int *off = gpm_calloc((size_t)m->nseq + 1, sizeof *off), rc = off ? 0 : GPM_ENOMEM;
    for (int q = 0; q < m->nseq && rc >= 0; q++) {
        off[q + 1] = off[q];
        if (!gpm_export_same_actions(m, q, a, b)) continue; /* not decoded: its episodes would go unused */
        gpm_clip_t *c = NULL;
        gpm_slide_t *ep = NULL, *grown;
        int n = 0;
        if ((rc = gpm_export_source_clip(m, q, &c)) >= 0 && (rc = gpm_contact_clip_slides(c, f, floor, co, &ep, &n)) >= 0) {
            if (!(grown = realloc(all, ((size_t)off[q] + (size_t)n + 1) * sizeof *all))) rc = GPM_ENOMEM;
            else {
                all = grown;
                memcpy(all + off[q], ep, (size_t)n * sizeof *ep);
                off[q + 1] += n;
            }
        }
        free(ep);
        gpm_clip_destroy(c);
    }
    if (rc >= 0) rc = gpm_export_slide_ref_of(m, all, off, a, b, co, ref);
    free(all);
    free(off);
    return rc < 0 ? rc : 0;
}

static int put_label(char *buf, size_t size, size_t *n, const char *s)
{
    for (; *s; s++) {
        unsigned char c = (unsigned char)*s;
        int ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
                 c == '_' || c == '+' || c == '-';
        if (*n + 1 >= size) return -1;
        buf[(*n)++] = ok ? (char)c : '_';
    }
    buf[*n] = '\0';
    return 0;
}

int gpm_export_clip_name(const gpm_model_t *m, int p, char *buf, size_t size)
{
    if (!m || p < 0 || p >= m->npaths || size == 0) return gpm_error(GPM_EUSAGE, "export: path %d out of range", p);
    const gpm_model_path_t *P = &m->paths[p];
    if (P->from < 0 || P->from >= m->nseq || P->to < 0 || P->to >= m->nseq)
        return gpm_error(GPM_EUSAGE, "export: path %d: sequence out of range", p);
    size_t n = 0;
    char tail[32];
    snprintf(tail, sizeof tail, "-%d.bvh", P->rank + 1);
    if (put_label(buf, size, &n, m->seq[P->from].action) < 0 || put_label(buf, size, &n, "-") < 0 ||
        put_label(buf, size, &n, m->seq[P->to].action) < 0 || n + strlen(tail) + 1 > size)
        return gpm_error(GPM_EUSAGE, "export: clip name of path %d does not fit %zu bytes", p, size);
    memcpy(buf + n, tail, strlen(tail) + 1);
    return 0;
}

/* Path p's clip as export writes it: the path clip with lead_in / lead_out frames (fom: --decode
 * fo, else NULL), then the foot cleanup when feet has any (feet and floor from
 * gpm_export_feet). fs (may be NULL) receives the cleanup's figures. */
static int written_clip(const gpm_model_t *m, int p, int lead_in, int lead_out, const gpm_prior_t *fom,
                        const gpm_feet_t *feet, const double *floor, gpm_clip_t **out, gpm_export_info_t *in,
                        gpm_footplant_stats_t *fs)
{
    gpm_contact_opts_t co;
    gpm_footplant_opts_t fo;
    gpm_footplant_stats_t dummy;
    gpm_contact_opts_init(&co);
    gpm_footplant_opts_init(&fo);
    if (fs) memset(fs, 0, sizeof *fs);
    int rc = gpm_export_path_clip_fo(m, p, lead_in, lead_out, fom, out, in);
    if (rc < 0 || !feet || feet->nfeet == 0) return rc;
    /* a foot sliding along the floor further than the sources of the clip's two actions do is
     * lifted out of the contact band (eval judges it against the same figure) */
    if ((rc = gpm_export_slide_ref(m, feet, floor, &co, m->paths[p].from, m->paths[p].to, fo.slide_ref)) < 0 ||
        (rc = gpm_footplant_fix(*out, feet, floor, &co, &fo, fs ? fs : &dummy)) < 0) {
        gpm_clip_destroy(*out);
        *out = NULL;
    }
    return rc;
}

int gpm_export_cleaned_clip(const gpm_model_t *m, int p, int lead_in, int lead_out, const gpm_feet_t *feet,
                            const double *floor, gpm_clip_t **out, gpm_export_info_t *info)
{
    return written_clip(m, p, lead_in, lead_out, NULL, feet, floor, out, info, NULL);
}

/* The lead-in and lead-out o asks, in frames of m. */
static void leads(const gpm_model_t *m, const gpm_pipeline_opts_t *o, int *lead_in, int *lead_out)
{
    double ft = m->layout.frame_time > 0 ? m->layout.frame_time : 1.0 / 30;
    *lead_in = o->lead_in_s >= 0 ? (int)lround(o->lead_in_s / ft) : o->lead_in;
    *lead_out = o->lead_out_s >= 0 ? (int)lround(o->lead_out_s / ft) : o->lead_out;
}

int gpm_export_written_clip(const gpm_model_t *m, int p, const gpm_pipeline_opts_t *o, gpm_clip_t **out,
                            gpm_export_info_t *info)
{
    gpm_pipeline_opts_t dflt;
    gpm_feet_t feet;
    gpm_contact_opts_t co;
    gpm_prior_t *fom = NULL;
    double floor[GPM_CONTACT_MAX_POINTS];
    int lead_in, lead_out, rc = 0;
    *out = NULL;
    if (!o) {
        gpm_pipeline_opts_init(&dflt);
        o = &dflt;
    }
    if (!m || m->stage != GPM_STAGE_REFIT)
        return gpm_error(GPM_EUSAGE, "export: the model is at stage %s, expected refit",
                         m && gpm_model_stage_name(m->stage) ? gpm_model_stage_name(m->stage) : "?");
    gpm_contact_opts_init(&co);
    feet.nfeet = 0;
    leads(m, o, &lead_in, &lead_out);
    if (o->foot_fix && (rc = gpm_export_feet(m, o->feet, &co, &feet, floor)) < 0) return rc;
    if (o->decode_fo && (rc = gpm_prior_init(m, GPM_PRIOR_REFIT, &fom)) < 0) return rc;
    rc = written_clip(m, p, lead_in, lead_out, fom, &feet, floor, out, info, NULL);
    gpm_prior_destroy(fom);
    return rc;
}

/* mkdir -p */
static int make_dirs(const char *dir)
{
    char *tmp = gpm_strdup(dir);
    if (!tmp) return GPM_ENOMEM;
    size_t n = strlen(tmp);
    for (size_t k = 1; k <= n; k++) {
        if (tmp[k] != '/' && tmp[k] != '\0') continue;
        char save = tmp[k];
        tmp[k] = '\0';
        struct stat sb;
        if (stat(tmp, &sb) != 0) {
            if (mkdir(tmp, 0777) != 0 && errno != EEXIST) {
                int e = errno;
                gpm_error(GPM_EIO, "%s: cannot create folder: %s", tmp, strerror(e));
                free(tmp);
                return GPM_EIO;
            }
        } else if (!S_ISDIR(sb.st_mode)) {
            gpm_error(GPM_EIO, "%s: exists and is not a folder", tmp);
            free(tmp);
            return GPM_EIO;
        }
        tmp[k] = save;
    }
    free(tmp);
    return 0;
}

static int tsv_safe(const char *s) { return !strpbrk(s, "\t\r\n"); }

/* ", frames FIRST-LAST" of sequence s's source file (empty when it records no range). */
static const char *seq_range(const gpm_model_t *m, int s, char *buf, size_t n)
{
    const gpm_model_seq_t *S = &m->seq[s];
    if (S->first >= 1 && S->last >= S->first) snprintf(buf, n, ", frames %d-%d", S->first, S->last);
    else buf[0] = '\0';
    return buf;
}

/* "frame F (T s)": row `row` of sequence s as a frame of its source file, and its time. */
static const char *seq_at(const gpm_model_t *m, int s, int row, char *buf, size_t n)
{
    int f;
    double t;
    gpm_model_seq_frame(&m->seq[s], m->layout.frame_time, row, &f, &t);
    snprintf(buf, n, "frame %d (%.2f s)", f, t);
    return buf;
}

/* One side of an index row: file, 1-based sequence, 1-based source frame, seconds. */
static int put_side(gpm_str_t *idx, const gpm_model_t *m, int s, int row)
{
    const gpm_model_seq_t *S = &m->seq[s];
    int sf, rc;
    double t;
    char sec[32];
    gpm_model_seq_frame(S, m->layout.frame_time, row, &sf, &t);
    snprintf(sec, sizeof sec, "%.3f", t);
    if ((rc = gpm_str_printf(idx, "%s\t%d\t%d\t%s\t", S->source ? S->source : "-", s + 1, sf, sec)) < 0) return rc;
    return 0;
}

/* The earlier index at index_path, if it is one of ours (its first line starts "clip\t"): *buf
 * holds its text, or NULL when there is none. Only a missing file is "none"; anything else that
 * stops it being read is an error, so a rerun never silently keeps stale clips. */
static int old_index(const char *index_path, char **buf)
{
    struct stat sb;
    size_t len;
    *buf = NULL;
    if (stat(index_path, &sb) != 0) return 0;
    int rc = gpm_file_slurp(index_path, buf, &len);
    if (rc < 0) return rc;
    if (len < 5 || strncmp(*buf, "clip\t", 5) != 0) {
        free(*buf);
        *buf = NULL;
    }
    return 0;
}

/* Remove from outdir the clips the earlier index (old, its text) lists and names[0..n) does not:
 * files this export wrote before and no longer stands behind (a batch import would take them).
 * Nothing else is touched: only plain file names ending in .bvh, from the index's first column. */
static int remove_stale(const char *outdir, const char *old, char (*names)[256], int n)
{
    const char *p = strchr(old, '\n');
    size_t dl = strlen(outdir);
    while (p && *++p) {
        const char *tab = strchr(p, '\t'), *eol = strchr(p, '\n');
        if (!eol) eol = p + strlen(p);
        size_t l = tab && tab < eol ? (size_t)(tab - p) : (size_t)(eol - p);
        int keep = l == 0 || l >= 256 || l < 5 || memchr(p, '/', l) || memcmp(p + l - 4, ".bvh", 4) != 0;
        for (int k = 0; k < n && !keep; k++) keep = strlen(names[k]) == l && memcmp(names[k], p, l) == 0;
        if (!keep) {
            char path[4096 + 256];
            snprintf(path, sizeof path, "%s%s%.*s", outdir, outdir[dl - 1] == '/' ? "" : "/", (int)l, p);
            if (unlink(path) == 0) gpm_log(GPM_LOG_INFO, "export: removed %s, which the earlier index listed", path);
            else if (errno != ENOENT)
                return gpm_error(GPM_EIO, "export: cannot remove the stale clip %s: %s", path, strerror(errno));
        }
        p = *eol ? eol : NULL;
    }
    return 0;
}

#define PUT(expr) do { if ((rc = (expr)) < 0) goto done; } while (0)

int gpm_stage_export(const gpm_model_t *m, const gpm_pipeline_opts_t *o, const char *outdir,
                     const char *index_path)
{
    if (!m || !o || !outdir || !*outdir || !index_path || !*index_path)
        return gpm_error(GPM_EUSAGE, "export: model, options, output folder and index path are needed");
    if (m->stage != GPM_STAGE_REFIT)
        return gpm_error(GPM_EUSAGE, "export: the model is at stage %s, expected refit",
                         gpm_model_stage_name(m->stage) ? gpm_model_stage_name(m->stage) : "?");
    if (!m->skel || m->layout.nfull == 0)
        return gpm_error(GPM_EUSAGE, "export: the model has no skeleton and layout, so no BVH can be written");
    gpm_bvh_write_opts_t wo;
    double scale;
    gpm_bvh_write_opts_init(&wo);
    wo.out_unit_m = o->out_unit_m;
    /* an output unit the skeleton cannot be converted to is refused before anything is written */
    int rc = gpm_bvh_write_scale(m->skel, &wo, &scale);
    if (rc < 0) return gpm_error_wrap(rc, "export");
    if ((rc = make_dirs(outdir)) < 0) return rc;
    gpm_str_t idx = GPM_STR_INIT;
    char *path = NULL, *old = NULL;
    char (*names)[256] = gpm_calloc((size_t)m->npaths + 1, sizeof *names);
    size_t dl = strlen(outdir), cap = dl + 2 + sizeof *names;
    gpm_clip_t *clip = NULL;
    unsigned char *warned = NULL;
    gpm_prior_t *fom = NULL; /* --decode fo */
    char range[48];
    if (!names || !(path = gpm_malloc(cap, 1))) {
        rc = GPM_ENOMEM;
        goto done;
    }
    PUT(old_index(index_path, &old));
    PUT(gpm_str_puts(&idx, "clip\tfrom\tto\trank\tsource_file\tsource_seq\tsource_frame\tsource_s\t"
                           "target_file\ttarget_seq\ttarget_frame\ttarget_s\tcost\tlead_in\tpath_frames\tlead_out\t"
                           "leave_s\tleave_s_to_end\tenter_s\tenter_s_to_end\n"));
    if (m->npaths == 0) gpm_log(GPM_LOG_WARN, "export: the model keeps no paths: the index lists no clips");
    for (int s = 0; s < m->nseq; s++) {
        int f;
        if (gpm_model_seq_frame(&m->seq[s], m->layout.frame_time, 0, &f, NULL) == 1) {
            gpm_log(GPM_LOG_WARN, "export: the model does not record its clips' own frame rates (written before "
                                  "gpmgm did), so the source frames index.tsv gives for resampled clips are estimates "
                                  "(a frame or two off); a model fitted again records them");
            break;
        }
    }
    double ft = m->layout.frame_time > 0 ? m->layout.frame_time : 1.0 / 30;
    int lead_in, lead_out;
    gpm_feet_t feet;
    gpm_contact_opts_t co;
    double floor[GPM_CONTACT_MAX_POINTS];
    leads(m, o, &lead_in, &lead_out);
    gpm_contact_opts_init(&co);
    feet.nfeet = 0;
    if (o->foot_fix && m->npaths > 0) {
        PUT(gpm_export_feet(m, o->feet, &co, &feet, floor));
        if (feet.nfeet == 0)
            gpm_log(GPM_LOG_WARN, "export: no foot joints found by name (foot, ankle), so no foot cleanup; "
                                  "--feet names them");
    }
    if (o->decode_fo && m->npaths > 0) PUT(gpm_prior_init(m, GPM_PRIOR_REFIT, &fom));
    if (!(warned = gpm_calloc((size_t)m->nseq + 1, 2))) {
        rc = GPM_ENOMEM;
        goto done;
    }
    for (int p = 0; p < m->npaths; p++) {
        const gpm_model_path_t *P = &m->paths[p];
        PUT(gpm_export_clip_name(m, p, names[p], sizeof *names));
        for (int k = 0; k < p; k++)
            if (strcmp(names[k], names[p]) == 0) {
                rc = gpm_error(GPM_EDATA, "export: paths %d and %d would both be written as %s", k, p, names[p]);
                goto done;
            }
        if (!tsv_safe(m->seq[P->from].action) || !tsv_safe(m->seq[P->to].action) ||
            (m->seq[P->from].source && !tsv_safe(m->seq[P->from].source)) ||
            (m->seq[P->to].source && !tsv_safe(m->seq[P->to].source))) {
            rc = gpm_error(GPM_EDATA, "export: path %d: an action label or file name holds a tab or line break", p + 1);
            goto done;
        }
        gpm_export_info_t in;
        gpm_footplant_stats_t fs;
        PUT(written_clip(m, p, lead_in, lead_out, fom, &feet, floor, &clip, &in, &fs));
        const gpm_model_seq_t *SA = &m->seq[in.source_seq], *SB = &m->seq[in.target_seq];
        if (in.lead_in < lead_in && !warned[2 * in.source_seq]) {
            char at[64];
            warned[2 * in.source_seq] = 1;
            gpm_log(GPM_LOG_WARN, "export: %s (%s%s): a transition leaves it at %s, %.2f s after the first frame used, so "
                                  "%s shows %.2f s of %s before the transition instead of the %.2f s asked",
                    SA->source ? SA->source : "source clip", SA->action, seq_range(m, in.source_seq, range, sizeof range),
                    seq_at(m, in.source_seq, in.source_frame, at, sizeof at), in.source_frame * ft, names[p],
                    in.lead_in * ft, SA->action, lead_in * ft);
        }
        if (in.lead_out < lead_out && !warned[2 * in.target_seq + 1]) {
            char at[64];
            warned[2 * in.target_seq + 1] = 1;
            gpm_log(GPM_LOG_WARN, "export: %s (%s%s): a transition enters it at %s, %.2f s before the last frame used, so "
                                  "%s shows %.2f s of %s after the transition instead of the %.2f s asked",
                    SB->source ? SB->source : "target clip", SB->action, seq_range(m, in.target_seq, range, sizeof range),
                    seq_at(m, in.target_seq, in.target_frame, at, sizeof at), (SB->nframes - 1 - in.target_frame) * ft,
                    names[p], in.lead_out * ft, SB->action, lead_out * ft);
        }
        if (feet.nfeet > 0) {
            double u = gpm_contact_unit(clip->skel) * 1000;
            gpm_log(GPM_LOG_INFO, "export: %s: feet held in %d of %d frames, %d floor slide%s raised, ankles moved up to "
                                  "%.1f mm, root lowered up to %.1f mm, an ankle left up to %.1f mm from its target",
                    names[p], fs.frames_locked, clip->nframes, fs.slides_raised, fs.slides_raised == 1 ? "" : "s",
                    fs.max_shift * u, fs.max_root_drop * u, fs.max_residual * u);
        }
        snprintf(path, cap, "%s%s%s", outdir, outdir[dl - 1] == '/' ? "" : "/", names[p]);
        PUT(gpm_bvh_save(path, clip, &wo));
        gpm_clip_destroy(clip);
        clip = NULL;
        const gpm_model_seq_t *A = &m->seq[in.source_seq], *B = &m->seq[in.target_seq];
        PUT(gpm_str_printf(&idx, "%s\t%s\t%s\t%d\t", names[p], A->action, B->action, P->rank + 1));
        PUT(put_side(&idx, m, in.source_seq, in.source_frame));
        PUT(put_side(&idx, m, in.target_seq, in.target_frame));
        PUT(gpm_str_putd(&idx, P->cost));
        PUT(gpm_str_printf(&idx, "\t%d\t%d\t%d\t%.3f\t%.3f\t%.3f\t%.3f\n", in.lead_in, in.path_frames, in.lead_out,
                           in.source_frame * ft, (SA->nframes - 1 - in.source_frame) * ft, in.target_frame * ft,
                           (SB->nframes - 1 - in.target_frame) * ft));
        gpm_log(GPM_LOG_INFO, "export: %s: %d + %d + %d frames", path, in.lead_in, in.path_frames, in.lead_out);
    }
    PUT(gpm_file_save(index_path, idx.s, idx.l));
    if (old) PUT(remove_stale(outdir, old, names, m->npaths));
    gpm_log(GPM_LOG_INFO, "export: %d clips into %s, index %s", m->npaths, outdir, index_path);
    rc = 0;
done:
    gpm_clip_destroy(clip);
    gpm_str_free(&idx);
    free(path);
    free(old);
    free(names);
    free(warned);
    gpm_prior_destroy(fom);
    return rc;
}
