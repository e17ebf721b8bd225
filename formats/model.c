/* realpath (diff compares clip paths as resolved) is XSI */
#define _XOPEN_SOURCE 700

#include "model.h"

#include <errno.h>
#include <limits.h>
#include <math.h>
#include <pthread.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <libxml/parser.h>
#include <libxml/tree.h>
#include <libxml/xmlerror.h>
#include <libxml/xmlschemas.h>
#include <libxml/xmlstring.h>

#include "fileio.h"
#include "rotation.h"
#include "textscan.h"

/* The schema of record, embedded by the Makefile from formats/gpmgm-model.xsd. */
extern const char gpm_xsd_gpmgm_model[];
extern const unsigned long gpm_xsd_gpmgm_model_len;

static const char *stage_names[GPM_STAGE_COUNT] = {
    "fit", "endpoints", "constrained", "interpolated", "projected", "graph", "pruned", "refit"};

/* Indexed by gpm_chan_t; BVH spellings so a reader recognises them. */

static const char *source_names[3] = {"bvh", "asf", "matrix"};

const char *gpm_model_stage_name(int stage)
{
    return stage >= 0 && stage < GPM_STAGE_COUNT ? stage_names[stage] : NULL;
}

/* ------------------------------------------------------------------------------------------ */
/* memory */

gpm_model_t *gpm_model_init(void)
{
    gpm_model_t *m = gpm_calloc(1, sizeof *m);
    if (!m) return NULL;
    m->version = GPM_MODEL_VERSION;
    m->stage = GPM_STAGE_FIT;
    m->lambda = 1.0;
    m->refit.lambda = 1.0;
    return m;
}

void gpm_model_destroy(gpm_model_t **mp)
{
    if (!mp || !*mp) return;
    gpm_model_t *m = *mp;
    free(m->fit.command);
    free(m->fit.tool_version);
    if (m->skel) gpm_skeleton_destroy(m->skel);
    free(m->layout.keep);
    free(m->layout.mean);
    for (int s = 0; s < m->nseq && m->seq; s++) {
        free(m->seq[s].action);
        free(m->seq[s].source);
    }
    free(m->seq);
    gpm_mat_destroy(&m->Y);
    gpm_mat_destroy(&m->X);
    free(m->W);
    gpm_mat_destroy(&m->U);
    gpm_mat_destroy(&m->Ud);
    free(m->endpoints);
    free(m->constraints);
    for (int c = 0; c < m->ncandidates && m->candidates; c++) {
        free(m->candidates[c].method);
        gpm_mat_destroy(&m->candidates[c].poses);
        gpm_mat_destroy(&m->candidates[c].latent);
    }
    free(m->candidates);
    for (int p = 0; p < m->npaths && m->paths; p++) {
        free(m->paths[p].nodes);
        gpm_mat_destroy(&m->paths[p].points);
    }
    free(m->paths);
    gpm_mat_destroy(&m->refit.Y);
    gpm_mat_destroy(&m->refit.X);
    free(m->refit.W);
    free(m);
    *mp = NULL;
}

/* ------------------------------------------------------------------------------------------ */
/* consistency */

#define CHECK(cond, ...) do { if (!(cond)) return gpm_error(GPM_EDATA, __VA_ARGS__); } while (0)

static int mat_ok(const gpm_mat_t *M)
{
    return M->rows >= 0 && M->cols >= 0 && (M->rows * (size_t)M->cols == 0 || M->data) &&
           M->ld >= M->rows;
}

/* Values beyond this are no pose, latent point or hyperparameter any stage makes (joint angles
 * are radians, lengths at most millimetres, latent points O(1)): a file holding one was damaged
 * or edited, and would overflow the kernels downstream rather than fail cleanly. */
#define SANE 1e10

/* The first entry of M that is not finite or beyond SANE in magnitude: 0, or an error naming it. */
static int mat_sane(const gpm_mat_t *M, const char *what)
{
    for (int c = 0; c < M->cols; c++)
        for (int r = 0; r < M->rows; r++) {
            double v = GPM_AT(M, r, c);
            CHECK(isfinite(v) && fabs(v) <= SANE, "model: %s row %d column %d is %g, beyond %g", what, r + 1, c + 1, v, SANE);
        }
    return 0;
}

/* Hyperparameters in their domain: every one positive (the dynamics' linear weight may be 0).
 * No upper bound: a fit of near-constant data legitimately drives a precision very high. */
static int hyper_ok(const double theta[3], const double thetad[4], double lambda, const double *W, int D, const char *where)
{
    static const char *const tn[3] = {"inverse width", "variance", "noise precision"};
    static const char *const dn[4] = {"linear weight", "inverse width", "RBF variance", "noise precision"};
    for (int k = 0; k < 3; k++)
        CHECK(isfinite(theta[k]) && theta[k] > 0, "model: %stheta %d (%s) is %g, expected a positive number",
              where, k + 1, tn[k], theta[k]);
    for (int k = 0; k < 4; k++)
        CHECK(isfinite(thetad[k]) && (k == 0 ? thetad[k] >= 0 : thetad[k] > 0),
              "model: %sthetad %d (%s) is %g, expected a %s number", where, k + 1, dn[k], thetad[k],
              k == 0 ? "non-negative" : "positive");
    CHECK(isfinite(lambda) && lambda > 0, "model: %slambda is %g, expected a positive number", where, lambda);
    for (int d = 0; W && d < D; d++)
        CHECK(isfinite(W[d]) && W[d] > 0, "model: %sW %d is %g, expected a positive number", where, d + 1, W[d]);
    return 0;
}

/* What a loaded model must also satisfy before any command uses it (gpm_model_check is about
 * structure and runs on save too): hyperparameters in their domain, poses of sane magnitude. */
static int model_values_ok(const gpm_model_t *m)
{
    int rc;
    char what[48];
    if (m->X.rows > 0 && (rc = hyper_ok(m->theta, m->thetad, m->lambda, m->W, m->D, "")) < 0) return rc;
    if ((rc = mat_sane(&m->Y, "Y")) < 0) return rc;
    for (int c = 0; c < m->ncandidates; c++) {
        snprintf(what, sizeof what, "candidate %d poses", c + 1);
        if ((rc = mat_sane(&m->candidates[c].poses, what)) < 0) return rc;
    }
    if (m->stage >= GPM_STAGE_REFIT) {
        const gpm_model_refit_t *R = &m->refit;
        if ((rc = mat_sane(&R->Y, "refit Y")) < 0) return rc;
        if (R->X.rows > 0 && (rc = hyper_ok(R->theta, R->thetad, R->lambda, R->W, R->Y.cols, "refit ")) < 0) return rc;
    }
    return 0;
}

int gpm_model_check(const gpm_model_t *m)
{
    CHECK(m, "model: NULL");
    CHECK(m->stage >= 0 && m->stage < GPM_STAGE_COUNT, "model: stage %d out of range", (int)m->stage);
    CHECK(mat_ok(&m->X) && mat_ok(&m->Y), "model: X or Y has a bad size or no data");
    int N = m->X.rows, q = m->X.cols;
    CHECK(m->D >= 0 && (m->D == 0 || m->W), "model: W missing for D = %d", m->D);

    if (m->Y.rows || m->Y.cols) {
        CHECK(m->Y.rows == N, "model: Y has %d rows, X has %d", m->Y.rows, N);
        CHECK(m->Y.cols == m->D, "model: Y has %d columns, W has %d values", m->Y.cols, m->D);
    }
    if (m->skel) {
        const gpm_skeleton_t *s = m->skel;
        CHECK(s->njoints > 0 && s->joints, "model: skeleton without joints");
        CHECK(s->up >= 0 && s->up <= 2, "model: skeleton up axis %d out of range", s->up);
        CHECK(s->source >= 0 && s->source <= 2, "model: skeleton source %d out of range", s->source);
        for (int j = 0; j < s->njoints; j++) {
            const gpm_joint_t *J = &s->joints[j];
            CHECK(J->name, "model: skeleton joint %d has no name", j);
            CHECK(J->parent >= -1 && J->parent < j, "model: joint %d (%s): parent %d must precede it", j, J->name, J->parent);
            CHECK(J->nchan >= 0 && J->nchan <= GPM_MAX_CHAN, "model: joint %d (%s): %d channels", j, J->name, J->nchan);
            CHECK(J->euler == GPM_EULER_BVH || J->euler == GPM_EULER_ASF, "model: joint %d (%s): euler %d", j, J->name, J->euler);
            for (int c = 0; c < J->nchan; c++)
                CHECK(J->chan[c] >= 0 && J->chan[c] < GPM_MAX_CHAN, "model: joint %d (%s): channel %d unknown", j, J->name, (int)J->chan[c]);
        }
    }
    const gpm_layout_t *L = &m->layout;
    if (L->nfull > 0) {
        CHECK(L->ndims >= 0 && L->ndims <= L->nfull, "model: layout keeps %d of %d dims", L->ndims, L->nfull);
        CHECK(L->mean && (L->ndims == 0 || L->keep), "model: layout without keep/mean arrays");
        for (int k = 0; k < L->ndims; k++)
            CHECK(L->keep[k] >= 0 && L->keep[k] < L->nfull && (k == 0 || L->keep[k] > L->keep[k - 1]),
                  "model: layout keep[%d] = %d not increasing in [0, %d)", k, L->keep[k], L->nfull);
        CHECK(L->ndims == m->D, "model: layout keeps %d dims, W has %d", L->ndims, m->D);
        CHECK(!m->skel || (L->traj_joint >= 0 && L->traj_joint < m->skel->njoints),
              "model: layout traj_joint %d is not a joint", L->traj_joint);
    } else {
        CHECK(L->nfull == 0 && L->ndims == 0, "model: layout keeps %d of %d dims", L->ndims, L->nfull);
    }
    CHECK(m->nseq >= 0 && (m->nseq == 0 || m->seq), "model: sequences missing");
    for (int s = 0; s < m->nseq; s++) {
        const gpm_model_seq_t *S = &m->seq[s];
        CHECK(S->action, "model: sequence %d has no action label", s);
        CHECK(S->start >= 0 && S->nframes >= 0 && S->start <= N - S->nframes,
              "model: sequence %d (%s): rows %d..%d outside X's %d rows", s, S->action, S->start,
              S->start + S->nframes - 1, N);
        CHECK(S->first >= 0 && S->last >= 0, "model: sequence %d (%s): negative frame range", s, S->action);
        CHECK(S->source_frame_time >= 0 && S->source_frame_time < 1e6, "model: sequence %d (%s): source frame time %g s",
              s, S->action, S->source_frame_time);
    }

    CHECK(m->approx == GPM_APPROX_DENSE || (GPM_APPROX_IS_SPARSE(m->approx) &&
                                            m->U.rows >= 1 && m->Ud.rows >= 1 && m->U.cols == m->X.cols &&
                                            m->Ud.cols == m->X.cols),
          "model: sparse approximation %d needs inducing inputs of X's %d columns", m->approx, m->X.cols);
    CHECK((m->stage >= GPM_STAGE_ENDPOINTS) || m->nendpoints == 0,
          "model: stage %s but %d endpoints filled (raise the stage)", stage_names[m->stage], m->nendpoints);
    CHECK((m->stage >= GPM_STAGE_CONSTRAINED) || m->nconstraints == 0,
          "model: stage %s but %d constraints filled (raise the stage)", stage_names[m->stage], m->nconstraints);
    CHECK((m->stage >= GPM_STAGE_INTERPOLATED) || m->ncandidates == 0,
          "model: stage %s but %d candidates filled (raise the stage)", stage_names[m->stage], m->ncandidates);
    CHECK((m->stage >= GPM_STAGE_GRAPH) || m->npaths == 0,
          "model: stage %s but %d paths filled (raise the stage)", stage_names[m->stage], m->npaths);
    CHECK((m->stage >= GPM_STAGE_REFIT) ||
              (m->refit.X.rows == 0 && m->refit.Y.rows == 0 && m->refit.X.cols == 0 && m->refit.Y.cols == 0),
          "model: stage %s but the refit section is filled (raise the stage)", stage_names[m->stage]);

    CHECK(m->nendpoints >= 0 && (m->nendpoints == 0 || m->endpoints), "model: endpoints missing");
    for (int e = 0; e < m->nendpoints; e++) {
        const gpm_model_endpoint_t *E = &m->endpoints[e];
        CHECK(E->a >= 0 && E->a < m->nseq && E->b >= 0 && E->b < m->nseq,
              "model: endpoint %d: sequence %d or %d out of range [0, %d)", e, E->a, E->b, m->nseq);
        CHECK(E->i >= 0 && E->i < m->seq[E->a].nframes && E->j >= 0 && E->j < m->seq[E->b].nframes,
              "model: endpoint %d: frame %d or %d outside its sequence", e, E->i, E->j);
    }
    CHECK(m->nconstraints >= 0 && (m->nconstraints == 0 || m->constraints), "model: constraints missing");
    for (int c = 0; c < m->nconstraints; c++) {
        const gpm_model_constraint_t *C = &m->constraints[c];
        CHECK(C->r0 >= 0 && C->r0 < N && C->r1 >= 0 && C->r1 < N,
              "model: constraint %d: row %d or %d outside X's %d rows", c, C->r0, C->r1, N);
    }
    CHECK(m->ncandidates >= 0 && (m->ncandidates == 0 || m->candidates), "model: candidates missing");
    for (int c = 0; c < m->ncandidates; c++) {
        const gpm_model_candidate_t *C = &m->candidates[c];
        CHECK(C->endpoint >= 0 && C->endpoint < m->nendpoints, "model: candidate %d: endpoint %d out of range [0, %d)", c, C->endpoint, m->nendpoints);
        CHECK(C->method, "model: candidate %d has no method", c);
        CHECK(C->length >= 0 && mat_ok(&C->poses) && mat_ok(&C->latent), "model: candidate %d: bad sizes", c);
        CHECK(C->poses.rows == C->length && C->poses.cols == m->D,
              "model: candidate %d: poses %dx%d, expected %dx%d", c, C->poses.rows, C->poses.cols, C->length, m->D);
        if (m->stage >= GPM_STAGE_PROJECTED)
            CHECK(C->latent.rows == C->length && C->latent.cols == q,
                  "model: candidate %d: latent %dx%d, expected %dx%d at stage %s", c, C->latent.rows,
                  C->latent.cols, C->length, q, stage_names[m->stage]);
        else
            CHECK(C->latent.rows == 0 && C->latent.cols == 0,
                  "model: candidate %d: latent filled before stage projected", c);
    }
    CHECK(m->npaths >= 0 && (m->npaths == 0 || m->paths), "model: paths missing");
    /* node ids index [X rows; every candidate's latent rows] until the refit renumbers them to
     * rows of refit.X */
    long nnodes = N;
    for (int c = 0; c < m->ncandidates; c++) nnodes += m->candidates[c].length;
    if (m->stage >= GPM_STAGE_REFIT) nnodes = m->refit.X.rows;
    for (int p = 0; p < m->npaths; p++) {
        const gpm_model_path_t *P = &m->paths[p];
        CHECK(P->from >= 0 && P->from < m->nseq && P->to >= 0 && P->to < m->nseq,
              "model: path %d: sequence %d or %d out of range [0, %d)", p, P->from, P->to, m->nseq);
        CHECK(P->rank >= 0 && P->nnodes >= 0 && (P->nnodes == 0 || P->nodes) && mat_ok(&P->points), "model: path %d: bad sizes", p);
        CHECK((P->points.rows == 0 && P->points.cols == 0) || (P->points.rows == P->nnodes && P->points.cols == q),
              "model: path %d: points %dx%d, expected 0x0 or %dx%d", p, P->points.rows, P->points.cols, P->nnodes, q);
        CHECK(isfinite(P->cost), "model: path %d: cost is %g", p, P->cost);
        for (int k = 0; k < P->nnodes; k++)
            CHECK(P->nodes[k] >= 0 && P->nodes[k] < nnodes, "model: path %d: node %d is %d, outside the %ld points it may name",
                  p, k + 1, P->nodes[k], nnodes);
    }
    if (m->stage >= GPM_STAGE_REFIT) {
        const gpm_model_refit_t *R = &m->refit;
        CHECK(mat_ok(&R->X) && mat_ok(&R->Y), "model: refit X or Y has a bad size");
        CHECK(R->Y.rows == R->X.rows, "model: refit Y has %d rows, X has %d", R->Y.rows, R->X.rows);
        CHECK(R->nbase >= 0 && R->nbase <= R->X.rows, "model: refit base %d outside [0, %d]", R->nbase, R->X.rows);
        CHECK(R->Y.cols == m->D, "model: refit Y has %d columns, the model's D is %d", R->Y.cols, m->D);
        CHECK(R->Y.cols == 0 || R->W, "model: refit W missing");
    }
    return 0;
}

/* ------------------------------------------------------------------------------------------ */
/* writer */

#define PUT(expr) do { int rc_ = (expr); if (rc_ < 0) return rc_; } while (0)

static int put_indent(gpm_str_t *o, int depth)
{
    for (int i = 0; i < depth; i++) PUT(gpm_str_puts(o, "  "));
    return 0;
}

/* XML text/attribute escaping; whitespace controls as character references so attribute-value
 * normalisation and line-end handling cannot change them. */
static int put_escaped(gpm_str_t *o, const char *s, const char *what)
{
    if (!xmlCheckUTF8((const xmlChar *)s))
        return gpm_error(GPM_EDATA, "model: cannot write %s: not valid UTF-8", what);
    for (const unsigned char *p = (const unsigned char *)s; *p; p++) {
        switch (*p) {
        case '&': PUT(gpm_str_puts(o, "&amp;")); break;
        case '<': PUT(gpm_str_puts(o, "&lt;")); break;
        case '>': PUT(gpm_str_puts(o, "&gt;")); break;
        case '"': PUT(gpm_str_puts(o, "&quot;")); break;
        case '\t': PUT(gpm_str_puts(o, "&#9;")); break;
        case '\n': PUT(gpm_str_puts(o, "&#10;")); break;
        case '\r': PUT(gpm_str_puts(o, "&#13;")); break;
        default:
            if (*p < 0x20) /* XML 1.0 cannot hold them, even as references */
                return gpm_error(GPM_EDATA, "model: cannot write %s: control character 0x%02x", what, *p);
            PUT(gpm_str_putc(o, *p));
        }
    }
    return 0;
}

static int put_attr_s(gpm_str_t *o, const char *name, const char *v)
{
    PUT(gpm_str_printf(o, " %s=\"", name));
    PUT(put_escaped(o, v, name));
    return gpm_str_putc(o, '"');
}

static int put_attr_i(gpm_str_t *o, const char *name, long v) { return gpm_str_printf(o, " %s=\"%ld\"", name, v); }

static int put_num(gpm_str_t *o, double x, const char *what, long i, long j)
{
    int rc = gpm_str_putd(o, x);
    if (rc == GPM_EDATA) {
        if (j >= 0) return gpm_error(GPM_EDATA, "model: cannot write %s[%ld][%ld]: not a finite number", what, i, j);
        if (i >= 0) return gpm_error(GPM_EDATA, "model: cannot write %s[%ld]: not a finite number", what, i);
        return gpm_error(GPM_EDATA, "model: cannot write %s: not a finite number", what);
    }
    return rc;
}

static int put_attr_d(gpm_str_t *o, const char *name, double v, const char *what)
{
    PUT(gpm_str_printf(o, " %s=\"", name));
    PUT(put_num(o, v, what, -1, -1));
    return gpm_str_putc(o, '"');
}

static int put_dlist(gpm_str_t *o, const double *v, int n, const char *what)
{
    for (int k = 0; k < n; k++) {
        if (k) PUT(gpm_str_putc(o, ' '));
        PUT(put_num(o, v[k], what, k, -1));
    }
    return 0;
}

/* <tag>a b c</tag> */
static int put_fixed(gpm_str_t *o, int depth, const char *tag, const double *v, int n, const char *what)
{
    PUT(put_indent(o, depth));
    PUT(gpm_str_printf(o, "<%s>", tag));
    PUT(put_dlist(o, v, n, what));
    return gpm_str_printf(o, "</%s>\n", tag);
}

/* <tag n="3">a b c</tag> */
static int put_vec(gpm_str_t *o, int depth, const char *tag, const double *v, int n, const char *what)
{
    PUT(put_indent(o, depth));
    PUT(gpm_str_printf(o, "<%s n=\"%d\">", tag, n));
    PUT(put_dlist(o, v, n, what));
    return gpm_str_printf(o, "</%s>\n", tag);
}

static int put_ivec(gpm_str_t *o, int depth, const char *tag, const int *v, int n)
{
    PUT(put_indent(o, depth));
    PUT(gpm_str_printf(o, "<%s n=\"%d\">", tag, n));
    for (int k = 0; k < n; k++) PUT(gpm_str_printf(o, k ? " %d" : "%d", v[k]));
    return gpm_str_printf(o, "</%s>\n", tag);
}

static int put_mat(gpm_str_t *o, int depth, const char *tag, const gpm_mat_t *M, const char *what)
{
    PUT(put_indent(o, depth));
    PUT(gpm_str_printf(o, "<%s rows=\"%d\" cols=\"%d\"", tag, M->rows, M->cols));
    if (M->rows == 0) return gpm_str_puts(o, "/>\n");
    PUT(gpm_str_puts(o, ">\n"));
    for (int i = 0; i < M->rows; i++) {
        PUT(put_indent(o, depth + 1));
        PUT(gpm_str_puts(o, "<r>"));
        for (int j = 0; j < M->cols; j++) {
            if (j) PUT(gpm_str_putc(o, ' '));
            PUT(put_num(o, GPM_AT(M, i, j), what, i, j));
        }
        PUT(gpm_str_puts(o, "</r>\n"));
    }
    PUT(put_indent(o, depth));
    return gpm_str_printf(o, "</%s>\n", tag);
}

static int put_hyper(gpm_str_t *o, int depth, const gpm_mat_t *Y, const gpm_mat_t *X, const double *W, int D,
                     const double theta[3], const double thetad[4], double lambda, int withY, const char *pfx)
{
    char a[32], b[32], c[32], d[32], e[32], f[32];
    snprintf(a, sizeof a, "%sY", pfx);
    snprintf(b, sizeof b, "%sX", pfx);
    snprintf(c, sizeof c, "%sW", pfx);
    snprintf(d, sizeof d, "%stheta", pfx);
    snprintf(e, sizeof e, "%sthetad", pfx);
    snprintf(f, sizeof f, "%slambda", pfx);
    if (withY) PUT(put_mat(o, depth, "Y", Y, a));
    PUT(put_mat(o, depth, "X", X, b));
    PUT(put_vec(o, depth, "W", W, D, c));
    PUT(put_fixed(o, depth, "theta", theta, 3, d));
    PUT(put_fixed(o, depth, "thetad", thetad, 4, e));
    return put_fixed(o, depth, "lambda", &lambda, 1, f);
}

static int put_skeleton(gpm_str_t *o, const gpm_skeleton_t *s)
{
    PUT(gpm_str_puts(o, "  <skeleton"));
    if (s->name) PUT(put_attr_s(o, "name", s->name));
    PUT(put_attr_i(o, "joints", s->njoints));
    PUT(put_attr_d(o, "unit-m", s->unit_m, "skeleton unit-m"));
    PUT(put_attr_i(o, "up", s->up));
    PUT(put_attr_s(o, "source", source_names[s->source]));
    if (s->njoints == 0) return gpm_str_puts(o, "/>\n");
    PUT(gpm_str_puts(o, ">\n"));
    for (int j = 0; j < s->njoints; j++) {
        const gpm_joint_t *J = &s->joints[j];
        char what[64];
        PUT(gpm_str_puts(o, "    <joint"));
        PUT(put_attr_s(o, "name", J->name));
        PUT(put_attr_i(o, "parent", J->parent));
        PUT(put_attr_i(o, "end-site", J->end_site ? 1 : 0));
        PUT(put_attr_s(o, "euler", J->euler == GPM_EULER_ASF ? "asf" : "bvh"));
        PUT(gpm_str_puts(o, ">\n"));
        snprintf(what, sizeof what, "joints[%d].offset", j);
        PUT(put_fixed(o, 3, "offset", J->offset, 3, what));
        snprintf(what, sizeof what, "joints[%d].axis", j);
        PUT(put_fixed(o, 3, "axis", J->axis, 9, what));
        PUT(gpm_str_puts(o, "      <channels>"));
        for (int c = 0; c < J->nchan; c++) PUT(gpm_str_printf(o, c ? " %s" : "%s", gpm_chan_name(J->chan[c])));
        PUT(gpm_str_puts(o, "</channels>\n"));
        int finite = 0;
        for (int c = 0; c < J->nchan; c++)
            if (!isinf(J->limits[c][0]) || !isinf(J->limits[c][1]) || J->limits[c][0] > 0 || J->limits[c][1] < 0) finite = 1;
        if (finite) {
            snprintf(what, sizeof what, "joints[%d].limits", j);
            PUT(gpm_str_puts(o, "      <limits>"));
            for (int c = 0; c < J->nchan; c++)
                for (int k = 0; k < 2; k++) {
                    double x = J->limits[c][k];
                    if (c || k) PUT(gpm_str_putc(o, ' '));
                    if (isinf(x)) PUT(gpm_str_puts(o, x < 0 ? "-inf" : "inf"));
                    else PUT(put_num(o, x, what, 2 * c + k, -1));
                }
            PUT(gpm_str_puts(o, "</limits>\n"));
        }
        PUT(gpm_str_puts(o, "    </joint>\n"));
    }
    return gpm_str_puts(o, "  </skeleton>\n");
}

/* <fit>: the objective, iterations and seed, and the command line and tool version when kept. */
static int put_fit_record(gpm_str_t *o, const gpm_model_t *m)
{
    const gpm_fit_record_t *F = &m->fit;
    int has_cmd = F->command && *F->command, has_ver = F->tool_version != NULL;
    PUT(gpm_str_puts(o, "  <fit"));
    PUT(put_attr_d(o, "objective-start", F->objective_start, "fit objective-start"));
    PUT(put_attr_d(o, "objective-end", F->objective_end, "fit objective-end"));
    PUT(put_attr_i(o, "iterations", F->iterations));
    PUT(gpm_str_printf(o, " seed=\"%lu\"", F->seed));
    if (!has_cmd && !has_ver) {
        PUT(gpm_str_puts(o, "/>\n"));
    } else {
        PUT(gpm_str_puts(o, ">\n"));
        if (has_cmd) {
            PUT(gpm_str_puts(o, "    <command>"));
            PUT(put_escaped(o, F->command, "fit command"));
            PUT(gpm_str_puts(o, "</command>\n"));
        }
        if (has_ver) {
            PUT(gpm_str_puts(o, "    <tool-version>"));
            PUT(put_escaped(o, F->tool_version, "fit tool-version"));
            PUT(gpm_str_puts(o, "</tool-version>\n"));
        }
        PUT(gpm_str_puts(o, "  </fit>\n"));
    }
    return 0;
}

/* <layout>: which feature dims the model keeps, their means and the frame time (none for a bare matrix fit). */
static int put_layout(gpm_str_t *o, const gpm_model_t *m)
{
    const gpm_layout_t *L = &m->layout;
    if (L->nfull > 0) {
        PUT(gpm_str_puts(o, "  <layout"));
        PUT(put_attr_i(o, "nfull", L->nfull));
        PUT(put_attr_d(o, "frame-time", L->frame_time, "layout frame-time"));
        PUT(put_attr_i(o, "traj-joint", L->traj_joint));
        PUT(gpm_str_puts(o, ">\n"));
        PUT(put_ivec(o, 2, "keep", L->keep, L->ndims));
        PUT(put_vec(o, 2, "mean", L->mean, L->nfull, "layout mean"));
        PUT(gpm_str_puts(o, "  </layout>\n"));
    }
    return 0;
}

/* <sequences>: each training sequence's action, source file, frames and start on the floor. */
static int put_sequences(gpm_str_t *o, const gpm_model_t *m)
{
    PUT(gpm_str_printf(o, "  <sequences count=\"%d\"", m->nseq));
    PUT(gpm_str_puts(o, m->nseq ? ">\n" : "/>\n"));
    for (int s = 0; s < m->nseq; s++) {
        const gpm_model_seq_t *S = &m->seq[s];
        char what[48];
        PUT(gpm_str_puts(o, "    <seq"));
        PUT(put_attr_s(o, "action", S->action));
        if (S->source) PUT(put_attr_s(o, "source", S->source));
        PUT(put_attr_i(o, "first", S->first));
        PUT(put_attr_i(o, "last", S->last));
        PUT(put_attr_i(o, "start", S->start));
        PUT(put_attr_i(o, "nframes", S->nframes));
        if (S->source_frame_time > 0) {
            snprintf(what, sizeof what, "seq[%d].source-frame-time", s);
            PUT(put_attr_d(o, "source-frame-time", S->source_frame_time, what));
        }
        snprintf(what, sizeof what, "seq[%d].pos", s);
        PUT(gpm_str_puts(o, " pos=\""));
        PUT(put_dlist(o, S->origin.pos, 3, what));
        snprintf(what, sizeof what, "seq[%d].heading", s);
        PUT(gpm_str_putc(o, '"'));
        PUT(put_attr_d(o, "heading", S->origin.heading, what));
        PUT(gpm_str_puts(o, "/>\n"));
    }
    if (m->nseq) PUT(gpm_str_puts(o, "  </sequences>\n"));
    return 0;
}

/* <endpoints> and <constraints>: the transition pairs found, and the pairs the constrained refit pulls together. */
static int put_pairs(gpm_str_t *o, const gpm_model_t *m)
{
    if (m->stage >= GPM_STAGE_ENDPOINTS) {
        PUT(gpm_str_printf(o, "  <endpoints count=\"%d\"%s", m->nendpoints, m->nendpoints ? ">\n" : "/>\n"));
        for (int e = 0; e < m->nendpoints; e++) {
            const gpm_model_endpoint_t *E = &m->endpoints[e];
            char what[48];
            snprintf(what, sizeof what, "endpoints[%d].cost", e);
            PUT(gpm_str_printf(o, "    <pair a=\"%d\" i=\"%d\" b=\"%d\" j=\"%d\"", E->a, E->i, E->b, E->j));
            PUT(put_attr_d(o, "cost", E->cost, what));
            PUT(gpm_str_puts(o, "/>\n"));
        }
        if (m->nendpoints) PUT(gpm_str_puts(o, "  </endpoints>\n"));
    }
    if (m->stage >= GPM_STAGE_CONSTRAINED) {
        PUT(gpm_str_printf(o, "  <constraints count=\"%d\"%s", m->nconstraints, m->nconstraints ? ">\n" : "/>\n"));
        for (int c = 0; c < m->nconstraints; c++) {
            const gpm_model_constraint_t *C = &m->constraints[c];
            char what[48];
            snprintf(what, sizeof what, "constraints[%d].weight", c);
            PUT(gpm_str_printf(o, "    <pair r0=\"%d\" r1=\"%d\"", C->r0, C->r1));
            PUT(put_attr_d(o, "weight", C->weight, what));
            PUT(gpm_str_puts(o, "/>\n"));
        }
        if (m->nconstraints) PUT(gpm_str_puts(o, "  </constraints>\n"));
    }
    return 0;
}

/* <candidates> and <paths>: the interpolated transitions and the graph's kept paths. */
static int put_transitions(gpm_str_t *o, const gpm_model_t *m)
{
    if (m->stage >= GPM_STAGE_INTERPOLATED) {
        PUT(gpm_str_printf(o, "  <candidates count=\"%d\"%s", m->ncandidates, m->ncandidates ? ">\n" : "/>\n"));
        for (int c = 0; c < m->ncandidates; c++) {
            const gpm_model_candidate_t *C = &m->candidates[c];
            char what[48];
            PUT(gpm_str_printf(o, "    <candidate endpoint=\"%d\" from-offset=\"%d\" to-offset=\"%d\" length=\"%d\"",
                               C->endpoint, C->from_offset, C->to_offset, C->length));
            PUT(put_attr_s(o, "method", C->method));
            PUT(gpm_str_puts(o, ">\n"));
            snprintf(what, sizeof what, "candidates[%d].poses", c);
            PUT(put_mat(o, 3, "poses", &C->poses, what));
            snprintf(what, sizeof what, "candidates[%d].latent", c);
            PUT(put_mat(o, 3, "latent", &C->latent, what));
            PUT(gpm_str_puts(o, "    </candidate>\n"));
        }
        if (m->ncandidates) PUT(gpm_str_puts(o, "  </candidates>\n"));
    }
    if (m->stage >= GPM_STAGE_GRAPH) {
        PUT(gpm_str_printf(o, "  <paths count=\"%d\"%s", m->npaths, m->npaths ? ">\n" : "/>\n"));
        for (int p = 0; p < m->npaths; p++) {
            const gpm_model_path_t *P = &m->paths[p];
            char what[48];
            snprintf(what, sizeof what, "paths[%d].cost", p);
            PUT(gpm_str_printf(o, "    <path from=\"%d\" to=\"%d\" rank=\"%d\"", P->from, P->to, P->rank));
            PUT(put_attr_d(o, "cost", P->cost, what));
            PUT(gpm_str_puts(o, ">\n"));
            PUT(put_ivec(o, 3, "nodes", P->nodes, P->nnodes));
            snprintf(what, sizeof what, "paths[%d].points", p);
            PUT(put_mat(o, 3, "points", &P->points, what));
            PUT(gpm_str_puts(o, "    </path>\n"));
        }
        if (m->npaths) PUT(gpm_str_puts(o, "  </paths>\n"));
    }
    return 0;
}

int gpm_model_write(const gpm_model_t *m, gpm_str_t *o)
{
    PUT(gpm_model_check(m));
    PUT(gpm_str_puts(o, "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"));
    PUT(gpm_str_printf(o, "<%s version=\"%d\" stage=\"%s\">\n", GPM_MODEL_FORMAT, GPM_MODEL_VERSION,
                       stage_names[m->stage]));

    PUT(put_fit_record(o, m));
    if (m->skel) PUT(put_skeleton(o, m->skel));

    PUT(put_layout(o, m));
    PUT(put_sequences(o, m));
    PUT(put_hyper(o, 1, &m->Y, &m->X, m->W, m->D, m->theta, m->thetad, m->lambda, m->Y.rows || m->Y.cols, ""));
    if (m->approx != GPM_APPROX_DENSE) {
        PUT(gpm_str_printf(o, "  <sparse approx=\"%s\">\n", gpm_approx_name(m->approx)));
        PUT(put_mat(o, 2, "U", &m->U, "sparse.U"));
        PUT(put_mat(o, 2, "Ud", &m->Ud, "sparse.Ud"));
        PUT(gpm_str_puts(o, "  </sparse>\n"));
    }

    PUT(put_pairs(o, m));
    PUT(put_transitions(o, m));
    if (m->stage >= GPM_STAGE_REFIT) {
        const gpm_model_refit_t *R = &m->refit;
        PUT(gpm_str_printf(o, "  <refit base=\"%d\">\n", R->nbase));
        PUT(put_hyper(o, 2, &R->Y, &R->X, R->W, R->Y.cols, R->theta, R->thetad, R->lambda, 1, "refit."));
        PUT(gpm_str_puts(o, "  </refit>\n"));
    }
    return gpm_str_printf(o, "</%s>\n", GPM_MODEL_FORMAT);
}

int gpm_model_save(const char *path, const gpm_model_t *m)
{
    gpm_str_t s = GPM_STR_INIT;
    int rc = gpm_model_write(m, &s);
    if (rc < 0) {
        gpm_str_free(&s);
        return gpm_error_wrap(rc, "%s", path);
    }
    rc = gpm_file_save(path, s.s, s.l);
    gpm_str_free(&s);
    return rc;
}

/* ------------------------------------------------------------------------------------------ */
/* reader: libxml2 errors, per context */

typedef struct {
    const char *path;
    int have;          /* first error recorded */
    long line;
    char msg[512];
} xerr_t;

static void xerr_take(xerr_t *x, const xmlError *e)
{
    if (x->have || !e || e->level < XML_ERR_ERROR) return;
    x->have = 1;
    x->line = e->line;
    snprintf(x->msg, sizeof x->msg, "%s", e->message ? e->message : "XML error");
    size_t n = strlen(x->msg);
    while (n && (x->msg[n - 1] == '\n' || x->msg[n - 1] == ' ')) x->msg[--n] = '\0';
}

/* The parser passes its context (userData is the parser context itself). */
static void parser_serror(void *ctx, xmlErrorPtr e)
{
    xmlParserCtxtPtr c = ctx;
    if (c && c->_private) xerr_take(c->_private, e);
}

static void schema_serror(void *ctx, xmlErrorPtr e) { xerr_take(ctx, e); }

static int xerr_report(const xerr_t *x, const char *fallback)
{
    if (!x->have) return gpm_error(GPM_EDATA, "%s: %s", x->path, fallback);
    if (x->line > 0) return gpm_error(GPM_EDATA, "%s:%ld: %s", x->path, x->line, x->msg);
    return gpm_error(GPM_EDATA, "%s: %s", x->path, x->msg);
}

/* ------------------------------------------------------------------------------------------ */
/* reader: from the validated tree into the record */

typedef struct {
    const char *path;
    size_t len;    /* bytes of the file: a cap on how many numbers it can hold */
} ld_t;

static long line_of(const xmlNode *n) { return n ? (long)xmlGetLineNo(n) : 0; }

static int lerr(const ld_t *ld, const xmlNode *n, const char *fmt, ...) GPM_FORMAT(3, 4);
static int lerr(const ld_t *ld, const xmlNode *n, const char *fmt, ...)
{
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    return gpm_error(GPM_EDATA, "%s:%ld: %s", ld->path, line_of(n), buf);
}

static xmlNode *elem_from(xmlNode *n)
{
    while (n && n->type != XML_ELEMENT_NODE) n = n->next;
    return n;
}
static xmlNode *first_elem(xmlNode *n) { return n ? elem_from(n->children) : NULL; }
static xmlNode *next_elem(xmlNode *n) { return n ? elem_from(n->next) : NULL; }
static int is(const xmlNode *n, const char *name) { return n && xmlStrcmp(n->name, (const xmlChar *)name) == 0; }

/* Expect the next element to be `name`; NULL (with message) when it is not. */
static xmlNode *want(const ld_t *ld, xmlNode *parent, xmlNode *n, const char *name)
{
    if (is(n, name)) return n;
    if (n) lerr(ld, n, "expected <%s>, found <%s>", name, (const char *)n->name);
    else lerr(ld, parent, "<%s> lacks <%s>", (const char *)parent->name, name);
    return NULL;
}

static int get_long(const ld_t *ld, xmlNode *n, const char *name, long lo, long hi, long *out)
{
    xmlChar *v = xmlGetProp(n, (const xmlChar *)name);
    if (!v) return lerr(ld, n, "<%s> lacks attribute %s", (const char *)n->name, name);
    char *end;
    errno = 0;
    long x = strtol((const char *)v, &end, 10);
    int bad = !*v || *end || errno == ERANGE || x < lo || x > hi;
    int rc = 0;
    if (bad) rc = lerr(ld, n, "<%s> %s: expected an integer in [%ld, %ld], found '%.24s'", (const char *)n->name, name, lo, hi, (const char *)v);
    else *out = x;
    xmlFree(v);
    return rc;
}

static int get_int(const ld_t *ld, xmlNode *n, const char *name, int lo, int hi, int *out)
{
    long x = 0;
    int rc = get_long(ld, n, name, lo, hi, &x);
    if (rc == 0) *out = (int)x;
    return rc;
}

static int get_count(const ld_t *ld, xmlNode *n, const char *name, int *out)
{
    return get_int(ld, n, name, 0, INT_MAX, out);
}

static int get_double(const ld_t *ld, xmlNode *n, const char *name, double *out)
{
    xmlChar *v = xmlGetProp(n, (const xmlChar *)name);
    if (!v) return lerr(ld, n, "<%s> lacks attribute %s", (const char *)n->name, name);
    int rc = 0;
    if (gpm_parse_double((const char *)v, strlen((const char *)v), out) < 0)
        rc = lerr(ld, n, "<%s> %s: expected a finite number, found '%.24s'", (const char *)n->name, name, (const char *)v);
    xmlFree(v);
    return rc;
}

/* *out = copy of the attribute, or NULL when absent and optional. */
static int get_str(const ld_t *ld, xmlNode *n, const char *name, int required, char **out)
{
    xmlChar *v = xmlGetProp(n, (const xmlChar *)name);
    *out = NULL;
    if (!v) return required ? lerr(ld, n, "<%s> lacks attribute %s", (const char *)n->name, name) : 0;
    *out = gpm_strdup((const char *)v);
    xmlFree(v);
    return *out ? 0 : GPM_ENOMEM;
}

static int is_xml_space(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r'; }

/* Next whitespace-separated token of *p; 0 at the end. */
static int next_tok(const char **p, const char **tok, size_t *len)
{
    const char *s = *p;
    while (*s && is_xml_space(*s)) s++;
    if (!*s) {
        *p = s;
        return 0;
    }
    *tok = s;
    while (*s && !is_xml_space(*s)) s++;
    *len = (size_t)(s - *tok);
    *p = s;
    return 1;
}

static long count_toks(const char *s)
{
    const char *t;
    size_t l;
    long n = 0;
    while (next_tok(&s, &t, &l)) n++;
    return n;
}

/* Parse exactly n numbers from text into out; allow_inf admits "inf"/"-inf" (joint limits). */
static int parse_doubles(const ld_t *ld, const xmlNode *n, const char *text, double *out, long want_n,
                         const char *what, int allow_inf)
{
    long have = count_toks(text);
    if (have != want_n) return lerr(ld, n, "%s: expected %ld values, found %ld", what, want_n, have);
    const char *p = text, *t;
    size_t l;
    for (long k = 0; next_tok(&p, &t, &l); k++) {
        if (allow_inf && gpm_tok_eq(t, l, "inf")) out[k] = INFINITY;
        else if (allow_inf && gpm_tok_eq(t, l, "-inf")) out[k] = -INFINITY;
        else if (gpm_parse_double(t, l, &out[k]) < 0) {
            char q[40];
            return lerr(ld, n, "%s: value %ld: expected a finite number, found %s", what, k + 1, gpm_tok_quote(t, l, q, sizeof q));
        }
    }
    return 0;
}

static int node_doubles(const ld_t *ld, xmlNode *n, double *out, long want_n, const char *what, int allow_inf)
{
    xmlChar *t = xmlNodeGetContent(n);
    if (!t) return GPM_ENOMEM;
    int rc = parse_doubles(ld, n, (const char *)t, out, want_n, what, allow_inf);
    xmlFree(t);
    return rc;
}

/* <tag n="K">...</tag> into a new array of K doubles (NULL when K == 0). */
static int node_vec(const ld_t *ld, xmlNode *n, double **out, int *nout, const char *what)
{
    int k;
    *out = NULL;
    PUT(get_count(ld, n, "n", &k));
    xmlChar *t = xmlNodeGetContent(n);
    if (!t) return GPM_ENOMEM;
    long have = count_toks((const char *)t);
    int rc = 0;
    if (have != k) rc = lerr(ld, n, "%s: declares %d values, found %ld", what, k, have);
    else if (k > 0 && !(*out = gpm_malloc((size_t)k, sizeof(double)))) rc = GPM_ENOMEM;
    else if (k > 0) rc = parse_doubles(ld, n, (const char *)t, *out, k, what, 0);
    xmlFree(t);
    if (rc < 0) {
        free(*out);
        *out = NULL;
    } else if (nout) {
        *nout = k;
    }
    return rc;
}

static int node_ivec(const ld_t *ld, xmlNode *n, int **out, int *nout, long lo, long hi, const char *what)
{
    int k;
    *out = NULL;
    PUT(get_count(ld, n, "n", &k));
    xmlChar *t = xmlNodeGetContent(n);
    if (!t) return GPM_ENOMEM;
    long have = count_toks((const char *)t);
    int rc = 0;
    if (have != k) rc = lerr(ld, n, "%s: declares %d values, found %ld", what, k, have);
    else if (k > 0 && !(*out = gpm_malloc((size_t)k, sizeof(int)))) rc = GPM_ENOMEM;
    const char *p = (const char *)t, *tok;
    size_t l;
    for (int i = 0; rc == 0 && i < k && next_tok(&p, &tok, &l); i++) {
        char buf[32], *end;
        long x = 0;
        int ok = l < sizeof buf;
        if (ok) {
            memcpy(buf, tok, l);
            buf[l] = '\0';
            errno = 0;
            x = strtol(buf, &end, 10);
            ok = *end == '\0' && errno != ERANGE && x >= lo && x <= hi;
        }
        if (!ok) {
            char q[40];
            rc = lerr(ld, n, "%s: value %d: expected an integer in [%ld, %ld], found %s", what, i + 1, lo, hi,
                      gpm_tok_quote(tok, l, q, sizeof q));
        } else {
            (*out)[i] = (int)x;
        }
    }
    xmlFree(t);
    if (rc < 0) {
        free(*out);
        *out = NULL;
    } else {
        *nout = k;
    }
    return rc;
}

static int node_mat(const ld_t *ld, xmlNode *n, gpm_mat_t *M, const char *what)
{
    int rows, cols, rc;
    PUT(get_count(ld, n, "rows", &rows));
    PUT(get_count(ld, n, "cols", &cols));
    long found = 0;
    for (xmlNode *r = first_elem(n); r; r = next_elem(r)) {
        if (!is(r, "r")) return lerr(ld, r, "%s: expected <r>, found <%s>", what, (const char *)r->name);
        found++;
    }
    if (found != rows) return lerr(ld, n, "%s: declares %d rows, found %ld", what, rows, found);
    /* every value takes at least two bytes of the file: refuse sizes no file this long can hold */
    if ((double)rows * (double)cols > (double)ld->len)
        return lerr(ld, n, "%s: declares %d x %d values, more than the file holds", what, rows, cols);
    PUT(gpm_mat_init(M, rows, cols));
    double *row = cols ? gpm_malloc((size_t)cols, sizeof(double)) : NULL;
    if (cols && !row) return GPM_ENOMEM;
    int i = 0;
    rc = 0;
    for (xmlNode *r = first_elem(n); r && rc == 0; r = next_elem(r), i++) {
        char rw[64];
        snprintf(rw, sizeof rw, "%s row %d", what, i + 1);
        rc = node_doubles(ld, r, row, cols, rw, 0);
        for (int j = 0; rc == 0 && j < cols; j++) GPM_AT(M, i, j) = row[j];
    }
    free(row);
    if (rc < 0) gpm_mat_destroy(M);
    return rc;
}

static int read_fit(const ld_t *ld, xmlNode *n, gpm_fit_record_t *F)
{
    PUT(get_double(ld, n, "objective-start", &F->objective_start));
    PUT(get_double(ld, n, "objective-end", &F->objective_end));
    PUT(get_int(ld, n, "iterations", 0, INT_MAX, &F->iterations));
    xmlChar *v = xmlGetProp(n, (const xmlChar *)"seed");
    if (!v) return lerr(ld, n, "<fit> lacks attribute seed");
    char *end;
    errno = 0;
    unsigned long long s = strtoull((const char *)v, &end, 10);
    int bad = !*v || *v == '-' || *end || errno == ERANGE || s > ULONG_MAX;
    xmlFree(v);
    if (bad) return lerr(ld, n, "<fit> seed: expected a non-negative integer");
    F->seed = (unsigned long)s;
    for (xmlNode *c = first_elem(n); c; c = next_elem(c)) {
        char **dst = is(c, "command") ? &F->command : is(c, "tool-version") ? &F->tool_version : NULL;
        if (!dst) return lerr(ld, c, "unexpected <%s> in <fit>", (const char *)c->name);
        xmlChar *t = xmlNodeGetContent(c);
        if (!t) return GPM_ENOMEM;
        free(*dst);
        *dst = gpm_strdup((const char *)t);
        xmlFree(t);
        if (!*dst) return GPM_ENOMEM;
    }
    return 0;
}

static int read_joint(const ld_t *ld, xmlNode *n, gpm_skeleton_t *s, int index)
{
    char *name = NULL;
    int parent, rc;
    long end_site;
    PUT(get_str(ld, n, "name", 1, &name));
    rc = get_int(ld, n, "parent", -1, index - 1, &parent);
    if (rc < 0) {
        free(name);
        return rc;
    }
    int j = gpm_skeleton_add_joint(s, name, parent);
    free(name);
    if (j < 0) return lerr(ld, n, "cannot add joint: %s", gpm_last_error());
    gpm_joint_t *J = &s->joints[j];
    xmlChar *v = xmlGetProp(n, (const xmlChar *)"end-site");
    end_site = v && (xmlStrcmp(v, (const xmlChar *)"1") == 0 || xmlStrcmp(v, (const xmlChar *)"true") == 0);
    if (v) xmlFree(v);
    J->end_site = (int)end_site;
    v = xmlGetProp(n, (const xmlChar *)"euler");
    J->euler = v && xmlStrcmp(v, (const xmlChar *)"asf") == 0 ? GPM_EULER_ASF : GPM_EULER_BVH;
    if (v) xmlFree(v);

    char what[64];
    xmlNode *c = want(ld, n, first_elem(n), "offset");
    if (!c) return GPM_EDATA;
    snprintf(what, sizeof what, "joint %d offset", j);
    PUT(node_doubles(ld, c, J->offset, 3, what, 0));
    if (!(c = want(ld, n, next_elem(c), "axis"))) return GPM_EDATA;
    snprintf(what, sizeof what, "joint %d axis", j);
    PUT(node_doubles(ld, c, J->axis, 9, what, 0));
    if (!(c = want(ld, n, next_elem(c), "channels"))) return GPM_EDATA;
    xmlChar *t = xmlNodeGetContent(c);
    if (!t) return GPM_ENOMEM;
    const char *p = (const char *)t, *tok;
    size_t l;
    J->nchan = 0;
    rc = 0;
    while (rc == 0 && next_tok(&p, &tok, &l)) {
        int k;
        for (k = 0; k < GPM_MAX_CHAN && !gpm_tok_eq(tok, l, gpm_chan_name((gpm_chan_t)k)); k++) {}
        if (k == GPM_MAX_CHAN || J->nchan == GPM_MAX_CHAN) {
            char q[40];
            rc = lerr(ld, c, "joint %d: expected a channel name, found %s", j, gpm_tok_quote(tok, l, q, sizeof q));
        } else {
            J->chan[J->nchan++] = (gpm_chan_t)k;
        }
    }
    xmlFree(t);
    PUT(rc);
    if ((c = next_elem(c))) {
        if (!is(c, "limits")) return lerr(ld, c, "unexpected <%s> in <joint>", (const char *)c->name);
        double lim[2 * GPM_MAX_CHAN];
        snprintf(what, sizeof what, "joint %d limits", j);
        PUT(node_doubles(ld, c, lim, 2 * J->nchan, what, 1));
        for (int k = 0; k < J->nchan; k++) {
            J->limits[k][0] = lim[2 * k];
            J->limits[k][1] = lim[2 * k + 1];
        }
        if ((c = next_elem(c))) return lerr(ld, c, "unexpected <%s> in <joint>", (const char *)c->name);
    }
    return 0;
}

static int read_skeleton(const ld_t *ld, xmlNode *n, gpm_skeleton_t **out)
{
    int njoints, rc = 0;
    PUT(get_count(ld, n, "joints", &njoints));
    gpm_skeleton_t *s = gpm_skeleton_init();
    if (!s) return GPM_ENOMEM;
    *out = s;
    PUT(get_str(ld, n, "name", 0, &s->name));
    PUT(get_double(ld, n, "unit-m", &s->unit_m));
    PUT(get_int(ld, n, "up", 0, 2, &s->up));
    xmlChar *v = xmlGetProp(n, (const xmlChar *)"source");
    s->source = -1;
    for (int k = 0; v && k < 3; k++)
        if (xmlStrcmp(v, (const xmlChar *)source_names[k]) == 0) s->source = k;
    if (v) xmlFree(v);
    if (s->source < 0) return lerr(ld, n, "<skeleton> source: expected bvh, asf or matrix");
    int j = 0;
    for (xmlNode *c = first_elem(n); c && rc == 0; c = next_elem(c), j++) {
        if (!is(c, "joint")) return lerr(ld, c, "unexpected <%s> in <skeleton>", (const char *)c->name);
        rc = read_joint(ld, c, s, j);
    }
    PUT(rc);
    if (j != njoints) return lerr(ld, n, "<skeleton> declares %d joints, found %d", njoints, j);
    if (gpm_skeleton_finish(s) < 0) return lerr(ld, n, "bad skeleton: %s", gpm_last_error());
    return 0;
}

static int read_layout(const ld_t *ld, xmlNode *n, gpm_layout_t *L)
{
    int nmean = 0;
    PUT(get_int(ld, n, "nfull", 1, INT_MAX, &L->nfull));
    PUT(get_double(ld, n, "frame-time", &L->frame_time));
    PUT(get_int(ld, n, "traj-joint", -1, INT_MAX, &L->traj_joint));
    xmlNode *c = want(ld, n, first_elem(n), "keep");
    if (!c) return GPM_EDATA;
    PUT(node_ivec(ld, c, &L->keep, &L->ndims, 0, L->nfull - 1, "layout keep"));
    for (int k = 1; k < L->ndims; k++)
        if (L->keep[k] <= L->keep[k - 1]) return lerr(ld, c, "layout keep: indices must increase (value %d)", k + 1);
    if (!(c = want(ld, n, next_elem(c), "mean"))) return GPM_EDATA;
    PUT(node_vec(ld, c, &L->mean, &nmean, "layout mean"));
    if (nmean != L->nfull) return lerr(ld, c, "layout mean: %d values for nfull %d", nmean, L->nfull);
    return 0;
}

static int read_sequences(const ld_t *ld, xmlNode *n, gpm_model_t *m)
{
    int count = 0, k = 0;
    PUT(get_count(ld, n, "count", &count));
    for (xmlNode *c = first_elem(n); c; c = next_elem(c)) {
        if (!is(c, "seq")) return lerr(ld, c, "unexpected <%s> in <sequences>", (const char *)c->name);
        k++;
    }
    if (k != count) return lerr(ld, n, "<sequences> declares %d, found %d", count, k);
    if (count && !(m->seq = gpm_calloc((size_t)count, sizeof *m->seq))) return GPM_ENOMEM;
    k = 0;
    for (xmlNode *c = first_elem(n); c; c = next_elem(c), k++) {
        gpm_model_seq_t *S = &m->seq[k];
        m->nseq = k + 1;
        PUT(get_str(ld, c, "action", 1, &S->action));
        PUT(get_str(ld, c, "source", 0, &S->source));
        PUT(get_count(ld, c, "first", &S->first));
        PUT(get_count(ld, c, "last", &S->last));
        PUT(get_count(ld, c, "start", &S->start));
        PUT(get_count(ld, c, "nframes", &S->nframes));
        /* optional: models written before it was recorded load with 0 (frames then estimated) */
        if (xmlHasProp(c, (const xmlChar *)"source-frame-time"))
            PUT(get_double(ld, c, "source-frame-time", &S->source_frame_time));
        xmlChar *v = xmlGetProp(c, (const xmlChar *)"pos");
        if (!v) return lerr(ld, c, "<seq> lacks attribute pos");
        int rc = parse_doubles(ld, c, (const char *)v, S->origin.pos, 3, "seq pos", 0);
        xmlFree(v);
        PUT(rc);
        PUT(get_double(ld, c, "heading", &S->origin.heading));
    }
    return 0;
}

/* Y? X W theta thetad lambda, starting at *cp; leaves *cp after lambda. */
static int read_hyper(const ld_t *ld, xmlNode *parent, xmlNode **cp, gpm_mat_t *Y, gpm_mat_t *X, double **W,
                      int *D, double theta[3], double thetad[4], double *lambda, const char *pfx)
{
    char what[32];
    xmlNode *c = *cp;
    if (is(c, "Y")) {
        snprintf(what, sizeof what, "%sY", pfx);
        PUT(node_mat(ld, c, Y, what));
        c = next_elem(c);
    } else if (*pfx) {
        return lerr(ld, parent, "<refit> lacks <Y>");
    }
    if (!(c = want(ld, parent, c, "X"))) return GPM_EDATA;
    snprintf(what, sizeof what, "%sX", pfx);
    PUT(node_mat(ld, c, X, what));
    if (!(c = want(ld, parent, next_elem(c), "W"))) return GPM_EDATA;
    snprintf(what, sizeof what, "%sW", pfx);
    PUT(node_vec(ld, c, W, D, what));
    if ((Y->rows || Y->cols) && Y->cols != *D) return lerr(ld, c, "%s: %d values for Y's %d columns", what, *D, Y->cols);
    if (Y->rows != X->rows && (Y->rows || Y->cols)) return lerr(ld, c, "%sX has %d rows, Y has %d", pfx, X->rows, Y->rows);
    if (!(c = want(ld, parent, next_elem(c), "theta"))) return GPM_EDATA;
    snprintf(what, sizeof what, "%stheta", pfx);
    PUT(node_doubles(ld, c, theta, 3, what, 0));
    if (!(c = want(ld, parent, next_elem(c), "thetad"))) return GPM_EDATA;
    snprintf(what, sizeof what, "%sthetad", pfx);
    PUT(node_doubles(ld, c, thetad, 4, what, 0));
    if (!(c = want(ld, parent, next_elem(c), "lambda"))) return GPM_EDATA;
    snprintf(what, sizeof what, "%slambda", pfx);
    PUT(node_doubles(ld, c, lambda, 1, what, 0));
    *cp = next_elem(c);
    return 0;
}

/* Count the children of a list section (all named child), check against count="". */
static int list_count(const ld_t *ld, xmlNode *n, const char *child, int *count)
{
    int k = 0;
    PUT(get_count(ld, n, "count", count));
    for (xmlNode *c = first_elem(n); c; c = next_elem(c), k++)
        if (!is(c, child)) return lerr(ld, c, "unexpected <%s> in <%s>", (const char *)c->name, (const char *)n->name);
    if (k != *count) return lerr(ld, n, "<%s> declares %d, found %d", (const char *)n->name, *count, k);
    return 0;
}

static int read_endpoints(const ld_t *ld, xmlNode *n, gpm_model_t *m)
{
    int count, k = 0;
    PUT(list_count(ld, n, "pair", &count));
    if (count && !(m->endpoints = gpm_calloc((size_t)count, sizeof *m->endpoints))) return GPM_ENOMEM;
    m->nendpoints = count;
    for (xmlNode *c = first_elem(n); c; c = next_elem(c), k++) {
        gpm_model_endpoint_t *E = &m->endpoints[k];
        PUT(get_int(ld, c, "a", 0, m->nseq - 1, &E->a));
        PUT(get_int(ld, c, "i", 0, m->seq[E->a].nframes - 1, &E->i));
        PUT(get_int(ld, c, "b", 0, m->nseq - 1, &E->b));
        PUT(get_int(ld, c, "j", 0, m->seq[E->b].nframes - 1, &E->j));
        PUT(get_double(ld, c, "cost", &E->cost));
    }
    return 0;
}

static int read_constraints(const ld_t *ld, xmlNode *n, gpm_model_t *m)
{
    int count, k = 0;
    PUT(list_count(ld, n, "pair", &count));
    if (count && !(m->constraints = gpm_calloc((size_t)count, sizeof *m->constraints))) return GPM_ENOMEM;
    m->nconstraints = count;
    for (xmlNode *c = first_elem(n); c; c = next_elem(c), k++) {
        gpm_model_constraint_t *C = &m->constraints[k];
        PUT(get_int(ld, c, "r0", 0, m->X.rows - 1, &C->r0));
        PUT(get_int(ld, c, "r1", 0, m->X.rows - 1, &C->r1));
        PUT(get_double(ld, c, "weight", &C->weight));
    }
    return 0;
}

static int read_candidates(const ld_t *ld, xmlNode *n, gpm_model_t *m)
{
    int count, k = 0;
    PUT(list_count(ld, n, "candidate", &count));
    if (count && !(m->candidates = gpm_calloc((size_t)count, sizeof *m->candidates))) return GPM_ENOMEM;
    m->ncandidates = count;
    for (xmlNode *c = first_elem(n); c; c = next_elem(c), k++) {
        gpm_model_candidate_t *C = &m->candidates[k];
        char what[48];
        PUT(get_int(ld, c, "endpoint", 0, m->nendpoints - 1, &C->endpoint));
        PUT(get_int(ld, c, "from-offset", INT_MIN, INT_MAX, &C->from_offset));
        PUT(get_int(ld, c, "to-offset", INT_MIN, INT_MAX, &C->to_offset));
        PUT(get_count(ld, c, "length", &C->length));
        PUT(get_str(ld, c, "method", 1, &C->method));
        xmlNode *e = want(ld, c, first_elem(c), "poses");
        if (!e) return GPM_EDATA;
        snprintf(what, sizeof what, "candidates[%d].poses", k);
        PUT(node_mat(ld, e, &C->poses, what));
        if (C->poses.rows != C->length || C->poses.cols != m->D)
            return lerr(ld, e, "%s: %dx%d, expected length x D = %dx%d", what, C->poses.rows, C->poses.cols, C->length, m->D);
        if (!(e = want(ld, c, next_elem(e), "latent"))) return GPM_EDATA;
        snprintf(what, sizeof what, "candidates[%d].latent", k);
        PUT(node_mat(ld, e, &C->latent, what));
    }
    return 0;
}

static int read_paths(const ld_t *ld, xmlNode *n, gpm_model_t *m)
{
    int count, k = 0;
    PUT(list_count(ld, n, "path", &count));
    if (count && !(m->paths = gpm_calloc((size_t)count, sizeof *m->paths))) return GPM_ENOMEM;
    m->npaths = count;
    for (xmlNode *c = first_elem(n); c; c = next_elem(c), k++) {
        gpm_model_path_t *P = &m->paths[k];
        char what[48];
        PUT(get_int(ld, c, "from", 0, m->nseq - 1, &P->from));
        PUT(get_int(ld, c, "to", 0, m->nseq - 1, &P->to));
        PUT(get_count(ld, c, "rank", &P->rank));
        PUT(get_double(ld, c, "cost", &P->cost));
        xmlNode *e = want(ld, c, first_elem(c), "nodes");
        if (!e) return GPM_EDATA;
        snprintf(what, sizeof what, "paths[%d].nodes", k);
        PUT(node_ivec(ld, e, &P->nodes, &P->nnodes, 0, INT_MAX, what));
        if (!(e = want(ld, c, next_elem(e), "points"))) return GPM_EDATA;
        snprintf(what, sizeof what, "paths[%d].points", k);
        PUT(node_mat(ld, e, &P->points, what));
    }
    return 0;
}

static int read_refit(const ld_t *ld, xmlNode *n, gpm_model_refit_t *R)
{
    int D = 0;
    PUT(get_count(ld, n, "base", &R->nbase));
    xmlNode *c = first_elem(n);
    PUT(read_hyper(ld, n, &c, &R->Y, &R->X, &R->W, &D, R->theta, R->thetad, &R->lambda, "refit."));
    if (c) return lerr(ld, c, "unexpected <%s> in <refit>", (const char *)c->name);
    return 0;
}

/* Sections present must match the stage, so a reader knows how far the model has come. */
static int stage_section(const ld_t *ld, xmlNode *root, int stage, int need, int present, const char *name)
{
    if (stage >= need && !present)
        return lerr(ld, root, "stage '%s' needs a <%s> section, none found", stage_names[stage], name);
    if (stage < need && present)
        return lerr(ld, root, "<%s> present but stage is '%s' (needs '%s')", name, stage_names[stage], stage_names[need]);
    return 0;
}

static int read_model(const ld_t *ld, xmlNode *root, gpm_model_t *m)
{
    xmlChar *v = xmlGetProp(root, (const xmlChar *)"stage");
    m->stage = GPM_STAGE_COUNT;
    for (int k = 0; v && k < GPM_STAGE_COUNT; k++)
        if (xmlStrcmp(v, (const xmlChar *)stage_names[k]) == 0) m->stage = (gpm_stage_t)k;
    if (v) xmlFree(v);
    if (m->stage == GPM_STAGE_COUNT) return lerr(ld, root, "<%s> stage: unknown stage", GPM_MODEL_FORMAT);

    xmlNode *c = want(ld, root, first_elem(root), "fit");
    if (!c) return GPM_EDATA;
    PUT(read_fit(ld, c, &m->fit));
    c = next_elem(c);
    if (is(c, "skeleton")) {
        PUT(read_skeleton(ld, c, &m->skel));
        c = next_elem(c);
    }
    if (is(c, "layout")) {
        PUT(read_layout(ld, c, &m->layout));
        c = next_elem(c);
    }
    if (!(c = want(ld, root, c, "sequences"))) return GPM_EDATA;
    PUT(read_sequences(ld, c, m));
    xmlNode *seqnode = c;
    c = next_elem(c);
    PUT(read_hyper(ld, root, &c, &m->Y, &m->X, &m->W, &m->D, m->theta, m->thetad, &m->lambda, ""));
    if (is(c, "sparse")) {
        char *a = NULL;
        PUT(get_str(ld, c, "approx", 1, &a));
        m->approx = gpm_approx_parse(a);
        free(a);
        if (!GPM_APPROX_IS_SPARSE(m->approx)) return lerr(ld, c, "<sparse> approx: expected dtc, fitc or vfe");
        xmlNode *u = want(ld, c, first_elem(c), "U");
        if (!u) return GPM_EDATA;
        PUT(node_mat(ld, u, &m->U, "sparse.U"));
        xmlNode *ud = want(ld, c, next_elem(u), "Ud");
        if (!ud) return GPM_EDATA;
        PUT(node_mat(ld, ud, &m->Ud, "sparse.Ud"));
        if (m->U.rows < 1 || m->Ud.rows < 1 || m->U.cols != m->X.cols || m->Ud.cols != m->X.cols)
            return lerr(ld, c, "<sparse>: inducing inputs need X's %d columns and at least one row", m->X.cols);
        c = next_elem(c);
    }
    for (int s = 0; s < m->nseq; s++)
        if (m->seq[s].start > m->X.rows - m->seq[s].nframes)
            return lerr(ld, seqnode, "sequence %d (%s): rows %d..%d outside X's %d rows", s, m->seq[s].action,
                        m->seq[s].start, m->seq[s].start + m->seq[s].nframes - 1, m->X.rows);

    int has[5] = {0};
    static const char *names[5] = {"endpoints", "constraints", "candidates", "paths", "refit"};
    static const int need[5] = {GPM_STAGE_ENDPOINTS, GPM_STAGE_CONSTRAINED, GPM_STAGE_INTERPOLATED,
                                GPM_STAGE_GRAPH, GPM_STAGE_REFIT};
    for (int k = 0; k < 5; k++) {
        if (!is(c, names[k])) continue;
        has[k] = 1;
        switch (k) {
        case 0: PUT(read_endpoints(ld, c, m)); break;
        case 1: PUT(read_constraints(ld, c, m)); break;
        case 2: PUT(read_candidates(ld, c, m)); break;
        case 3: PUT(read_paths(ld, c, m)); break;
        default: PUT(read_refit(ld, c, &m->refit)); break;
        }
        c = next_elem(c);
    }
    if (c) return lerr(ld, c, "unexpected <%s> in <%s>", (const char *)c->name, GPM_MODEL_FORMAT);
    for (int k = 0; k < 5; k++) PUT(stage_section(ld, root, m->stage, need[k], has[k], names[k]));
    int rc = gpm_model_check(m);
    if (rc == 0) rc = model_values_ok(m);
    if (rc < 0) return gpm_error_wrap(rc, "%s", ld->path);
    return 0;
}

/* The root element and its version: returns the version (1 or 2) or an error. */
static int check_root(const ld_t *ld, xmlNode *root)
{
    if (!root) return gpm_error(GPM_EDATA, "%s:1: no root element", ld->path);
    if (!is(root, GPM_MODEL_FORMAT) || root->ns)
        return lerr(ld, root, "not a gpmgm model file: expected root element <%s>, found <%s>", GPM_MODEL_FORMAT,
                    (const char *)root->name);
    xmlChar *v = xmlGetProp(root, (const xmlChar *)"version");
    if (!v) return lerr(ld, root, "<%s> lacks a version attribute", GPM_MODEL_FORMAT);
    int rc = !xmlStrcmp(v, (const xmlChar *)"1") ? 1 : !xmlStrcmp(v, (const xmlChar *)"2") ? 2 : 0;
    if (!rc)
        rc = lerr(ld, root, "unsupported %s version '%.24s' (this gpmgm reads versions 1 to %d)", GPM_MODEL_FORMAT,
                  (const char *)v, GPM_MODEL_VERSION);
    xmlFree(v);
    return rc;
}

/* The embedded schema, compiled once per process: compiling it took most of a load (the fuzzer
 * ran at 1.8k loads/s). libxml2 allows one compiled schema to serve concurrent validations, each
 * with its own validation context. */
static pthread_once_t schema_once = PTHREAD_ONCE_INIT;
static xmlSchemaPtr schema_compiled;
static char schema_error[512];

static void compile_schema(void)
{
    xerr_t se = {"gpmgm-model.xsd (embedded)", 0, 0, ""};
    xmlSchemaParserCtxtPtr pc = xmlSchemaNewMemParserCtxt(gpm_xsd_gpmgm_model, (int)gpm_xsd_gpmgm_model_len);
    if (!pc) {
        snprintf(schema_error, sizeof schema_error, "cannot load the model schema");
        return;
    }
    xmlSchemaSetParserStructuredErrors(pc, schema_serror, &se);
    schema_compiled = xmlSchemaParse(pc);
    xmlSchemaFreeParserCtxt(pc);
    if (!schema_compiled) {
        xerr_report(&se, "the embedded model schema does not compile");
        snprintf(schema_error, sizeof schema_error, "%s", gpm_last_error());
    }
}

static int validate(const char *path, xmlDocPtr doc)
{
    xerr_t ve = {path, 0, 0, ""};
    int rc = 0;
    pthread_once(&schema_once, compile_schema);
    if (!schema_compiled) return gpm_error(GPM_EDATA, "%s: %s", path, schema_error);
    xmlSchemaValidCtxtPtr vc = xmlSchemaNewValidCtxt(schema_compiled);
    if (!vc) return gpm_error(GPM_ENOMEM, "%s: cannot start schema validation", path);
    xmlSchemaSetValidStructuredErrors(vc, schema_serror, &ve);
    int v = xmlSchemaValidateDoc(vc, doc);
    if (v != 0) rc = xerr_report(&ve, "does not match the gpmgm-model schema");
    xmlSchemaFreeValidCtxt(vc);
    return rc;
}

int gpm_model_parse(const char *path, const char *buf, size_t len, gpm_model_t **out)
{
    xerr_t pe = {path, 0, 0, ""};
    ld_t ld = {path, len};
    gpm_model_t *m = NULL;
    xmlDocPtr doc = NULL;
    int rc;

    *out = NULL;
    /* a BVH, an index.tsv or a clip given by mistake: say so rather than echo the XML parser */
    size_t k = len >= 3 && memcmp(buf, "\xef\xbb\xbf", 3) == 0 ? 3 : 0;
    long line = 1;
    for (; k < len && (buf[k] == ' ' || buf[k] == '\t' || buf[k] == '\r' || buf[k] == '\n'); k++) line += buf[k] == '\n';
    if (k == len || buf[k] != '<')
        return gpm_error(GPM_EDATA, "%s:%ld: not a gpmgm model file (a model is XML with root <%s>; this %s)", path,
                         line, GPM_MODEL_FORMAT, k == len ? "is empty" : "does not start with '<'");
    if (len > INT_MAX) return gpm_error(GPM_ENOMEM, "%s: %zu bytes, more than libxml2 reads", path, len);
    xmlParserCtxtPtr ctxt = xmlNewParserCtxt();
    if (!ctxt) return gpm_error(GPM_ENOMEM, "%s: cannot start the XML parser", path);
    /* Per-context handler: libxml2 hands it the parser context, which carries our state. */
    ctxt->sax->serror = parser_serror;
    ctxt->_private = &pe;
    doc = xmlCtxtReadMemory(ctxt, buf, (int)len, path, NULL, XML_PARSE_NONET | XML_PARSE_BIG_LINES);
    if (!doc || !ctxt->wellFormed || pe.have) {
        rc = xerr_report(&pe, "not well-formed XML");
        goto done;
    }
    if (doc->intSubset || doc->extSubset) {
        rc = gpm_error(GPM_EDATA, "%s:1: a DOCTYPE is not allowed in a model file", path);
        goto done;
    }
    xmlNode *root = xmlDocGetRootElement(doc);
    int version = check_root(&ld, root);
    if ((rc = version) < 0) goto done;
    if ((rc = validate(path, doc)) < 0) goto done;
    if (!(m = gpm_model_init())) {
        rc = GPM_ENOMEM;
        goto done;
    }
    m->version = version;
    rc = read_model(&ld, root, m);
done:
    if (rc < 0) gpm_model_destroy(&m);
    *out = m;
    if (doc) xmlFreeDoc(doc);
    xmlFreeParserCtxt(ctxt);
    return rc < 0 ? rc : 0;
}

int gpm_model_load(const char *path, gpm_model_t **out)
{
    char *buf;
    size_t len;
    *out = NULL;
    int rc = gpm_file_slurp(path, &buf, &len);
    if (rc < 0) return rc;
    rc = gpm_model_parse(path, buf, len, out);
    free(buf);
    return rc;
}

/* ------------------------------------------------------------------------------------------ */
/* diff */

typedef struct {
    gpm_model_diff_opts_t o;
    char *msg;
    size_t size, used;
    int count;
} dctx_t;

/* Record one difference: a line of msg (as many as fit), counted. */
static int dsay(dctx_t *d, const char *fmt, ...) GPM_FORMAT(2, 3);
static int dsay(dctx_t *d, const char *fmt, ...)
{
    d->count++;
    if (d->used && d->used + 2 < d->size) { /* lines joined by '\n', none after the last */
        d->msg[d->used++] = '\n';
        d->msg[d->used] = '\0';
    }
    if (d->size > d->used + 1) {
        va_list ap;
        va_start(ap, fmt);
        int n = vsnprintf(d->msg + d->used, d->size - d->used, fmt, ap);
        va_end(ap);
        if (n > 0) d->used += (size_t)n < d->size - d->used ? (size_t)n : d->size - d->used - 1;
    }
    return 1;
}

static void fmt_num(char *buf, size_t n, double x)
{
    if (gpm_format_double(buf, n, x) < 0) snprintf(buf, n, "%s", isnan(x) ? "nan" : x < 0 ? "-inf" : "inf");
}

static int dnum(dctx_t *d, const char *name, double a, double b)
{
    if (a == b) return 0;
    double diff = fabs(a - b);
    /* one combined tolerance, as numpy.isclose: near zero the absolute part decides */
    double lim = d->o.tol + d->o.rtol * fabs(b);
    if (!isnan(diff) && diff <= lim) return 0;
    char sa[40], sb[40];
    fmt_num(sa, sizeof sa, a);
    fmt_num(sb, sizeof sb, b);
    return dsay(d, "%s: %s vs %s (|diff| %g > %g = atol %g + rtol %g x |b|)", name, sa, sb, diff, lim, d->o.tol, d->o.rtol);
}

static int dint(dctx_t *d, const char *name, long a, long b)
{
    return a == b ? 0 : dsay(d, "%s: %ld vs %ld", name, a, b);
}

static int dstr(dctx_t *d, const char *name, const char *a, const char *b)
{
    if ((!a && !b) || (a && b && strcmp(a, b) == 0)) return 0;
    return dsay(d, "%s: %s%s%s vs %s%s%s", name, a ? "'" : "", a ? a : "(none)", a ? "'" : "",
                b ? "'" : "", b ? b : "(none)", b ? "'" : "");
}

/* Clip file names: the same file named two ways (./a.bvh, ../x/a.bvh) is the same input. */
static int dpath(dctx_t *d, const char *name, const char *a, const char *b)
{
    if ((!a && !b) || (a && b && strcmp(a, b) == 0)) return 0;
    if (a && b) {
        char *ra = realpath(a, NULL), *rb = realpath(b, NULL);
        int same = ra && rb && strcmp(ra, rb) == 0;
        free(ra);
        free(rb);
        if (same) return 0;
    }
    return dstr(d, name, a, b);
}

static int dvec(dctx_t *d, const char *name, const double *a, const double *b, int n)
{
    char nm[160];
    int n0 = d->count;
    for (int k = 0; k < n && d->count < d->o.max; k++) {
        if (a[k] == b[k]) continue;
        snprintf(nm, sizeof nm, "%s[%d]", name, k);
        dnum(d, nm, a[k], b[k]);
    }
    return d->count > n0;
}

static int dmat(dctx_t *d, const char *name, const gpm_mat_t *a, const gpm_mat_t *b)
{
    if (a->rows != b->rows || a->cols != b->cols)
        return dsay(d, "%s: %dx%d vs %dx%d", name, a->rows, a->cols, b->rows, b->cols);
    char nm[160];
    int n0 = d->count;
    for (int i = 0; i < a->rows && d->count < d->o.max; i++)
        for (int j = 0; j < a->cols && d->count < d->o.max; j++) {
            double x = GPM_AT(a, i, j), y = GPM_AT(b, i, j);
            if (x == y) continue;
            snprintf(nm, sizeof nm, "%s[%d][%d]", name, i, j);
            dnum(d, nm, x, y);
        }
    return d->count > n0;
}

/* Go on after a difference until --max of them are recorded; counts that differ compare the
 * entries both have (MIN2). */
#define DIFF(expr) do { if ((expr) && d->count >= d->o.max) return d->count; } while (0)
#define MIN2(x, y) ((x) < (y) ? (x) : (y))

static int diff_skel(dctx_t *d, const gpm_skeleton_t *a, const gpm_skeleton_t *b)
{
    char nm[96];
    if (!a || !b) return a == b ? 0 : dsay(d, "skeleton: %s vs %s", a ? "present" : "absent", b ? "present" : "absent");
    DIFF(dstr(d, "skeleton.name", a->name, b->name));
    DIFF(dint(d, "skeleton.source", a->source, b->source));
    DIFF(dint(d, "skeleton.up", a->up, b->up));
    DIFF(dnum(d, "skeleton.unit_m", a->unit_m, b->unit_m));
    DIFF(dint(d, "skeleton.njoints", a->njoints, b->njoints));
    for (int j = 0; j < MIN2(a->njoints, b->njoints); j++) {
        const gpm_joint_t *A = &a->joints[j], *B = &b->joints[j];
#define JN(field) (snprintf(nm, sizeof nm, "skeleton.joints[%d].%s", j, field), nm)
        DIFF(dstr(d, JN("name"), A->name, B->name));
        DIFF(dint(d, JN("parent"), A->parent, B->parent));
        DIFF(dint(d, JN("end_site"), A->end_site, B->end_site));
        DIFF(dint(d, JN("euler"), A->euler, B->euler));
        DIFF(dint(d, JN("nchan"), A->nchan, B->nchan));
        for (int c = 0; c < MIN2(A->nchan, B->nchan); c++) {
            snprintf(nm, sizeof nm, "skeleton.joints[%d].chan[%d]", j, c);
            if (A->chan[c] != B->chan[c]) DIFF(dsay(d, "%s: %s vs %s", nm, gpm_chan_name(A->chan[c]), gpm_chan_name(B->chan[c])));
        }
        DIFF(dvec(d, JN("offset"), A->offset, B->offset, 3));
        DIFF(dvec(d, JN("axis"), A->axis, B->axis, 9));
        for (int c = 0; c < MIN2(A->nchan, B->nchan); c++)
            for (int k = 0; k < 2; k++) {
                double x = A->limits[c][k], y = B->limits[c][k];
                if (x == y) continue;
                snprintf(nm, sizeof nm, "skeleton.joints[%d].limits[%d][%d]", j, c, k);
                DIFF(dnum(d, nm, x, y));
            }
#undef JN
    }
    return 0;
}

int gpm_model_diff_opts(const gpm_model_t *a, const gpm_model_t *b, const gpm_model_diff_opts_t *opts,
                        char *msg, size_t msgsize)
{
    dctx_t dc, *d = &dc;
    char nm[96];
    gpm_model_diff_opts_init(&dc.o);
    if (opts) dc.o = *opts;
    dc.msg = msg;
    dc.size = msgsize;
    dc.used = 0;
    dc.count = 0;
    if (msgsize) msg[0] = '\0';
    if (!a || !b || !(dc.o.tol >= 0) || !(dc.o.rtol >= 0)) return gpm_error(GPM_EUSAGE, "model diff: NULL model or bad tolerance");
    if (dc.o.max < 1) dc.o.max = 1;

    if (a->stage != b->stage)
        return dsay(d, "stage: %s vs %s", gpm_model_stage_name(a->stage) ? gpm_model_stage_name(a->stage) : "?",
                    gpm_model_stage_name(b->stage) ? gpm_model_stage_name(b->stage) : "?");
    DIFF(dnum(d, "fit.objective_start", a->fit.objective_start, b->fit.objective_start));
    DIFF(dnum(d, "fit.objective_end", a->fit.objective_end, b->fit.objective_end));
    DIFF(dint(d, "fit.iterations", a->fit.iterations, b->fit.iterations));
    if (!dc.o.ignore_provenance && a->fit.seed != b->fit.seed) DIFF(dsay(d, "fit.seed: %lu vs %lu", a->fit.seed, b->fit.seed));
    if (dc.o.provenance && !dc.o.ignore_provenance) {
        const char *ca = a->fit.command && *a->fit.command ? a->fit.command : NULL;
        const char *cb = b->fit.command && *b->fit.command ? b->fit.command : NULL;
        DIFF(dstr(d, "fit.command", ca, cb));
        DIFF(dstr(d, "fit.tool_version", a->fit.tool_version, b->fit.tool_version));
    }
    DIFF(diff_skel(d, a->skel, b->skel));

    const gpm_layout_t *La = &a->layout, *Lb = &b->layout;
    DIFF(dint(d, "layout.nfull", La->nfull, Lb->nfull));
    DIFF(dint(d, "layout.ndims", La->ndims, Lb->ndims));
    for (int k = 0; k < MIN2(La->ndims, Lb->ndims); k++) {
        snprintf(nm, sizeof nm, "layout.keep[%d]", k);
        DIFF(dint(d, nm, La->keep[k], Lb->keep[k]));
    }
    if (La->nfull > 0 && Lb->nfull > 0) {
        DIFF(dvec(d, "layout.mean", La->mean, Lb->mean, MIN2(La->nfull, Lb->nfull)));
        DIFF(dnum(d, "layout.frame_time", La->frame_time, Lb->frame_time));
        DIFF(dint(d, "layout.traj_joint", La->traj_joint, Lb->traj_joint));
    }

    DIFF(dint(d, "nseq", a->nseq, b->nseq));
    for (int s = 0; s < MIN2(a->nseq, b->nseq); s++) {
        const gpm_model_seq_t *A = &a->seq[s], *B = &b->seq[s];
#define SN(field) (snprintf(nm, sizeof nm, "seq[%d].%s", s, field), nm)
        DIFF(dstr(d, SN("action"), A->action, B->action));
        if (!dc.o.ignore_provenance) DIFF(dpath(d, SN("source"), A->source, B->source));
        DIFF(dint(d, SN("first"), A->first, B->first));
        DIFF(dint(d, SN("last"), A->last, B->last));
        DIFF(dint(d, SN("start"), A->start, B->start));
        DIFF(dint(d, SN("nframes"), A->nframes, B->nframes));
        DIFF(dnum(d, SN("source_frame_time"), A->source_frame_time, B->source_frame_time));
        DIFF(dvec(d, SN("pos"), A->origin.pos, B->origin.pos, 3));
        DIFF(dnum(d, SN("heading"), A->origin.heading, B->origin.heading));
#undef SN
    }
    DIFF(dmat(d, "Y", &a->Y, &b->Y));
    DIFF(dmat(d, "X", &a->X, &b->X));
    DIFF(dint(d, "D", a->D, b->D));
    DIFF(dvec(d, "W", a->W, b->W, MIN2(a->D, b->D)));
    DIFF(dvec(d, "theta", a->theta, b->theta, 3));
    DIFF(dvec(d, "thetad", a->thetad, b->thetad, 4));
    DIFF(dnum(d, "lambda", a->lambda, b->lambda));
    DIFF(dint(d, "sparse.approx", a->approx, b->approx));
    DIFF(dmat(d, "sparse.U", &a->U, &b->U));
    DIFF(dmat(d, "sparse.Ud", &a->Ud, &b->Ud));

    DIFF(dint(d, "nendpoints", a->nendpoints, b->nendpoints));
    for (int e = 0; e < MIN2(a->nendpoints, b->nendpoints); e++) {
        const gpm_model_endpoint_t *A = &a->endpoints[e], *B = &b->endpoints[e];
#define EN(field) (snprintf(nm, sizeof nm, "endpoints[%d].%s", e, field), nm)
        DIFF(dint(d, EN("a"), A->a, B->a));
        DIFF(dint(d, EN("i"), A->i, B->i));
        DIFF(dint(d, EN("b"), A->b, B->b));
        DIFF(dint(d, EN("j"), A->j, B->j));
        DIFF(dnum(d, EN("cost"), A->cost, B->cost));
#undef EN
    }
    DIFF(dint(d, "nconstraints", a->nconstraints, b->nconstraints));
    for (int c = 0; c < MIN2(a->nconstraints, b->nconstraints); c++) {
        const gpm_model_constraint_t *A = &a->constraints[c], *B = &b->constraints[c];
#define CN(field) (snprintf(nm, sizeof nm, "constraints[%d].%s", c, field), nm)
        DIFF(dint(d, CN("r0"), A->r0, B->r0));
        DIFF(dint(d, CN("r1"), A->r1, B->r1));
        DIFF(dnum(d, CN("weight"), A->weight, B->weight));
#undef CN
    }
    DIFF(dint(d, "ncandidates", a->ncandidates, b->ncandidates));
    for (int c = 0; c < MIN2(a->ncandidates, b->ncandidates); c++) {
        const gpm_model_candidate_t *A = &a->candidates[c], *B = &b->candidates[c];
#define KN(field) (snprintf(nm, sizeof nm, "candidates[%d].%s", c, field), nm)
        DIFF(dint(d, KN("endpoint"), A->endpoint, B->endpoint));
        DIFF(dint(d, KN("from_offset"), A->from_offset, B->from_offset));
        DIFF(dint(d, KN("to_offset"), A->to_offset, B->to_offset));
        DIFF(dint(d, KN("length"), A->length, B->length));
        DIFF(dstr(d, KN("method"), A->method, B->method));
        DIFF(dmat(d, KN("poses"), &A->poses, &B->poses));
        DIFF(dmat(d, KN("latent"), &A->latent, &B->latent));
#undef KN
    }
    DIFF(dint(d, "npaths", a->npaths, b->npaths));
    for (int p = 0; p < MIN2(a->npaths, b->npaths); p++) {
        const gpm_model_path_t *A = &a->paths[p], *B = &b->paths[p];
#define PN(field) (snprintf(nm, sizeof nm, "paths[%d].%s", p, field), nm)
        DIFF(dint(d, PN("from"), A->from, B->from));
        DIFF(dint(d, PN("to"), A->to, B->to));
        DIFF(dint(d, PN("rank"), A->rank, B->rank));
        DIFF(dnum(d, PN("cost"), A->cost, B->cost));
        DIFF(dint(d, PN("nnodes"), A->nnodes, B->nnodes));
        for (int k = 0; k < MIN2(A->nnodes, B->nnodes); k++) {
            snprintf(nm, sizeof nm, "paths[%d].nodes[%d]", p, k);
            DIFF(dint(d, nm, A->nodes[k], B->nodes[k]));
        }
        DIFF(dmat(d, PN("points"), &A->points, &B->points));
#undef PN
    }
    if (a->stage >= GPM_STAGE_REFIT) {
        const gpm_model_refit_t *A = &a->refit, *B = &b->refit;
        DIFF(dint(d, "refit.base", A->nbase, B->nbase));
        DIFF(dmat(d, "refit.Y", &A->Y, &B->Y));
        DIFF(dmat(d, "refit.X", &A->X, &B->X));
        DIFF(dvec(d, "refit.W", A->W, B->W, MIN2(A->Y.cols, B->Y.cols)));
        DIFF(dvec(d, "refit.theta", A->theta, B->theta, 3));
        DIFF(dvec(d, "refit.thetad", A->thetad, B->thetad, 4));
        DIFF(dnum(d, "refit.lambda", A->lambda, B->lambda));
    }
    return d->count;
}

void gpm_model_diff_opts_init(gpm_model_diff_opts_t *o)
{
    o->tol = 0;
    o->rtol = 0;
    o->provenance = 0;
    o->ignore_provenance = 0;
    o->max = 1;
}

int gpm_model_diff(const gpm_model_t *a, const gpm_model_t *b, double tol, char *msg, size_t msgsize)
{
    gpm_model_diff_opts_t o;
    gpm_model_diff_opts_init(&o);
    o.tol = tol;
    return gpm_model_diff_opts(a, b, &o, msg, msgsize);
}

int gpm_model_seq_frame(const gpm_model_seq_t *S, double frame_time, int row, int *frame, double *seconds)
{
    double f, sft = S->source_frame_time;
    int estimate = 0;
    if (S->first >= 1 && sft > 0 && frame_time > 0) {
        f = S->first + row * frame_time / sft;
    } else if (S->first >= 1 && S->last > S->first && S->nframes >= 2) {
        f = S->first + (double)row * (S->last - S->first) / (S->nframes - 1);
        sft = (S->nframes - 1) * frame_time / (S->last - S->first);
        estimate = S->last - S->first + 1 != S->nframes;
    } else {
        f = row + 1;
        sft = frame_time;
    }
    long n = lround(f);
    if (S->first >= 1 && S->last >= S->first) n = n < S->first ? S->first : n > S->last ? S->last : n;
    *frame = (int)n;
    if (seconds) *seconds = (n - 1) * (sft > 0 ? sft : 0);
    return estimate;
}

int gpm_model_seq_row(const gpm_model_seq_t *S, double frame_time, int frame)
{
    double r;
    if (S->nframes < 1) return -1;
    if (S->first >= 1 && S->last >= S->first) {
        if (frame < S->first || frame > S->last) return -1;
        if (S->source_frame_time > 0 && frame_time > 0) r = (frame - S->first) * S->source_frame_time / frame_time;
        else if (S->last > S->first) r = (double)(frame - S->first) * (S->nframes - 1) / (S->last - S->first);
        else r = 0;
    } else {
        if (frame < 1 || frame > S->nframes) return -1;
        r = frame - 1;
    }
    long k = lround(r);
    return (int)(k < 0 ? 0 : k > S->nframes - 1 ? S->nframes - 1 : k);
}
