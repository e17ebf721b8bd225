#include "interpolate.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rotation.h"

#define NTRAJ 7 /* feature.h: height, vfwd, vlat, turn, tilt x3 */

static int is_pos(int ch) { return ch >= GPM_CH_XPOS && ch <= GPM_CH_ZPOS; }
static int is_rot(int ch) { return ch >= GPM_CH_XROT && ch <= GPM_CH_ZROT; }

int gpm_pose_desc_init(const gpm_layout_t *L, const gpm_skeleton_t *skel, int D, gpm_pose_desc_t *d)
{
    memset(d, 0, sizeof *d);
    int linear_only = !L || L->nfull == 0;
    if (!linear_only && (!skel || L->traj_joint < 0 || L->traj_joint >= skel->njoints))
        return gpm_error(GPM_EUSAGE, "interpolate: the layout needs the model's skeleton");
    int nfull = linear_only ? D : L->nfull;
    if (nfull < 0) return gpm_error(GPM_EUSAGE, "interpolate: %d pose dims", nfull);
    d->nfull = nfull;
    d->is_rot = gpm_calloc((size_t)nfull + 1, 1);
    d->rot0 = gpm_malloc((size_t)nfull / 3 + 1, sizeof *d->rot0);
    if (!d->is_rot || !d->rot0) {
        gpm_pose_desc_destroy(d);
        return GPM_ENOMEM;
    }
    if (linear_only) return 0;
    /* walk the blocks in the order feature.c lays them out (see feature.h) */
    int traj = L->traj_joint, n = NTRAJ;
    d->rot0[d->nrot++] = 4;
    for (int i = 0; i < skel->njoints; i++) {
        const gpm_joint_t *j = &skel->joints[i];
        int nr = 0;
        for (int c = 0; c < j->nchan; c++) {
            int ch = j->chan[c];
            if (ch == GPM_CH_LEN || (i != traj && is_pos(ch))) n++;
            nr += is_rot(ch);
        }
        if (i != traj && nr > 0) {
            if (n + 3 > nfull) break;
            d->rot0[d->nrot++] = n;
            n += 3;
        }
    }
    if (n != nfull) {
        int nf = n;
        gpm_pose_desc_destroy(d);
        return gpm_error(GPM_EUSAGE, "interpolate: layout has %d dims, the skeleton gives %s%d",
                         nfull, nf > nfull ? "more than " : "", nf);
    }
    for (int r = 0; r < d->nrot; r++)
        for (int k = 0; k < 3; k++) d->is_rot[d->rot0[r] + k] = 1;
    return 0;
}

void gpm_pose_desc_destroy(gpm_pose_desc_t *d)
{
    if (!d) return;
    free(d->rot0);
    free(d->is_rot);
    memset(d, 0, sizeof *d);
}

void gpm_pose_row_to_full(const gpm_layout_t *L, const gpm_mat_t *Y, int r, double *full)
{
    if (L->nfull == 0) {
        for (int k = 0; k < Y->cols; k++) full[k] = GPM_AT(Y, r, k);
        return;
    }
    memcpy(full, L->mean, (size_t)L->nfull * sizeof *full);
    for (int k = 0; k < L->ndims; k++) full[L->keep[k]] = GPM_AT(Y, r, k);
}

void gpm_pose_full_to_row(const gpm_layout_t *L, const double *full, gpm_mat_t *Y, int r)
{
    if (L->nfull == 0) {
        for (int k = 0; k < Y->cols; k++) GPM_AT(Y, r, k) = full[k];
        return;
    }
    for (int k = 0; k < L->ndims; k++) GPM_AT(Y, r, k) = full[L->keep[k]];
}

void gpm_pose_blend(const gpm_pose_desc_t *d, gpm_interp_t method, const double *ya,
                    const double *yb, double w, double *out)
{
    for (int k = 0; k < d->nfull; k++) out[k] = w * ya[k] + (1 - w) * yb[k];
    if (method != GPM_INTERP_SLERP) return;
    for (int r = 0; r < d->nrot; r++) {
        int k = d->rot0[r];
        double qa[4], qb[4], q[4], v[3], mix[3];
        gpm_expmap_to_quat(ya + k, qa);
        gpm_expmap_to_quat(yb + k, qb);
        gpm_quat_slerp(qa, qb, 1 - w, q);
        gpm_quat_to_expmap(q, v);
        memcpy(mix, out + k, sizeof mix);
        gpm_expmap_near(v, mix, out + k);
    }
}

double gpm_interp_weight(int k, int n)
{
    if (n < 2) return 0.5;
    double t = (double)k / (n - 1);
    return 2 * t * t * t - 3 * t * t + 1;
}

static int clampi(int v, int lo, int hi) { return v < lo ? lo : v > hi ? hi : v; }

int gpm_interp_segment(const gpm_model_t *m, const gpm_pose_desc_t *d, gpm_interp_t method,
                       int a, int fa, int b, int fb, int n, gpm_mat_t *poses)
{
    *poses = (gpm_mat_t)GPM_MAT_INIT;
    if (a < 0 || a >= m->nseq || b < 0 || b >= m->nseq || n < 1)
        return gpm_error(GPM_EUSAGE, "interpolate: segment %d:%d -> %d:%d of %d frames is invalid", a, fa, b, fb, n);
    const gpm_model_seq_t *A = &m->seq[a], *B = &m->seq[b];
    if (fa < 0 || fa >= A->nframes || fb < 0 || fb >= B->nframes)
        return gpm_error(GPM_EUSAGE, "interpolate: frame %d of sequence %d (%d frames) or %d of %d (%d frames) outside",
                         fa, a, A->nframes, fb, b, B->nframes);
    if (m->Y.rows != m->X.rows || m->Y.cols != m->D || m->D == 0)
        return gpm_error(GPM_EUSAGE, "interpolate: the model holds no training poses (Y)");
    int nf = d->nfull, rc;
    double *buf = gpm_malloc(3 * (size_t)nf + 1, sizeof *buf);
    if (!buf) return GPM_ENOMEM;
    double *ya = buf, *yb = buf + nf, *yo = buf + 2 * (size_t)nf;
    if ((rc = gpm_mat_init(poses, n, m->D)) < 0) goto done;
    for (int k = 0; k < n; k++) {
        int ra = A->start + clampi(fa + k, 0, A->nframes - 1);
        int rb = B->start + clampi(fb - n + 1 + k, 0, B->nframes - 1);
        gpm_pose_row_to_full(&m->layout, &m->Y, ra, ya);
        gpm_pose_row_to_full(&m->layout, &m->Y, rb, yb);
        gpm_pose_blend(d, method, ya, yb, gpm_interp_weight(k, n), yo);
        gpm_pose_full_to_row(&m->layout, yo, poses, k);
    }
done:
    free(buf);
    if (rc < 0) gpm_mat_destroy(poses);
    return rc;
}

void gpm_interp_opts_init(gpm_interp_opts_t *io, const gpm_pipeline_opts_t *o)
{
    memset(io, 0, sizeof *io);
    io->S = o ? o->S : 30;
    io->method = o ? o->interp : GPM_INTERP_SLERP;
    io->grid_steps = 3;
    io->nlengths = 0;
    /* Wang & Bodenheimer (2004) find good blend durations from about 0.2 s to over 1 s
     * depending on the motion: the graph chooses among these */
    static const double secs[] = {0.2, 0.33, 0.5, 0.75, 1.0, 1.5};
    io->nseconds = (int)(sizeof secs / sizeof secs[0]);
    for (int k = 0; k < io->nseconds; k++) io->seconds[k] = secs[k];
    io->min_action_s = o ? o->min_action_s : 0.5;
    io->min_action_frames = o ? o->min_action_frames : -1;
    io->max_candidates = o && o->max_candidates > 0 ? o->max_candidates : GPM_INTERP_MAX_CANDIDATES;
}

/* One planned candidate. */
typedef struct {
    int endpoint, da, db, length, li; /* li: index into the length list, for the priority */
} plan_t;

static int cmp_priority(const void *x, const void *y)
{
    const plan_t *p = x, *q = y;
    int dp = abs(p->da) + abs(p->db), dq = abs(q->da) + abs(q->db);
    if (dp != dq) return dp < dq ? -1 : 1;
    if (p->li != q->li) return p->li < q->li ? -1 : 1;
    if (p->da != q->da) return p->da < q->da ? -1 : 1;
    return (p->db > q->db) - (p->db < q->db);
}

static int cmp_grid(const void *x, const void *y)
{
    const plan_t *p = x, *q = y;
    if (p->endpoint != q->endpoint) return p->endpoint < q->endpoint ? -1 : 1;
    if (p->da != q->da) return p->da < q->da ? -1 : 1;
    if (p->db != q->db) return p->db < q->db ? -1 : 1;
    return (p->length > q->length) - (p->length < q->length);
}

/* Grid offsets of one end point in [lo, hi] (lo <= 0 <= hi) into off; returns their count. */
static int grid_offsets(int S, int steps, int lo, int hi, int *off)
{
    int n = 0;
    for (int g = -steps; g <= steps; g++) {
        int v = clampi((int)lround((double)g * S / steps), lo, hi);
        if (n == 0 || off[n - 1] != v) off[n++] = v; /* the grid is monotone, so dups are adjacent */
    }
    return n;
}

/* A clipped sample window changes what the graph can use, so it is a warning; it names the clip
 * (and its sequence from 1), which the CLI uses to show it once per clip. */
static void log_clip(const gpm_model_t *m, int e, const char *what, int s, int f, int before, int after, int S)
{
    if (before < S || after < S) {
        const gpm_model_seq_t *Q = &m->seq[s];
        double ft = m->layout.frame_time > 0 ? m->layout.frame_time : 1.0 / 30, t;
        int sf;
        gpm_model_seq_frame(Q, m->layout.frame_time, f, &sf, &t);
        gpm_log(GPM_LOG_WARN,
                "interpolate: sequence %d (%s, %s, frames %d-%d): end point %d %ss at frame %d (%.2f s) with %.2f s "
                "before and %.2f s after, less than S = %d frames (%.2f s): its sample window is clipped",
                s + 1, Q->action, Q->source ? Q->source : "no file", Q->first >= 1 ? Q->first : 1,
                Q->first >= 1 ? Q->last : Q->nframes, e + 1, what, sf, t, before * ft, after * ft, S, S * ft);
    }
}

int gpm_interpolate_run(gpm_model_t *m, const gpm_interp_opts_t *io)
{
    if (!m || !io) return gpm_error(GPM_EUSAGE, "interpolate: no model or options");
    if (m->stage != GPM_STAGE_CONSTRAINED)
        return gpm_error(GPM_EUSAGE, "interpolate: the model is at stage %s, expected constrained",
                         gpm_model_stage_name(m->stage) ? gpm_model_stage_name(m->stage) : "?");
    if (io->S < 1 || io->grid_steps < 1 || io->nlengths < 0 || io->nlengths > GPM_INTERP_MAX_LENGTHS ||
        (io->nlengths == 0 && (io->nseconds < 1 || io->nseconds > GPM_INTERP_MAX_LENGTHS)) ||
        io->max_candidates < 1 || (io->method != GPM_INTERP_SLERP && io->method != GPM_INTERP_EXPMAP))
        return gpm_error(GPM_EUSAGE, "interpolate: bad options (S %d, grid %d, %d lengths, cap %d)", io->S,
                         io->grid_steps, io->nlengths, io->max_candidates);
    if (m->Y.rows == 0 || m->Y.rows != m->X.rows || m->Y.cols != m->D)
        return gpm_error(GPM_EUSAGE, "interpolate: the model holds no training poses (Y)");
    int S = io->S, ne = m->nendpoints;
    double fps = m->layout.nfull > 0 && m->layout.frame_time > 0 ? 1.0 / m->layout.frame_time : 30.0;
    int lengths[GPM_INTERP_MAX_LENGTHS], nl = 0;
    for (int k = 0; k < (io->nlengths > 0 ? io->nlengths : io->nseconds); k++) {
        if (io->nlengths > 0 && io->lengths30[k] < 1) return gpm_error(GPM_EUSAGE, "interpolate: length %d", io->lengths30[k]);
        if (io->nlengths == 0 && !(io->seconds[k] > 0 && io->seconds[k] < 600))
            return gpm_error(GPM_EUSAGE, "interpolate: length %g s", io->seconds[k]);
        int n = io->nlengths > 0 ? (int)lround(io->lengths30[k] * fps / 30.0) : (int)lround(io->seconds[k] * fps);
        if (n < 2) n = 2;
        int dup = 0;
        for (int t = 0; t < nl; t++) dup |= lengths[t] == n;
        if (!dup) lengths[nl++] = n;
    }
    for (int e = 0; e < ne; e++) {
        const gpm_model_endpoint_t *E = &m->endpoints[e];
        if (E->a < 0 || E->a >= m->nseq || E->b < 0 || E->b >= m->nseq || E->i < 0 ||
            E->i >= m->seq[E->a].nframes || E->j < 0 || E->j >= m->seq[E->b].nframes)
            return gpm_error(GPM_EDATA, "interpolate: end point %d lies outside its sequences", e);
    }

    gpm_pose_desc_t desc;
    int rc = gpm_pose_desc_init(&m->layout, m->skel, m->D, &desc);
    if (rc < 0) return rc;
    if (m->layout.nfull == 0)
        gpm_log(GPM_LOG_WARN, "interpolate: the model has no feature layout: every dim blended linearly");

    int per_ep = 2 * io->grid_steps + 1;
    size_t cap_plan = (size_t)ne * (size_t)per_ep * (size_t)per_ep * (size_t)nl;
    plan_t *plan = gpm_malloc(cap_plan + 1, sizeof *plan);
    int *oa = gpm_malloc((size_t)per_ep, sizeof *oa), *ob = gpm_malloc((size_t)per_ep, sizeof *ob);
    size_t *first = gpm_malloc((size_t)ne + 1, sizeof *first);
    gpm_model_candidate_t *cand = NULL;
    size_t np = 0, nkeep = 0;
    const char *mname = io->method == GPM_INTERP_SLERP ? "slerp" : "expmap";
    if (!plan || !oa || !ob || !first) {
        rc = GPM_ENOMEM;
        goto done;
    }
    for (int e = 0; e < ne; e++) {
        const gpm_model_endpoint_t *E = &m->endpoints[e];
        int na = m->seq[E->a].nframes, nb = m->seq[E->b].nframes;
        int ba = E->i < S ? E->i : S, aa = na - 1 - E->i < S ? na - 1 - E->i : S;
        int bb = E->j < S ? E->j : S, ab = nb - 1 - E->j < S ? nb - 1 - E->j : S;
        log_clip(m, e, "leave", E->a, E->i, ba, aa, S);
        log_clip(m, e, "enter", E->b, E->j, bb, ab, S);
        int nda = grid_offsets(S, io->grid_steps, -ba, aa, oa);
        int ndb = grid_offsets(S, io->grid_steps, -bb, ab, ob);
        int mga = gpm_min_action_frames(m, io->min_action_s, io->min_action_frames, E->a);
        int mgb = gpm_min_action_frames(m, io->min_action_s, io->min_action_frames, E->b);
        first[e] = np;
        for (int x = 0; x < nda; x++)
            for (int y = 0; y < ndb; y++) {
                /* both actions on screen: the path leaves at frame fa - 1 and enters at fb + 1 */
                int fa = E->i + oa[x], fb = E->j + ob[y];
                int leave = fa > 0 ? fa - 1 : fa, enter = fb < nb - 1 ? fb + 1 : fb;
                if (leave < mga || leave > na - 1 - mga || enter < mgb || enter > nb - 1 - mgb) continue;
                for (int l = 0; l < nl; l++) plan[np++] = (plan_t){e, oa[x], ob[y], lengths[l], l};
            }
    }
    /* cap: keep each end point's candidates nearest the end point */
    if (np > (size_t)io->max_candidates) {
        size_t quota = ne ? (size_t)io->max_candidates / (size_t)ne : 0;
        if (quota < 1) quota = 1;
        for (int e = 0; e < ne; e++) {
            size_t b0 = first[e], b1 = e + 1 < ne ? first[e + 1] : np, cnt = b1 - b0;
            qsort(plan + b0, cnt, sizeof *plan, cmp_priority);
            size_t k = cnt < quota ? cnt : quota;
            memmove(plan + nkeep, plan + b0, k * sizeof *plan);
            nkeep += k;
        }
        gpm_log(GPM_LOG_INFO, "interpolate: %zu candidate segments over %d end points exceed the cap %d: "
                              "kept %zu (at most %zu per end point, nearest the end point)",
                np, ne, io->max_candidates, nkeep, quota);
    } else {
        nkeep = np;
    }
    qsort(plan, nkeep, sizeof *plan, cmp_grid);
    if (nkeep > 0 && !(cand = gpm_calloc(nkeep, sizeof *cand))) {
        rc = GPM_ENOMEM;
        goto done;
    }
    for (size_t c = 0; c < nkeep; c++) {
        const plan_t *P = &plan[c];
        const gpm_model_endpoint_t *E = &m->endpoints[P->endpoint];
        gpm_model_candidate_t *C = &cand[c];
        C->endpoint = P->endpoint;
        C->from_offset = P->da;
        C->to_offset = P->db;
        C->length = P->length;
        if (!(C->method = gpm_strdup(mname))) {
            rc = GPM_ENOMEM;
            goto done;
        }
        if ((rc = gpm_interp_segment(m, &desc, io->method, E->a, E->i + P->da, E->b, E->j + P->db,
                                     P->length, &C->poses)) < 0)
            goto done;
    }
    gpm_log(GPM_LOG_INFO, "interpolate: %zu candidate segments (%s) around %d end points, S = %d, lengths %d..%d frames",
            nkeep, mname, ne, S, lengths[0], lengths[nl - 1]);

    /* commit: replace any old candidates */
    for (int c = 0; c < m->ncandidates && m->candidates; c++) {
        free(m->candidates[c].method);
        gpm_mat_destroy(&m->candidates[c].poses);
        gpm_mat_destroy(&m->candidates[c].latent);
    }
    free(m->candidates);
    m->candidates = cand;
    m->ncandidates = (int)nkeep;
    cand = NULL;
    m->stage = GPM_STAGE_INTERPOLATED;
    rc = 0;
done:
    if (cand) {
        for (size_t c = 0; c < nkeep; c++) {
            free(cand[c].method);
            gpm_mat_destroy(&cand[c].poses);
        }
        free(cand);
    }
    free(plan);
    free(first);
    free(oa);
    free(ob);
    gpm_pose_desc_destroy(&desc);
    return rc;
}

int gpm_stage_interpolate(gpm_model_t *m, const gpm_pipeline_opts_t *o)
{
    if (!o) return gpm_error(GPM_EUSAGE, "interpolate: no options");
    gpm_interp_opts_t io;
    gpm_interp_opts_init(&io, o);
    return gpm_interpolate_run(m, &io);
}
