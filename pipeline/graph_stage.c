/* graph_stage.c: the graph stage, GPMGM eq. (2) and the observation-space baseline (see
 * graph_stage.h for the exact definitions). */
#include "graph_stage.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "contact.h"
#include "eval.h"
#include "gp.h"
#include "model_lookup.h"
#include "prior.h"

int gpm_stage_graph_variance(const gpm_model_t *m, int S, const gpm_mat_t *P, double *sigma2)
{
    int *rows = NULL, n = 0, rc;
    gpm_mat_t XS = GPM_MAT_INIT, YS = GPM_MAT_INIT, mean = GPM_MAT_INIT;
    gpm_gp_t *gp = NULL;
    double *mu = NULL;
    if (m->Y.rows != m->X.rows || m->Y.cols < 1)
        return gpm_error(GPM_EUSAGE, "graph: the model holds no training poses (Y), the variance over S needs them");
    if (P->cols != m->X.cols)
        return gpm_error(GPM_EUSAGE, "graph: points have %d columns, X has %d", P->cols, m->X.cols);
    if ((rc = gpm_model_sample_rows(m, S, &rows, &n)) < 0) return rc;
    if (n == 0) {
        for (int r = 0; r < P->rows; r++) sigma2[r] = m->theta[1];
        free(rows);
        return 0;
    }
    rc = GPM_ENOMEM;
    if (!(mu = gpm_malloc((size_t)m->Y.cols, sizeof(double)))) goto done;
    gpm_model_pose_mean(&m->Y, mu);
    if ((rc = gpm_mat_init(&XS, n, m->X.cols)) < 0 || (rc = gpm_mat_init(&YS, n, m->Y.cols)) < 0) goto done;
    for (int k = 0; k < n; k++) {
        for (int d = 0; d < m->X.cols; d++) GPM_AT(&XS, k, d) = GPM_AT(&m->X, rows[k], d);
        for (int d = 0; d < m->Y.cols; d++) GPM_AT(&YS, k, d) = GPM_AT(&m->Y, rows[k], d) - mu[d];
    }
    gpm_kernel_t k = {GPM_KERNEL_RBF, {m->theta[0], m->theta[1], m->theta[2], 0}};
    if ((rc = gpm_gp_init(&gp, &k, &XS, &YS)) < 0) goto done;
    rc = gpm_gp_predict(gp, P, &mean, sigma2);
done:
    if (rc < 0) gpm_error_wrap(rc, "graph: GP variance over the %d samples of S", n);
    gpm_gp_destroy(gp);
    gpm_mat_destroy(&mean);
    gpm_mat_destroy(&XS);
    gpm_mat_destroy(&YS);
    free(mu);
    free(rows);
    return rc;
}

int gpm_pointcloud_distance(const double *p, const double *q, int n, int up, double *d)
{
    if (up < 0 || up > 2 || n < 0) return gpm_error(GPM_EUSAGE, "point cloud: up axis %d, %d points", up, n);
    *d = 0;
    if (n == 0) return 0;
    const int f = (up + 1) % 3, l = (up + 2) % 3;
    double pf = 0, pl = 0, qf = 0, ql = 0;
    for (int k = 0; k < n; k++) {
        pf += p[3 * k + f];
        pl += p[3 * k + l];
        qf += q[3 * k + f];
        ql += q[3 * k + l];
    }
    pf /= n, pl /= n, qf /= n, ql /= n;
    /* centred planar coordinates a (of p) and b (of q): rotating b by theta gives
     * a.Rb = cos(theta) C + sin(theta) S, maximal at sqrt(C^2 + S^2) */
    double sq = 0, C = 0, S = 0, h = 0;
    for (int k = 0; k < n; k++) {
        double a1 = p[3 * k + f] - pf, a2 = p[3 * k + l] - pl;
        double b1 = q[3 * k + f] - qf, b2 = q[3 * k + l] - ql;
        double du = p[3 * k + up] - q[3 * k + up];
        h += du * du;
        sq += a1 * a1 + a2 * a2 + b1 * b1 + b2 * b2;
        C += a1 * b1 + a2 * b2;
        S += a2 * b1 - a1 * b2;
    }
    double v = (h + sq - 2 * sqrt(C * C + S * S)) / n;
    *d = v > 0 ? v : 0; /* rounding can leave a tiny negative for congruent clouds */
    return 0;
}

/* World joint positions (njoints x 3 per frame) of rows r0 .. r0+nr-1 of Y, placed at the origin. */
static int window_cloud(const gpm_model_t *m, const gpm_mat_t *Y, int r0, int nr, double **out)
{
    gpm_clip_t *clip = NULL;
    gpm_seq_start_t st;
    memset(&st, 0, sizeof st);
    *out = NULL;
    int rc = gpm_feature_decode(&m->layout, m->skel, Y, r0, nr, &st, &clip);
    if (rc < 0) return rc;
    int nj = clip->skel->njoints;
    double *pos = gpm_malloc((size_t)nr * (size_t)nj * 3 + 1, sizeof(double));
    if (!pos) {
        gpm_clip_destroy(clip);
        return GPM_ENOMEM;
    }
    for (int t = 0; t < nr; t++)
        gpm_skeleton_fk(clip->skel, clip->data + (size_t)t * (size_t)clip->skel->nchan,
                        pos + (size_t)t * (size_t)nj * 3, NULL);
    gpm_clip_destroy(clip);
    *out = pos;
    return nj;
}

int gpm_stage_seam_cost(const gpm_model_t *m, const gpm_mat_t *P, int p, const gpm_mat_t *Q, int q,
                        int w, double *cost)
{
    *cost = INFINITY;
    if (P->cols != Q->cols || p < 0 || p >= P->rows || q < 0 || q >= Q->rows || w < 1)
        return gpm_error(GPM_EUSAGE, "seam: rows %d of %d and %d of %d, window %d", p, P->rows, q,
                         Q->rows, w);
    /* t runs over [t0, t1] with P[p+1+t] and Q[q+t] both present */
    int t0 = -w, t1 = w - 1;
    if (p + 1 + t0 < 0) t0 = -(p + 1);
    if (q + t0 < 0) t0 = -q;
    if (p + 1 + t1 > P->rows - 1) t1 = P->rows - 2 - p;
    if (q + t1 > Q->rows - 1) t1 = Q->rows - 1 - q;
    int pa = p + 1 + t0, qa = q + t0, n = t1 - t0 + 1;
    if (n < 1) { /* no overlap: compare the two seam poses themselves */
        pa = p;
        qa = q;
        n = 1;
    }
    if (!m->skel || m->layout.nfull == 0) {
        double s = 0;
        for (int t = 0; t < n; t++)
            for (int d = 0; d < P->cols; d++) {
                double df = GPM_AT(P, pa + t, d) - GPM_AT(Q, qa + t, d);
                s += df * df;
            }
        *cost = s / n;
        return 0;
    }
    double *cp = NULL, *cq = NULL;
    int rc, nj = window_cloud(m, P, pa, n, &cp);
    if (nj < 0) return nj;
    if ((rc = window_cloud(m, Q, qa, n, &cq)) < 0) {
        free(cp);
        return rc;
    }
    rc = gpm_pointcloud_distance(cp, cq, n * nj, m->skel->up, cost);
    free(cp);
    free(cq);
    return rc;
}

/* ------------------------------------------------------------------------------------------ */

int gpm_stage_kovar_cost(const gpm_model_t *m, int a, int fa, int b, int fb, int n, double *cost)
{
    *cost = INFINITY;
    if (a < 0 || a >= m->nseq || b < 0 || b >= m->nseq || n < 0)
        return gpm_error(GPM_EUSAGE, "kovar: sequences %d, %d, window %d", a, b, n);
    const gpm_model_seq_t *A = &m->seq[a], *B = &m->seq[b];
    if (fa < 0 || fa >= A->nframes || fb < 0 || fb >= B->nframes)
        return gpm_error(GPM_EUSAGE, "kovar: frame %d of %d or %d of %d outside", fa, A->nframes, fb, B->nframes);
    int w = n > 0 ? n : 1, rc;
    gpm_mat_t PA = GPM_MAT_INIT, PB = GPM_MAT_INIT;
    if ((rc = gpm_mat_init(&PA, w, m->Y.cols)) < 0 || (rc = gpm_mat_init(&PB, w, m->Y.cols)) < 0) goto done;
    for (int t = 0; t < w; t++) {
        /* the frames the blend mixes, clamped into the sequences as interpolate does */
        int ra = fa + t, rb = n > 0 ? fb - n + 1 + t : fb;
        ra = ra < 0 ? 0 : ra >= A->nframes ? A->nframes - 1 : ra;
        rb = rb < 0 ? 0 : rb >= B->nframes ? B->nframes - 1 : rb;
        for (int d = 0; d < m->Y.cols; d++) {
            GPM_AT(&PA, t, d) = GPM_AT(&m->Y, A->start + ra, d);
            GPM_AT(&PB, t, d) = GPM_AT(&m->Y, B->start + rb, d);
        }
    }
    if (!m->skel || m->layout.nfull == 0) {
        double s = 0;
        for (int t = 0; t < w; t++)
            for (int d = 0; d < m->Y.cols; d++) {
                double df = GPM_AT(&PA, t, d) - GPM_AT(&PB, t, d);
                s += df * df;
            }
        *cost = s / w;
        rc = 0;
        goto done;
    }
    double *ca = NULL, *cb = NULL;
    int nj = window_cloud(m, &PA, 0, w, &ca);
    if (nj < 0) {
        rc = nj;
        goto done;
    }
    if ((rc = window_cloud(m, &PB, 0, w, &cb)) >= 0) rc = gpm_pointcloud_distance(ca, cb, w * nj, m->skel->up, cost);
    free(ca);
    free(cb);
done:
    gpm_mat_destroy(&PA);
    gpm_mat_destroy(&PB);
    return rc;
}

typedef struct {
    gpm_model_path_t *a;
    size_t n, cap;
} pathvec_t;

static void pathvec_free(pathvec_t *v)
{
    for (size_t k = 0; k < v->n; k++) {
        free(v->a[k].nodes);
        gpm_mat_destroy(&v->a[k].points);
    }
    free(v->a);
    v->a = NULL;
    v->n = v->cap = 0;
}

/* Append a path over P's rows nodes[0..nn-1] (copied). */
static int pathvec_push(pathvec_t *v, const gpm_mat_t *P, int from, int to, double cost,
                        const int *nodes, int nn)
{
    if (v->n == v->cap) {
        size_t nc = v->cap ? 2 * v->cap : 32;
        gpm_model_path_t *t = gpm_realloc(v->a, nc, sizeof *t);
        if (!t) return GPM_ENOMEM;
        v->a = t;
        v->cap = nc;
    }
    gpm_model_path_t *r = &v->a[v->n];
    memset(r, 0, sizeof *r);
    r->from = from;
    r->to = to;
    r->cost = cost;
    r->nnodes = nn;
    if (!(r->nodes = gpm_malloc((size_t)nn + 1, sizeof(int)))) return GPM_ENOMEM;
    memcpy(r->nodes, nodes, (size_t)nn * sizeof(int));
    int rc = gpm_mat_init(&r->points, nn, P->cols);
    if (rc < 0) {
        free(r->nodes);
        return rc;
    }
    for (int d = 0; d < P->cols; d++)
        for (int k = 0; k < nn; k++) GPM_AT(&r->points, k, d) = GPM_AT(P, nodes[k], d);
    v->n++;
    return 0;
}

static int first_node(const gpm_model_path_t *p) { return p->nnodes ? p->nodes[0] : -1; }
static int last_node(const gpm_model_path_t *p) { return p->nnodes ? p->nodes[p->nnodes - 1] : -1; }

/* (from, to, cost, start, end) with the position as the last key (qsort is not stable). */
typedef struct {
    const gpm_model_path_t *a;
    size_t idx;
} pref_t;

static int cmp_pref(const void *xa, const void *xb)
{
    const pref_t *ra = xa, *rb = xb;
    const gpm_model_path_t *a = &ra->a[ra->idx], *b = &rb->a[rb->idx];
    if (a->from != b->from) return a->from < b->from ? -1 : 1;
    if (a->to != b->to) return a->to < b->to ? -1 : 1;
    if (a->cost != b->cost) return a->cost < b->cost ? -1 : 1;
    if (first_node(a) != first_node(b)) return first_node(a) < first_node(b) ? -1 : 1;
    if (last_node(a) != last_node(b)) return last_node(a) < last_node(b) ? -1 : 1;
    return (ra->idx > rb->idx) - (ra->idx < rb->idx);
}

/* Sort v by (from, to, cost, start, end, position) and number the ranks within (from, to). */
static int sort_and_rank(pathvec_t *v)
{
    if (v->n == 0) return 0;
    pref_t *r = gpm_malloc(v->n, sizeof *r);
    gpm_model_path_t *o = gpm_malloc(v->n, sizeof *o);
    if (!r || !o) {
        free(r);
        free(o);
        return GPM_ENOMEM;
    }
    for (size_t k = 0; k < v->n; k++) r[k] = (pref_t){v->a, k};
    qsort(r, v->n, sizeof *r, cmp_pref);
    for (size_t k = 0; k < v->n; k++) o[k] = v->a[r[k].idx];
    for (size_t k = 0; k < v->n; k++)
        o[k].rank = (k > 0 && o[k].from == o[k - 1].from && o[k].to == o[k - 1].to) ? o[k - 1].rank + 1 : 0;
    free(r);
    free(v->a);
    v->a = o;
    v->cap = v->n;
    return 0;
}

/* Move v into m->paths (replacing any) and raise the stage. */
static void paths_install(gpm_model_t *m, pathvec_t *v, gpm_stage_t stage)
{
    for (int k = 0; k < m->npaths; k++) {
        free(m->paths[k].nodes);
        gpm_mat_destroy(&m->paths[k].points);
    }
    free(m->paths);
    m->paths = v->n ? v->a : NULL;
    m->npaths = (int)v->n;
    if (!v->n) free(v->a);
    v->a = NULL;
    v->n = v->cap = 0;
    m->stage = stage;
}

/* Search result order within one end point: (cost, start, end). */
static int cmp_mpath(const void *xa, const void *xb)
{
    const gpm_mgraph_path_t *a = *(const gpm_mgraph_path_t *const *)xa, *b = *(const gpm_mgraph_path_t *const *)xb;
    if (a->cost != b->cost) return a->cost < b->cost ? -1 : 1;
    if (a->start != b->start) return a->start < b->start ? -1 : 1;
    return (a->end > b->end) - (a->end < b->end);
}

/* The sample rows a path through candidate c leaves from and enters (graph_stage.h): frame
 * fa - 1 of the source sequence and fb + 1 of the target, where the candidate's first pose is
 * frame fa = i + from_offset and its last is fb = j + to_offset (interpolate.h); fa or fb itself
 * when the neighbour is outside the sequence or the S window. -1 when fa or fb is outside its
 * sequence. */
static void candidate_ends(const gpm_model_t *m, int c, int S, int *src, int *dst)
{
    const gpm_model_candidate_t *C = &m->candidates[c];
    const gpm_model_endpoint_t *E = &m->endpoints[C->endpoint];
    int fa = E->i + C->from_offset, fb = E->j + C->to_offset;
    int na = m->seq[E->a].nframes, nb = m->seq[E->b].nframes;
    *src = *dst = -1;
    if (fa < 0 || fa >= na || fb < 0 || fb >= nb) return;
    if (fa - 1 >= 0 && fa - 1 >= E->i - S) fa--;
    if (fb + 1 < nb && fb + 1 <= E->j + S) fb++;
    *src = m->seq[E->a].start + fa;
    *dst = m->seq[E->b].start + fb;
}

/* The guaranteed segments (graph_stage.h) as directed (from, to) pairs into extra: for each
 * candidate, its source sample -> its first point, its consecutive points, its last point -> its
 * target sample (a zero-length candidate: source -> target). Returns the number of pairs. */
/* An end point's sample window as rows [*r0, *r1), without the min_action margins at the clip's
 * ends (pipeline.h): a path never starts or ends where its action would not be on screen. */
static void action_window(const gpm_model_t *m, const gpm_pipeline_opts_t *o, int s, int f, int *r0, int *r1)
{
    int mg = gpm_pipeline_min_action(m, o, s);
    gpm_model_window_rows(m, s, f, o->S, r0, r1);
    int lo = m->seq[s].start + mg, hi = m->seq[s].start + m->seq[s].nframes - mg;
    if (*r0 < lo) *r0 = lo;
    if (*r1 > hi) *r1 = hi;
    if (*r1 < *r0) *r1 = *r0;
}

/* Pose row of augmented node `node` (a sample row of Y, or a candidate's pose row; off from
 * gpm_model_candidate_offsets) into out (Y.cols values). */
static void node_pose(const gpm_model_t *m, const int *off, int node, double *out)
{
    const gpm_mat_t *M = &m->Y;
    int r = node;
    if (node >= m->X.rows) {
        int lo = 0, hi = m->ncandidates - 1;
        while (lo < hi) { /* the last candidate whose offset is <= node */
            int mid = (lo + hi + 1) / 2;
            if (off[mid] <= node) lo = mid;
            else hi = mid - 1;
        }
        M = &m->candidates[lo].poses;
        r = node - off[lo];
    }
    for (int d = 0; d < M->cols; d++) out[d] = GPM_AT(M, r, d);
}

/* What a path is ranked on for smoothness: each joint's angular acceleration (eval's smoothness
 * figure, ii in eval.h) over that joint's p99 in the sequences, the root left out as eval leaves
 * it out of the written clips (its rotation carries the heading). Differences of the raw exp-map
 * dims were used first: a candidate's slerped exp maps can sit on another branch (|v| vs
 * |v| - 2 pi) than the sample frame before them, and on Bandai walk + run + turn half the paths
 * then scored ~64x p99 for a rotation that did not move, so the choice among them was noise. */
typedef struct {
    gpm_rotdims_t *rd;
    int nrot;
    double *ref;          /* nrot: p99 of the joint's acceleration, radians per frame^2 */
    double *vref;         /* nrot: p99 of its angular speed, radians per frame */
    double *pose, *rot;   /* work: one pose row; 3 frames x nrot rotations */
} accel_ref_t;

static void accel_ref_free(accel_ref_t *A)
{
    free(A->rd);
    free(A->ref);
    free(A->vref);
    free(A->pose);
    free(A->rot);
}

/* Every joint's rotation of frame slot (0..2) from the pose of node. */
static void slot_rots(const gpm_model_t *m, const int *off, accel_ref_t *A, int slot, int node)
{
    node_pose(m, off, node, A->pose);
    for (int i = 0; i < A->nrot; i++) gpm_eval_pose_rot(&A->rd[i], A->pose, A->rot + ((size_t)slot * A->nrot + i) * 9);
}

/* Joint i's acceleration |w(b -> c) - w(a -> b)| over the frames in slots a, b, c. */
static double slot_accel(const accel_ref_t *A, int i, int a, int b, int c)
{
    double w0[3], w1[3];
    gpm_eval_body_velocity(A->rot + ((size_t)a * A->nrot + i) * 9, A->rot + ((size_t)b * A->nrot + i) * 9, w0);
    gpm_eval_body_velocity(A->rot + ((size_t)b * A->nrot + i) * 9, A->rot + ((size_t)c * A->nrot + i) * 9, w1);
    double d0 = w1[0] - w0[0], d1 = w1[1] - w0[1], d2 = w1[2] - w0[2];
    return sqrt(d0 * d0 + d1 * d1 + d2 * d2);
}

/* Joint i's angular speed from the frame in slot a to the one in slot b. */
static double slot_speed(const accel_ref_t *A, int i, int a, int b)
{
    double w[3];
    gpm_eval_body_velocity(A->rot + ((size_t)a * A->nrot + i) * 9, A->rot + ((size_t)b * A->nrot + i) * 9, w);
    return sqrt(w[0] * w[0] + w[1] * w[1] + w[2] * w[2]);
}

/* The joints (without the root) and their p99 accelerations over the sequences' own frames. */
static int accel_reference(const gpm_model_t *m, accel_ref_t *A)
{
    int rc, nr = 0;
    memset(A, 0, sizeof *A);
    if (!m->skel || m->layout.nfull == 0) return 0; /* a matrix fit: no joints, no term */
    if ((rc = gpm_eval_rot_dims(m, &A->rd, &nr)) < 0) return rc;
    for (int i = 0; i < nr; i++)
        if (A->rd[i].joint != m->layout.traj_joint) A->rd[A->nrot++] = A->rd[i];
    double *v = gpm_malloc((size_t)m->Y.rows * (size_t)(A->nrot + 1) + 1, sizeof *v);
    A->ref = gpm_malloc((size_t)A->nrot + 1, sizeof *A->ref);
    A->vref = gpm_malloc((size_t)A->nrot + 1, sizeof *A->vref);
    A->pose = gpm_malloc((size_t)m->Y.cols + 1, sizeof *A->pose);
    A->rot = gpm_malloc(3 * (size_t)A->nrot * 9 + 1, sizeof *A->rot);
    if (!v || !A->ref || !A->vref || !A->pose || !A->rot) {
        free(v);
        accel_ref_free(A);
        return GPM_ENOMEM;
    }
    int n = 0;
    for (int q = 0; q < m->nseq; q++) /* v: n frames x nrot accelerations */
        for (int t = 1; t + 1 < m->seq[q].nframes; t++, n++) {
            int r = m->seq[q].start + t;
            for (int k = 0; k < 3; k++) slot_rots(m, NULL, A, k, r - 1 + k);
            for (int i = 0; i < A->nrot; i++) v[(size_t)i * m->Y.rows + n] = slot_accel(A, i, 0, 1, 2);
        }
    for (int i = 0; i < A->nrot; i++) {
        double p = gpm_percentile(v + (size_t)i * m->Y.rows, n, 99);
        A->ref[i] = p > 0 ? p : 0;
    }
    n = 0;
    for (int q = 0; q < m->nseq; q++) /* v: n steps x nrot speeds */
        for (int t = 0; t + 1 < m->seq[q].nframes; t++, n++) {
            int r = m->seq[q].start + t;
            for (int k = 0; k < 2; k++) slot_rots(m, NULL, A, k, r + k);
            for (int i = 0; i < A->nrot; i++) v[(size_t)i * m->Y.rows + n] = slot_speed(A, i, 0, 1);
        }
    for (int i = 0; i < A->nrot; i++) {
        double p = gpm_percentile(v + (size_t)i * m->Y.rows, n, 99);
        A->vref[i] = p > 0 ? p : 0;
    }
    free(v);
    return 0;
}

/* The largest joint acceleration along a path over the joint's p99, and the joint speed over
 * the path's two seams (its first and last step, eval's seam steps) over the joint's p99 speed:
 * the path is extended by the sample frame before its first node and after its last one (in
 * their sequences, the frames the exported clip plays there), so every acceleration eval takes
 * at a seam is ranked too. */
static double path_accel(const gpm_model_t *m, const int *off, accel_ref_t *A, const int *nodes, int n)
{
    double best = 0;
    int f0, f1;
    int s0 = gpm_model_row_seq(m, nodes[0], &f0), s1 = gpm_model_row_seq(m, nodes[n - 1], &f1);
    int pre = s0 >= 0 && f0 > 0, post = s1 >= 0 && f1 + 1 < m->seq[s1].nframes;
    /* the extended frame list: [nodes[0] - 1], nodes, [nodes[n-1] + 1]; a ring of 3 slots */
    int ne = n + pre + post;
    if (ne < 2 || A->nrot == 0) return 0;
    for (int k = 0; k < ne; k++) {
        int node = k < pre ? nodes[0] - 1 : k - pre < n ? nodes[k - pre] : nodes[n - 1] + 1;
        slot_rots(m, off, A, k % 3, node);
        if (k < 1) continue;
        int step = k - 1 - pre; /* the path's step from node `step` to `step + 1` */
        if (n >= 2 && (step == 0 || step == n - 2))
            for (int i = 0; i < A->nrot; i++) {
                if (!(A->vref[i] > 0)) continue;
                double w = slot_speed(A, i, (k - 1) % 3, k % 3) / A->vref[i];
                if (w > best) best = w;
            }
        if (k < 2) continue;
        for (int i = 0; i < A->nrot; i++) {
            if (!(A->ref[i] > 0)) continue;
            double a = slot_accel(A, i, (k - 2) % 3, (k - 1) % 3, k % 3) / A->ref[i];
            if (a > best) best = a;
        }
    }
    return best;
}

/* (start, end, cost, n_nodes) order, as the search returns its results plus a stable tie-break. */
static int cmp_by_start(const void *xa, const void *xb)
{
    const gpm_mgraph_path_t *a = xa, *b = xb;
    if (a->start != b->start) return a->start < b->start ? -1 : 1;
    if (a->end != b->end) return a->end < b->end ? -1 : 1;
    if (a->cost != b->cost) return a->cost < b->cost ? -1 : 1;
    if (a->n_nodes != b->n_nodes) return a->n_nodes < b->n_nodes ? -1 : 1;
    for (int k = 0; k < a->n_nodes; k++)
        if (a->nodes[k] != b->nodes[k]) return a->nodes[k] < b->nodes[k] ? -1 : 1;
    return 0;
}

static size_t guaranteed_segments(const gpm_model_t *m, int S, const int *off, int *extra)
{
    size_t nx = 0;
    for (int c = 0; c < m->ncandidates; c++) {
        const int len = m->candidates[c].length;
        int src, dst;
        candidate_ends(m, c, S, &src, &dst);
        if (len == 0) {
            if (src >= 0 && dst >= 0 && src != dst) {
                extra[2 * nx] = src;
                extra[2 * nx + 1] = dst;
                nx++;
            }
            continue;
        }
        if (src >= 0) {
            extra[2 * nx] = src;
            extra[2 * nx + 1] = off[c];
            nx++;
        }
        for (int t = 0; t + 1 < len; t++) {
            extra[2 * nx] = off[c] + t;
            extra[2 * nx + 1] = off[c] + t + 1;
            nx++;
        }
        if (dst >= 0) {
            extra[2 * nx] = off[c] + len - 1;
            extra[2 * nx + 1] = dst;
            nx++;
        }
    }
    return nx;
}

/* The latent motion graph over P with the guaranteed segments extra[0..nx). */
static int build_graph(const gpm_model_t *m, const gpm_pipeline_opts_t *o, const gpm_mat_t *P,
                       const double *sigma2, const int *extra, size_t nx, gpm_mgraph_t **mg)
{
    const int N = m->X.rows;
    int rc, *group = NULL, *act = NULL;
    /* Each action's samples form a group, and interpolated points take part only through their
     * guaranteed segments: a transition leaves a sample by a candidate's first point, runs along
     * that candidate frame by frame and enters the target by its last point, so eq. (2) chooses
     * among whole candidates and the sample frames around them. Neighbourhoods among the
     * interpolated points were allowed at first: the projected points of neighbouring candidates
     * (and of one candidate's far-apart frames) lie close in latent space but their poses do not,
     * and eval measured seams 7-40x the source clips' 99th-percentile joint velocity on paths that
     * hopped or skipped. */
    group = gpm_malloc((size_t)P->rows + 1, sizeof(int));
    act = gpm_malloc((size_t)m->nseq + 1, sizeof(int));
    if (!group || !act) { rc = GPM_ENOMEM; goto done; }
    if ((rc = gpm_model_seq_actions(m, act)) < 0) goto done;
    /* --graph free: the paper's graph, any nearby points join */
    for (int p = N; p < P->rows; p++) group[p] = o->graph_free ? -1 : GPM_MGRAPH_EXTRA_ONLY;
    for (int s = 0; s < m->nseq; s++)
        for (int t = 0; t < m->seq[s].nframes; t++) group[m->seq[s].start + t] = o->graph_free ? -1 : act[s];
    /* a candidate blends its source into its target: it is played forwards only */
    gpm_mgraph_opts_t gopt = o->graph;
    gopt.extra_directed = 1;
    if ((rc = gpm_mgraph_build_extra(mg, P, sigma2, &gopt, extra, nx, group)) < 0) goto done;
    gpm_log(GPM_LOG_INFO, "graph: %d points, %d segments, %zu junctions, %d end points", P->rows,
            gpm_mgraph_n_segments(*mg), gpm_mgraph_n_junctions(*mg), m->nendpoints);
done:
    free(group);
    free(act);
    return rc;
}

/* One Dijkstra per distinct start row, towards the union of the end windows of every end point
 * whose start window holds it: the shortest path of a (start, end) pair does not depend on the
 * end point, and end points of one sequence pair share most of their windows. *all receives the
 * *nall results ordered by (start, end) (free with gpm_mgraph_paths_free). */
static int search_starts(const gpm_model_t *m, const gpm_pipeline_opts_t *o, const gpm_mgraph_t *mg,
                         gpm_mgraph_path_t **all, size_t *nall)
{
    const int N = m->X.rows;
    int rc = GPM_ENOMEM, *ends = gpm_malloc((size_t)N + 1, sizeof(int));
    unsigned char *is_start = gpm_calloc((size_t)N + 1, 1), *is_end = gpm_calloc((size_t)N + 1, 1);
    gpm_mgraph_path_t *res = NULL;
    size_t nres = 0, capall = 0;
    *all = NULL;
    *nall = 0;
    if (!ends || !is_start || !is_end) goto done;
    for (int e = 0; e < m->nendpoints; e++) {
        int r0, r1;
        action_window(m, o, m->endpoints[e].a, m->endpoints[e].i, &r0, &r1);
        for (int r = r0; r < r1; r++) is_start[r] = 1;
    }
    for (int r = 0; r < N; r++) {
        if (!is_start[r]) continue;
        int ne = 0;
        memset(is_end, 0, (size_t)N);
        for (int e = 0; e < m->nendpoints; e++) {
            const gpm_model_endpoint_t *E = &m->endpoints[e];
            int a0, a1, b0, b1;
            action_window(m, o, E->a, E->i, &a0, &a1);
            if (r < a0 || r >= a1) continue;
            action_window(m, o, E->b, E->j, &b0, &b1);
            for (int t = b0; t < b1; t++) is_end[t] = 1;
        }
        for (int t = 0; t < N; t++)
            if (is_end[t]) ends[ne++] = t;
        if ((rc = gpm_mgraph_search(mg, &r, 1, ends, ne, &res, &nres)) < 0) goto done;
        if (*nall + nres > capall) {
            size_t nc = capall ? capall : 256;
            while (nc < *nall + nres) nc *= 2;
            gpm_mgraph_path_t *t = gpm_realloc(*all, nc, sizeof *t);
            if (!t) {
                rc = GPM_ENOMEM;
                goto done;
            }
            *all = t;
            capall = nc;
        }
        if (nres) memcpy(*all + *nall, res, nres * sizeof *res); /* node arrays change owner */
        *nall += nres;
        free(res);
        res = NULL;
        nres = 0;
    }
    rc = 0;
done:
    gpm_mgraph_paths_free(res, nres);
    free(ends);
    free(is_start);
    free(is_end);
    return rc;
}

/* Per end point, the GPM_GRAPH_KEEP_PER_ENDPOINT cheapest of the searched paths from its start
 * window into its end window (all[0..nall) ordered by start), skipping (start, end) pairs an
 * earlier end point of the same sequence pair took, into out. */
static int keep_per_endpoint(const gpm_model_t *m, const gpm_pipeline_opts_t *o, const gpm_mat_t *P,
                             const gpm_mgraph_path_t *all, size_t nall, pathvec_t *out)
{
    int rc = 0;
    const gpm_mgraph_path_t **ord = gpm_malloc(nall + 1, sizeof *ord);
    if (!ord) return GPM_ENOMEM;
    for (int e = 0; e < m->nendpoints; e++) {
        const gpm_model_endpoint_t *E = &m->endpoints[e];
        int a0, a1, b0, b1;
        size_t nord = 0, k = 0, lo = 0, hi = nall;
        action_window(m, o, E->a, E->i, &a0, &a1);
        action_window(m, o, E->b, E->j, &b0, &b1);
        while (lo < hi) { /* first result with start >= a0 */
            size_t mid = lo + (hi - lo) / 2;
            if (all[mid].start < a0) lo = mid + 1;
            else hi = mid;
        }
        for (k = lo; k < nall && all[k].start < a1; k++) {
            if (all[k].end < b0 || all[k].end >= b1) continue;
            int dup = 0;
            for (size_t t = 0; t < out->n && !dup; t++)
                dup = out->a[t].from == E->a && out->a[t].to == E->b && first_node(&out->a[t]) == all[k].start &&
                      last_node(&out->a[t]) == all[k].end;
            if (!dup) ord[nord++] = &all[k];
        }
        if (nord) qsort(ord, nord, sizeof *ord, cmp_mpath);
        for (k = 0; k < nord && k < GPM_GRAPH_KEEP_PER_ENDPOINT; k++)
            if ((rc = pathvec_push(out, P, E->a, E->b, ord[k]->cost, ord[k]->nodes, ord[k]->n_nodes)) < 0)
                goto done;
    }
done:
    free(ord);
    return rc;
}

/* Add every candidate's own path to all (its source frame, its points, its target frame, priced
 * by eq. (2) on mg) and re-price every path for ranking (graph_stage.h), one per (start, end)
 * pair: all stays ordered by (start, end). */
static int rank_paths(const gpm_model_t *m, const gpm_pipeline_opts_t *o, const gpm_mgraph_t *mg, const int *off,
                      gpm_mgraph_path_t **all, size_t *nall)
{
    int rc = 0;
    size_t cap = *nall;
    /* Every candidate's own path too (its source frame, its points, its target frame, priced by
     * eq. (2) on the same graph): Dijkstra keeps one path per (start, end) pair, the cheapest by
     * the sum, and that is always a short blend, so the longer ones would never be ranked. */
    if (!o->graph_free) {
        /* the candidate graph: a path is a candidate's own path; Dijkstra's cheapest per pair
         * can also hop between samples of one action (their k nearest), which are jumps in the
         * clip: on Bandai walk + run + turn such paths, cheap per step, reached 9x the sources'
         * p99 acceleration */
        gpm_mgraph_paths_free(*all, *nall);
        *all = NULL;
        *nall = 0;
        cap = 0;
    }
    {
        size_t need = *nall + (size_t)m->ncandidates;
        if (need > cap) {
            gpm_mgraph_path_t *t = gpm_realloc(*all, need + 1, sizeof *t);
            if (!t) {
                rc = GPM_ENOMEM;
                goto done;
            }
            *all = t;
            cap = need + 1;
        }
        for (int c = 0; c < m->ncandidates; c++) {
            int src, dst, len = m->candidates[c].length;
            candidate_ends(m, c, o->S, &src, &dst);
            if (src < 0 || dst < 0 || len < 1) continue;
            int *nodes = gpm_malloc((size_t)len + 2, sizeof *nodes), nn = 0;
            if (!nodes) {
                rc = GPM_ENOMEM;
                goto done;
            }
            nodes[nn++] = src;
            for (int t = 0; t < len; t++) nodes[nn++] = off[c] + t;
            nodes[nn++] = dst;
            double cost;
            if ((rc = gpm_mgraph_path_cost(mg, nodes, nn, &cost)) < 0) {
                free(nodes);
                goto done;
            }
            (*all)[(*nall)++] = (gpm_mgraph_path_t){src, dst, cost, nn, nodes};
        }
        if (*nall > 1) qsort(*all, *nall, sizeof **all, cmp_by_start);
    }
    /* Blend duration: eq. (2) adds a cost per junction, so summed over a path a longer blend
     * always costs more and the shortest candidate always won (every CMU and Bandai path took the
     * 0.33 s blend, inner velocity up to 2.7x the sources'). The path is priced per step instead
     * (its mean junction cost, start and end terms included) plus w_accel times its largest pose
     * acceleration (any dim) over that dim's p99 in the sources: a longer blend wins when it is
     * smoother. (The latent acceleration was tried first: f_O^-1 smooths the projected blends,
     * and the chosen CMU 16 paths kept inner accelerations of 1.5-1.9x the sources' p99.)
     * Dijkstra still finds the cheapest path of each (start, end) pair by the sum; the pairs'
     * paths are then ranked by this cost. */
    {
        accel_ref_t aw;
        if ((rc = accel_reference(m, &aw)) < 0) goto done;
        for (size_t k = 0; k < *nall; k++) {
            int nn = (*all)[k].n_nodes;
            double acc = o->w_accel > 0 ? path_accel(m, off, &aw, (*all)[k].nodes, nn) : 0;
            gpm_log(GPM_LOG_DEBUG, "graph: path %d -> %d, %d nodes: eq. (2) %.4g per step, acceleration %.3g x p99",
                    (*all)[k].start, (*all)[k].end, nn, (*all)[k].cost / (nn > 1 ? nn - 1 : 1), acc);
            (*all)[k].cost = (*all)[k].cost / (nn > 1 ? nn - 1 : 1) + o->w_accel * acc;
        }
        accel_ref_free(&aw);
        /* one path per (start, end) pair, as before: the cheapest by this cost */
        if (*nall > 1) qsort(*all, *nall, sizeof **all, cmp_by_start);
        size_t w = 0;
        for (size_t k = 0; k < *nall; k++) {
            if (w > 0 && (*all)[w - 1].start == (*all)[k].start && (*all)[w - 1].end == (*all)[k].end) {
                free((*all)[k].nodes);
                continue;
            }
            (*all)[w++] = (*all)[k];
        }
        *nall = w;
    }
    return 0;
done:
    return rc;
}

static int graph_gpmgm(gpm_model_t *m, const gpm_pipeline_opts_t *o, const gpm_mat_t *P, pathvec_t *out)
{
    int rc = GPM_ENOMEM, *extra = NULL, *off = NULL;
    double *sigma2 = NULL;
    gpm_mgraph_t *mg = NULL;
    gpm_mgraph_path_t *all = NULL;
    size_t nall = 0, maxx = (size_t)P->rows + 2 * (size_t)m->ncandidates + 1;
    sigma2 = gpm_malloc((size_t)P->rows + 1, sizeof(double));
    extra = gpm_malloc(2 * maxx, sizeof(int));
    off = gpm_model_candidate_offsets(m);
    if (!sigma2 || !extra || !off) goto done;
    if ((rc = gpm_stage_graph_variance(m, o->S, P, sigma2)) < 0) goto done;
    size_t nx = guaranteed_segments(m, o->S, off, extra);
    if ((rc = build_graph(m, o, P, sigma2, extra, nx, &mg)) < 0) goto done;
    if ((rc = search_starts(m, o, mg, &all, &nall)) < 0) goto done;
    if ((rc = rank_paths(m, o, mg, off, &all, &nall)) < 0) goto done;
    rc = keep_per_endpoint(m, o, P, all, nall, out);
done:
    gpm_mgraph_paths_free(all, nall);
    gpm_mgraph_destroy(mg);
    free(sigma2);
    free(extra);
    free(off);
    return rc;
}

/* Rows of sequence s of m->Y as a matrix. */
static int seq_rows(const gpm_model_t *m, int s, gpm_mat_t *out)
{
    int rc = gpm_mat_init(out, m->seq[s].nframes, m->Y.cols);
    if (rc < 0) return rc;
    for (int d = 0; d < m->Y.cols; d++)
        for (int t = 0; t < m->seq[s].nframes; t++) GPM_AT(out, t, d) = GPM_AT(&m->Y, m->seq[s].start + t, d);
    return 0;
}

/* The baseline: every candidate is a path source sample -> candidate -> target sample, priced by
 * the Kovar point-cloud distance at its two seams (gpm_stage_seam_cost, half-width
 * GPM_SEAM_WINDOW): cost = seam(source seq at frame i+from_offset -> candidate frame 0)
 *                        + seam(candidate's last frame -> target seq at frame j+to_offset);
 * a zero-length candidate is the single seam source -> target. Units: squared skeleton length
 * units (squared pose units for a model without skeleton). */
static int graph_tgpdm(gpm_model_t *m, const gpm_pipeline_opts_t *o, const gpm_mat_t *P, pathvec_t *out)
{
    int *off = gpm_model_candidate_offsets(m), *nodes = NULL, rc = GPM_ENOMEM;
    gpm_keyed_t *cc = gpm_malloc((size_t)m->ncandidates + 1, sizeof *cc);
    gpm_mat_t Ya = GPM_MAT_INIT, Yb = GPM_MAT_INIT;
    int maxlen = 0;
    if (m->Y.rows != m->X.rows || m->Y.cols < 1) {
        rc = gpm_error(GPM_EUSAGE, "graph: the model holds no training poses (Y), the seam distance needs them");
        goto done;
    }
    for (int c = 0; c < m->ncandidates; c++)
        if (m->candidates[c].length > maxlen) maxlen = m->candidates[c].length;
    nodes = gpm_malloc((size_t)maxlen + 2, sizeof(int));
    if (!off || !cc || !nodes) goto done;
    if (!m->skel || m->layout.nfull == 0)
        gpm_log(GPM_LOG_INFO, "graph: the model has no skeleton; seams priced by squared pose distance");
    for (int e = 0; e < m->nendpoints; e++) {
        const gpm_model_endpoint_t *E = &m->endpoints[e];
        int ncc = 0;
        if ((rc = seq_rows(m, E->a, &Ya)) < 0 || (rc = seq_rows(m, E->b, &Yb)) < 0) goto done;
        for (int c = 0; c < m->ncandidates; c++) {
            const gpm_model_candidate_t *C = &m->candidates[c];
            if (C->endpoint != e) continue;
            int src, dst;
            candidate_ends(m, c, o->S, &src, &dst);
            if (src < 0 || dst < 0) {
                gpm_log(GPM_LOG_WARN, "graph: candidate %d leaves its sequences (offsets %d, %d); skipped", c,
                        C->from_offset, C->to_offset);
                continue;
            }
            double c1, c2 = 0;
            /* the source frames the blend mixes against the target frames (never a blended frame
             * against the source frame it was made from, which measured 0 on 7 of 16 paths) */
            if ((rc = gpm_stage_kovar_cost(m, E->a, E->i + C->from_offset, E->b, E->j + C->to_offset, C->length,
                                           &c1)) < 0)
                goto done;
            if (!isfinite(c1 + c2)) {
                rc = gpm_error(GPM_ENUM, "graph: candidate %d: seam cost %g", c, c1 + c2);
                goto done;
            }
            cc[ncc++] = (gpm_keyed_t){c1 + c2, c};
        }
        if (ncc) qsort(cc, (size_t)ncc, sizeof *cc, gpm_cmp_keyed);
        for (int k = 0; k < ncc && k < GPM_GRAPH_KEEP_PER_ENDPOINT; k++) {
            int c = cc[k].idx, src, dst, nn = 0;
            candidate_ends(m, c, o->S, &src, &dst);
            nodes[nn++] = src;
            for (int t = 0; t < m->candidates[c].length; t++) nodes[nn++] = off[c] + t;
            nodes[nn++] = dst;
            if ((rc = pathvec_push(out, P, E->a, E->b, cc[k].key, nodes, nn)) < 0) goto done;
        }
        gpm_mat_destroy(&Ya);
        gpm_mat_destroy(&Yb);
    }
    rc = 0;
done:
    if (rc < 0) gpm_error_wrap(rc, "graph (tgpdm-mg)");
    gpm_mat_destroy(&Ya);
    gpm_mat_destroy(&Yb);
    free(off);
    free(cc);
    free(nodes);
    return rc;
}

int gpm_stage_graph(gpm_model_t *m, const gpm_pipeline_opts_t *o)
{
    int rc;
    gpm_mat_t P = GPM_MAT_INIT;
    pathvec_t v = {NULL, 0, 0};
    if ((rc = gpm_pipeline_opts_check(o)) < 0) return rc;
    if (m->stage != GPM_STAGE_PROJECTED)
        return gpm_error(GPM_EUSAGE, "graph: the model is at stage %s, expected projected",
                         gpm_model_stage_name(m->stage));
    if (o->method == GPM_METHOD_GPDM)
        return gpm_error(GPM_EUSAGE, "graph: method gpdm has no transitions");
    for (int e = 0; e < m->nendpoints; e++) {
        const gpm_model_endpoint_t *E = &m->endpoints[e];
        if (E->a < 0 || E->a >= m->nseq || E->b < 0 || E->b >= m->nseq || E->i < 0 ||
            E->i >= m->seq[E->a].nframes || E->j < 0 || E->j >= m->seq[E->b].nframes)
            return gpm_error(GPM_EDATA, "graph: end point %d outside its sequences", e);
    }
    for (int c = 0; c < m->ncandidates; c++)
        if (m->candidates[c].endpoint < 0 || m->candidates[c].endpoint >= m->nendpoints)
            return gpm_error(GPM_EDATA, "graph: candidate %d names end point %d of %d", c,
                             m->candidates[c].endpoint, m->nendpoints);
    if ((rc = gpm_model_augmented_points(m, &P)) < 0) return rc;
    rc = o->method == GPM_METHOD_TGPDM_MG ? graph_tgpdm(m, o, &P, &v) : graph_gpmgm(m, o, &P, &v);
    if (rc >= 0) rc = sort_and_rank(&v);
    gpm_mat_destroy(&P);
    if (rc < 0) {
        pathvec_free(&v);
        return rc;
    }
    paths_install(m, &v, GPM_STAGE_GRAPH);
    return 0;
}
