/* prior.c: the three GP maps of a model behind the public API (gpmgm.h): batched predictions
 * into a caller's workspace, frame <-> pose row conversion, and the kept transitions. */
#include "prior.h"
#include "model_lookup.h"
#include "particle.h"
#include "pipeline.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

/* A kept transition, copied out of the model so the prior does not keep the model. */
typedef struct {
    gpm_transition_t info; /* strings point into the prior's sequence labels */
    double *X;             /* nframes x q, row-major */
    double *Y;             /* nframes x D, row-major, raw */
} trans_t;

struct gpm_prior {
    int q, D;
    int nmax;          /* training points of the largest of the three GPs (workspace size) */
    double *mean;      /* D pose means */
    double *W;         /* D observation scales: per-dim variance is var / w_d^2 */
    gpm_gp_t *fo, *fd, *inv;
    gpm_skeleton_t *skel; /* for pose names and frames; may be NULL */
    gpm_layout_t layout;
    int nlabels;
    char **labels;     /* nlabels action labels, one per sequence, owned */
    int ntrans;
    trans_t *trans;
};

struct gpm_prior_ws {
    const gpm_prior_t *p; /* the prior it was sized for */
    int nmax, dims;       /* its sizes then: a prior at a recycled address must still fit */
    int chunk;            /* points per block */
    double *K;            /* nmax x chunk: kernel block, then its triangular solve */
    double *in;           /* chunk x max(q, D), column-major: the block's (centred) inputs */
    double *v;            /* chunk raw variances of f_O, before the per-dim scales */
};

#define DEFAULT_BATCH 256

void gpm_model_pose_mean(const gpm_mat_t *Y, double *mean)
{
    for (int d = 0; d < Y->cols; d++) {
        double s = 0;
        for (int i = 0; i < Y->rows; i++) s += GPM_AT(Y, i, d);
        mean[d] = Y->rows ? s / Y->rows : 0.0;
    }
}

int gpm_model_dynamics_pairs(const gpm_model_t *m, int **in, int **out, int *npairs)
{
    int n = 0;
    for (int s = 0; s < m->nseq; s++) n += m->seq[s].nframes > 1 ? m->seq[s].nframes - 1 : 0;
    *in = gpm_malloc((size_t)n + 1, sizeof(int));
    *out = gpm_malloc((size_t)n + 1, sizeof(int));
    if (!*in || !*out) {
        free(*in);
        free(*out);
        *in = *out = NULL;
        return GPM_ENOMEM;
    }
    int k = 0;
    for (int s = 0; s < m->nseq; s++)
        for (int t = 0; t + 1 < m->seq[s].nframes; t++) {
            (*in)[k] = m->seq[s].start + t;
            (*out)[k] = m->seq[s].start + t + 1;
            k++;
        }
    *npairs = n;
    return 0;
}

int gpm_model_refit_dynamics_pairs(const gpm_model_t *m, int **in, int **out, int *npairs, int *nseq_pairs)
{
    int n, rc = gpm_model_dynamics_pairs(m, in, out, &n);
    if (rc < 0) return rc;
    if (nseq_pairs) *nseq_pairs = n;
    /* the kept paths' directed edges join the sequence-internal pairs, each path's span that
     * leaves its source (refit.c) with a dense model; a sparse model's N is too large for the
     * spacing's N^2 search and chains its paths whole */
    double eps = 0;
    if (m->npaths > 0 && !m->approx && (rc = gpm_median_nn_distance(&m->X, &eps)) < 0) goto fail;
    int extra = 0;
    for (int k = 0; k < m->npaths; k++) extra += m->paths[k].nnodes > 1 ? m->paths[k].nnodes - 1 : 0;
    int *a = realloc(*in, ((size_t)n + (size_t)extra + 1) * sizeof(int));
    if (a) *in = a;
    int *b = a ? realloc(*out, ((size_t)n + (size_t)extra + 1) * sizeof(int)) : NULL;
    if (b) *out = b;
    if (!a || !b) { rc = GPM_ENOMEM; goto fail; }
    for (int k = 0; k < m->npaths; k++) {
        int h, t, ra, rb;
        if ((rc = gpm_refit_path_span(m, k, eps, &h, &t, &ra, &rb)) < 0) goto fail;
        for (int i = h; i < t; i++) {
            a[n] = i == h ? ra : m->paths[k].nodes[i];
            b[n] = i + 1 == t ? rb : m->paths[k].nodes[i + 1];
            if (a[n] < 0 || a[n] >= m->refit.X.rows || b[n] < 0 || b[n] >= m->refit.X.rows) {
                rc = gpm_error(GPM_EDATA, "path %d node outside the refit set", k + 1);
                goto fail;
            }
            n++;
        }
    }
    *npairs = n;
    return 0;
fail:
    free(*in);
    free(*out);
    *in = *out = NULL;
    return rc;
}

/* Rows idx of X into a new matrix. */
static int gather(const gpm_mat_t *X, const int *idx, int n, gpm_mat_t *out)
{
    int rc = gpm_mat_init(out, n, X->cols);
    if (rc < 0) return rc;
    for (int j = 0; j < X->cols; j++)
        for (int i = 0; i < n; i++) GPM_AT(out, i, j) = GPM_AT(X, idx[i], j);
    return 0;
}

void gpm_prior_destroy(gpm_prior_t *p)
{
    if (!p) return;
    free(p->mean);
    free(p->W);
    gpm_gp_destroy(p->fo);
    gpm_gp_destroy(p->fd);
    gpm_gp_destroy(p->inv);
    gpm_skeleton_destroy(p->skel);
    gpm_layout_destroy(&p->layout);
    for (int i = 0; i < p->nlabels; i++) free(p->labels[i]);
    free(p->labels);
    for (int k = 0; k < p->ntrans; k++) {
        free(p->trans[k].X);
        free(p->trans[k].Y);
    }
    free(p->trans);
    free(p);
}

/* Latent point and pose row of path node id `node`: a row of the refit set for a refit model,
 * else of the augmented set (model_lookup.h). */
static int node_rows(const gpm_model_t *m, int refit, int node, const gpm_mat_t **Xm, const gpm_mat_t **Ym,
                     int *row)
{
    const gpm_mat_t *X = refit ? &m->refit.X : &m->X, *Y = refit ? &m->refit.Y : &m->Y;
    if (node < 0) return gpm_error(GPM_EDATA, "path node %d is negative", node);
    if (node < X->rows) {
        *Xm = X;
        *Ym = Y;
        *row = node;
        return 0;
    }
    int c, k;
    if (refit) return gpm_error(GPM_EDATA, "path node %d is outside the refit set of %d rows", node, X->rows);
    int rc = gpm_model_node_candidate(m, node, &c, &k);
    if (rc < 0) return rc;
    *Xm = &m->candidates[c].latent;
    *Ym = &m->candidates[c].poses;
    *row = k;
    return 0;
}

/* Copy the kept paths (and the sequence labels they name) into p. */
static int copy_transitions(gpm_prior_t *p, const gpm_model_t *m, int refit)
{
    if (m->stage < GPM_STAGE_GRAPH || m->npaths == 0) return 0;
    if (!(p->labels = gpm_calloc((size_t)m->nseq, sizeof *p->labels))) return GPM_ENOMEM;
    p->nlabels = m->nseq;
    for (int s = 0; s < m->nseq; s++)
        if (!(p->labels[s] = gpm_strdup(m->seq[s].action ? m->seq[s].action : ""))) return GPM_ENOMEM;
    if (!(p->trans = gpm_calloc((size_t)m->npaths, sizeof *p->trans))) return GPM_ENOMEM;
    for (int k = 0; k < m->npaths; k++, p->ntrans++) {
        const gpm_model_path_t *P = &m->paths[k];
        trans_t *t = &p->trans[k];
        if (P->from < 0 || P->from >= m->nseq || P->to < 0 || P->to >= m->nseq)
            return gpm_error(GPM_EDATA, "path %d joins sequences %d and %d of %d", k + 1, P->from + 1, P->to + 1, m->nseq);
        t->info = (gpm_transition_t){p->labels[P->from], p->labels[P->to], P->from, P->to, P->rank, P->cost, P->nnodes};
        t->X = gpm_malloc((size_t)P->nnodes * (size_t)p->q + 1, sizeof(double));
        t->Y = gpm_malloc((size_t)P->nnodes * (size_t)p->D + 1, sizeof(double));
        if (!t->X || !t->Y) return GPM_ENOMEM;
        for (int i = 0; i < P->nnodes; i++) {
            const gpm_mat_t *Xm = NULL, *Ym = NULL;
            int r = 0, rc = node_rows(m, refit, P->nodes[i], &Xm, &Ym, &r);
            if (rc < 0) return gpm_error_wrap(rc, "path %d", k + 1);
            if (Ym->cols != p->D || r >= Ym->rows || (!P->points.rows && r >= Xm->rows))
                return gpm_error(GPM_EDATA, "path %d: node %d has no pose row", k + 1, P->nodes[i]);
            for (int c = 0; c < p->q; c++)
                t->X[(size_t)i * (size_t)p->q + (size_t)c] = P->points.rows ? GPM_AT(&P->points, i, c) : GPM_AT(Xm, r, c);
            for (int d = 0; d < p->D; d++) t->Y[(size_t)i * (size_t)p->D + (size_t)d] = GPM_AT(Ym, r, d);
        }
    }
    return 0;
}

int gpm_prior_init(const gpm_model_t *m, gpm_prior_source_t src, gpm_prior_t **out)
{
    gpm_mat_t Yc = GPM_MAT_INIT, Xin = GPM_MAT_INIT, Xout = GPM_MAT_INIT;
    int *pin = NULL, *pout = NULL, npairs = 0, rc;
    const char *step = "memory";
    *out = NULL;
    int refit = src == GPM_PRIOR_REFIT || (src == GPM_PRIOR_AUTO && m->stage >= GPM_STAGE_REFIT);
    if (refit && m->stage < GPM_STAGE_REFIT)
        return gpm_error(GPM_EUSAGE, "the model has no refit section (run gpmgm refit)");
    const gpm_mat_t *Y = refit ? &m->refit.Y : &m->Y;
    const gpm_mat_t *X = refit ? &m->refit.X : &m->X;
    const double *W = refit ? m->refit.W : m->W;
    const double *theta = refit ? m->refit.theta : m->theta;
    const double *thetad = refit ? m->refit.thetad : m->thetad;
    if (m->Y.rows == 0 || Y->rows != X->rows)
        return gpm_error(GPM_EUSAGE, "the model holds no training poses (Y), so its maps cannot be rebuilt");

    gpm_prior_t *p = gpm_calloc(1, sizeof *p);
    if (!p) return GPM_ENOMEM;
    p->q = X->cols;
    p->D = Y->cols;
    p->mean = gpm_malloc((size_t)p->D, sizeof(double));
    p->W = gpm_malloc((size_t)p->D, sizeof(double));
    if (!p->mean || !p->W) goto fail;
    /* Poses are centred by the fit's own mean, also for the refit set, so both agree. */
    gpm_model_pose_mean(&m->Y, p->mean);
    memcpy(p->W, W, (size_t)p->D * sizeof(double));
    if ((rc = gpm_mat_dup(&Yc, Y)) < 0) goto fail_rc;
    for (int d = 0; d < p->D; d++)
        for (int i = 0; i < Yc.rows; i++) GPM_AT(&Yc, i, d) -= p->mean[d];

    step = "observation map f_O";
    gpm_kernel_t ko = {GPM_KERNEL_RBF, {theta[0], theta[1], theta[2], 0}};
    if ((rc = m->approx ? gpm_gp_init_sparse(&p->fo, &ko, m->approx, X, &Yc, &m->U) : gpm_gp_init(&p->fo, &ko, X, &Yc)) < 0)
        goto fail_rc;

    step = "dynamics map f_D";
    if ((rc = refit ? gpm_model_refit_dynamics_pairs(m, &pin, &pout, &npairs, NULL) : gpm_model_dynamics_pairs(m, &pin, &pout, &npairs)) < 0)
        goto fail_rc;
    if (npairs < 1) {
        rc = gpm_error(GPM_EDATA, "no dynamics pairs (every sequence has a single frame)");
        goto fail_rc;
    }
    if ((rc = gather(X, pin, npairs, &Xin)) < 0 || (rc = gather(X, pout, npairs, &Xout)) < 0) goto fail_rc;
    gpm_kernel_t kd = {GPM_KERNEL_LIN_RBF, {thetad[0], thetad[1], thetad[2], thetad[3]}};
    if ((rc = m->approx ? gpm_gp_init_sparse(&p->fd, &kd, m->approx, &Xin, &Xout, &m->Ud)
                        : gpm_gp_init(&p->fd, &kd, &Xin, &Xout)) < 0)
        goto fail_rc;

    step = "inverse map f_O^-1";
    if (m->approx && Yc.rows > GPM_PRIOR_INVERSE_MAX_ROWS) {
        /* An exact inverse map over every frame is N x N: a sparse model's takes evenly spaced rows. */
        int n = GPM_PRIOR_INVERSE_MAX_ROWS;
        int *rows = gpm_malloc((size_t)n, sizeof *rows);
        if (!rows) goto fail;
        for (int j = 0; j < n; j++) rows[j] = (int)(((double)j + 0.5) * Yc.rows / n);
        gpm_mat_t Ys = GPM_MAT_INIT, Xs = GPM_MAT_INIT;
        rc = gather(&Yc, rows, n, &Ys);
        if (rc == 0) rc = gather(X, rows, n, &Xs);
        if (rc == 0) rc = gpm_gp_init_inverse(&p->inv, &Ys, &Xs, 0);
        free(rows);
        gpm_mat_destroy(&Ys);
        gpm_mat_destroy(&Xs);
        if (rc < 0) goto fail_rc;
    } else if ((rc = gpm_gp_init_inverse(&p->inv, &Yc, X, 0)) < 0) {
        goto fail_rc;
    }

    if (m->skel) {
        if (!(p->skel = gpm_skeleton_dup(m->skel))) goto fail;
        if (gpm_layout_dup(&p->layout, &m->layout) < 0) goto fail;
    }
    step = "transitions";
    if ((rc = copy_transitions(p, m, refit)) < 0) goto fail_rc;
    for (int g = 0; g < 3; g++) {
        int n;
        gpm_gp_dims(g == 0 ? p->fo : g == 1 ? p->fd : p->inv, &n, NULL, NULL);
        if (n > p->nmax) p->nmax = n;
    }
    gpm_mat_destroy(&Yc);
    gpm_mat_destroy(&Xin);
    gpm_mat_destroy(&Xout);
    free(pin);
    free(pout);
    *out = p;
    return 0;

fail:
    rc = GPM_ENOMEM;
fail_rc:
    gpm_error_wrap(rc, "%s", step);
    gpm_mat_destroy(&Yc);
    gpm_mat_destroy(&Xin);
    gpm_mat_destroy(&Xout);
    free(pin);
    free(pout);
    gpm_prior_destroy(p);
    return rc;
}

int gpm_prior_load(const char *path, gpm_prior_t **out)
{
    gpm_model_t *m = NULL;
    int rc = gpm_model_load(path, &m);
    *out = NULL;
    if (rc < 0) return rc;
    rc = gpm_prior_init(m, GPM_PRIOR_AUTO, out);
    if (rc < 0) gpm_error_wrap(rc, "%s", path);
    gpm_model_destroy(&m);
    return rc;
}

int gpm_prior_latent_dims(const gpm_prior_t *p) { return p->q; }
int gpm_prior_pose_dims(const gpm_prior_t *p) { return p->D; }
const gpm_gp_t *gpm_prior_gp_observe(const gpm_prior_t *p) { return p->fo; }
const gpm_gp_t *gpm_prior_gp_step(const gpm_prior_t *p) { return p->fd; }
const gpm_gp_t *gpm_prior_gp_invert(const gpm_prior_t *p) { return p->inv; }
const double *gpm_prior_pose_mean(const gpm_prior_t *p) { return p->mean; }

int gpm_prior_pose_name(const gpm_prior_t *p, int d, char *buf, size_t size)
{
    if (d < 0 || d >= p->D) return gpm_error(GPM_EUSAGE, "pose dim %d out of range [0, %d)", d, p->D);
    if (p->skel && p->layout.ndims == p->D)
        return gpm_layout_dim_name(&p->layout, p->skel, p->layout.keep[d], buf, size);
    if (snprintf(buf, size, "y%d", d) >= (int)size) return gpm_error(GPM_EUSAGE, "buffer too small");
    return 0;
}

int gpm_prior_ws_init(const gpm_prior_t *p, int max_batch, gpm_prior_ws_t **out)
{
    *out = NULL;
    if (max_batch < 0) return gpm_error(GPM_EUSAGE, "workspace: batch size must be >= 0, found %d", max_batch);
    gpm_prior_ws_t *ws = gpm_calloc(1, sizeof *ws);
    if (!ws) return GPM_ENOMEM;
    ws->p = p;
    ws->chunk = max_batch ? max_batch : DEFAULT_BATCH;
    ws->nmax = p->nmax;
    ws->dims = p->q > p->D ? p->q : p->D;
    size_t c = (size_t)ws->chunk, dims = (size_t)ws->dims;
    ws->K = gpm_malloc((size_t)p->nmax, c * sizeof(double));
    ws->in = gpm_malloc(dims, c * sizeof(double));
    ws->v = gpm_malloc(c, sizeof(double));
    if (!ws->K || !ws->in || !ws->v) {
        gpm_prior_ws_destroy(ws);
        return GPM_ENOMEM;
    }
    *out = ws;
    return 0;
}

void gpm_prior_ws_destroy(gpm_prior_ws_t *ws)
{
    if (!ws) return;
    free(ws->K);
    free(ws->in);
    free(ws->v);
    free(ws);
}

enum { MAP_OBSERVE, MAP_STEP, MAP_INVERT };

/* The batch calls: each block of ws->chunk rows is transposed (and for f_O^-1 centred) into
 * ws->in, then predicted by gpm_gp_predict_block (kernel columns and a dgemm per cache-sized
 * sub-block; the variance's triangular solve over the whole block). */
static int predict_batch(const gpm_prior_t *p, gpm_prior_ws_t *ws, int map, int n, const double *in, double *out,
                         double *var)
{
    static const char *names[] = {"f_O", "f_D", "f_O^-1"};
    const gpm_gp_t *gp = map == MAP_OBSERVE ? p->fo : map == MAP_STEP ? p->fd : p->inv;
    int din = map == MAP_INVERT ? p->D : p->q, dout = map == MAP_OBSERVE ? p->D : p->q;
    if (!ws || ws->p != p || ws->nmax < p->nmax || ws->dims < (p->q > p->D ? p->q : p->D)) return gpm_error(GPM_EUSAGE, "%s: the workspace was not made for this prior", names[map]);
    if (n < 0 || (n > 0 && (!in || !out)))
        return gpm_error(GPM_EUSAGE, "%s: %d points with %s", names[map], n, n < 0 ? "a negative count" : "a NULL array");
    for (int r0 = 0; r0 < n; r0 += ws->chunk) {
        int nr = n - r0 < ws->chunk ? n - r0 : ws->chunk;
        for (int j = 0; j < nr; j++) {
            const double *x = in + (size_t)(r0 + j) * (size_t)din;
            for (int c = 0; c < din; c++) {
                if (!isfinite(x[c]))
                    return gpm_error(GPM_EUSAGE, "%s: point %d value %d is %g", names[map], r0 + j + 1, c + 1, x[c]);
                ws->in[(size_t)c * (size_t)nr + (size_t)j] = map == MAP_INVERT ? x[c] - p->mean[c] : x[c];
            }
        }
        double *o = out + (size_t)r0 * (size_t)dout;
        double *v = !var ? NULL : map == MAP_OBSERVE ? ws->v : var + r0;
        gpm_gp_predict_block(gp, ws->in, nr, nr, o, dout, 1, v, ws->K);
        if (map != MAP_OBSERVE) continue;
        for (int j = 0; j < nr; j++)
            for (int d = 0; d < p->D; d++) {
                o[(size_t)j * (size_t)p->D + (size_t)d] += p->mean[d];
                if (var) var[(size_t)(r0 + j) * (size_t)p->D + (size_t)d] = ws->v[j] / (p->W[d] * p->W[d]);
            }
    }
    return 0;
}

int gpm_prior_observe_batch(const gpm_prior_t *p, gpm_prior_ws_t *ws, int n, const double *X, double *Y, double *var)
{
    return predict_batch(p, ws, MAP_OBSERVE, n, X, Y, var);
}

int gpm_prior_step_batch(const gpm_prior_t *p, gpm_prior_ws_t *ws, int n, const double *X, double *X1, double *var)
{
    return predict_batch(p, ws, MAP_STEP, n, X, X1, var);
}

int gpm_prior_invert_batch(const gpm_prior_t *p, gpm_prior_ws_t *ws, int n, const double *Y, double *X, double *var)
{
    return predict_batch(p, ws, MAP_INVERT, n, Y, X, var);
}

int gpm_prior_observe(const gpm_prior_t *p, gpm_prior_ws_t *ws, const double *x, double *y, double *var)
{
    return predict_batch(p, ws, MAP_OBSERVE, 1, x, y, var);
}

int gpm_prior_step(const gpm_prior_t *p, gpm_prior_ws_t *ws, const double *x, double *x1, double *var)
{
    return predict_batch(p, ws, MAP_STEP, 1, x, x1, var);
}

int gpm_prior_invert(const gpm_prior_t *p, gpm_prior_ws_t *ws, const double *y, double *x, double *var)
{
    return predict_batch(p, ws, MAP_INVERT, 1, y, x, var);
}

int gpm_prior_frame_channels(const gpm_prior_t *p) { return p->skel && p->layout.ndims == p->D ? p->skel->nchan : 0; }
double gpm_prior_frame_time(const gpm_prior_t *p) { return gpm_prior_frame_channels(p) ? p->layout.frame_time : 0.0; }

int gpm_prior_frame_to_pose(const gpm_prior_t *p, const double *frame, const double *next, double *y)
{
    int nc = gpm_prior_frame_channels(p);
    if (!nc) return gpm_error(GPM_EUSAGE, "frame to pose: the model has no skeleton (a matrix fit)");
    if (!frame || !y) return gpm_error(GPM_EUSAGE, "frame to pose: NULL array");
    double *data = gpm_malloc(2 * (size_t)nc, sizeof(double));
    if (!data) return GPM_ENOMEM;
    memcpy(data, frame, (size_t)nc * sizeof(double));
    if (next) memcpy(data + nc, next, (size_t)nc * sizeof(double));
    /* a borrowed skeleton: the encoder only reads the clip */
    gpm_clip_t clip = {p->skel, next ? 2 : 1, p->layout.frame_time, data, NULL};
    gpm_mat_t rows = GPM_MAT_INIT;
    int rc = gpm_feature_encode(&p->layout, &clip, &rows, NULL);
    if (rc == 0)
        for (int d = 0; d < p->D; d++) y[d] = GPM_AT(&rows, 0, d);
    gpm_mat_destroy(&rows);
    free(data);
    return rc;
}

int gpm_prior_pose_to_frame(const gpm_prior_t *p, const double *y, const double *place, double *frame)
{
    int nc = gpm_prior_frame_channels(p);
    if (!nc) return gpm_error(GPM_EUSAGE, "pose to frame: the model has no skeleton (a matrix fit)");
    if (!y || !frame) return gpm_error(GPM_EUSAGE, "pose to frame: NULL array");
    gpm_seq_start_t start = {{0, 0, 0}, 0};
    if (place) start = (gpm_seq_start_t){{place[0], place[1], place[2]}, place[3]};
    gpm_mat_t row = {1, p->D, 1, (double *)y}; /* read only: decode takes a const matrix */
    gpm_clip_t *clip = NULL;
    int rc = gpm_feature_decode(&p->layout, p->skel, &row, 0, 1, &start, &clip);
    if (rc == 0) memcpy(frame, clip->data, (size_t)nc * sizeof(double));
    gpm_clip_destroy(clip);
    return rc;
}

int gpm_prior_transition_count(const gpm_prior_t *p) { return p->ntrans; }

static const trans_t *transition(const gpm_prior_t *p, int k, const void *out)
{
    if (k < 0 || k >= p->ntrans) {
        gpm_error(GPM_EUSAGE, "transition %d out of range [0, %d)", k, p->ntrans);
        return NULL;
    }
    if (!out) {
        gpm_error(GPM_EUSAGE, "transition %d: NULL array", k);
        return NULL;
    }
    return &p->trans[k];
}

int gpm_prior_transition_info(const gpm_prior_t *p, int k, gpm_transition_t *t)
{
    const trans_t *r = transition(p, k, t);
    if (!r) return GPM_EUSAGE;
    *t = r->info;
    return 0;
}

int gpm_prior_transition_latent(const gpm_prior_t *p, int k, double *X)
{
    const trans_t *r = transition(p, k, X);
    if (!r) return GPM_EUSAGE;
    memcpy(X, r->X, (size_t)r->info.nframes * (size_t)p->q * sizeof(double));
    return 0;
}

int gpm_prior_transition_poses(const gpm_prior_t *p, int k, double *Y)
{
    const trans_t *r = transition(p, k, Y);
    if (!r) return GPM_EUSAGE;
    memcpy(Y, r->Y, (size_t)r->info.nframes * (size_t)p->D * sizeof(double));
    return 0;
}
