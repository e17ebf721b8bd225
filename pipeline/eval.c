/* eval.c: quality figures for a model's kept transitions (see eval.h for the definitions). */
#include "eval.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "export.h"
#include "gp.h"
#include "kernel.h"
#include "model_lookup.h"
#include "rotation.h"

/* Above this many training frames a joint's GP uses every k-th one: the Cholesky is cubic and the
 * figure is a mean over many frames, so thinning changes it little. */
#define MAX_TRAIN 3000
/* A BVH rotation channel "varies" when its decoded range exceeds both this (radians, 2 degrees)
 * and DOF_VARY_REL of the joint's largest channel range. */
#define DOF_VARY_TOL 0.035
#define DOF_VARY_REL 0.1

void gpm_eval_opts_init(gpm_eval_opts_t *o)
{
    o->heldout_every = 10;
    o->noise = 1e-4;
    o->smooth_pct = 99;
    o->smooth_factor = 1.5;
    o->contact_height = 0.03;
    o->contact_pct = 40;
    o->seam_window = 2;
    gpm_contact_opts_init(&o->contact);
    o->feet = NULL;
    o->foot_factor = 1.5;
    o->floor_mm = 10;
    o->slide_factor = 1.5;
    o->min_action = 0.5;
    o->contact_edge = 0.067;
}

int gpm_eval_opts_check(const gpm_eval_opts_t *o)
{
    if (o->heldout_every < 2 || o->heldout_every > 1000)
        return gpm_error(GPM_EUSAGE, "held-out spacing must be in [2, 1000], found %d", o->heldout_every);
    if (!(o->noise > 0) || !isfinite(o->noise))
        return gpm_error(GPM_EUSAGE, "GP noise must be > 0, found %g", o->noise);
    if (!(o->smooth_pct > 0 && o->smooth_pct <= 100))
        return gpm_error(GPM_EUSAGE, "smoothness percentile must be in (0, 100], found %g", o->smooth_pct);
    if (!(o->smooth_factor > 0) || !isfinite(o->smooth_factor))
        return gpm_error(GPM_EUSAGE, "smoothness factor must be > 0, found %g", o->smooth_factor);
    if (!(o->contact_height > 0) || !isfinite(o->contact_height))
        return gpm_error(GPM_EUSAGE, "contact height must be > 0, found %g", o->contact_height);
    if (!(o->contact_pct > 0 && o->contact_pct <= 100))
        return gpm_error(GPM_EUSAGE, "contact speed percentile must be in (0, 100], found %g", o->contact_pct);
    if (o->seam_window < 0 || o->seam_window > 1000)
        return gpm_error(GPM_EUSAGE, "seam window must be in [0, 1000], found %d", o->seam_window);
    if (!(o->slide_factor > 0) || !isfinite(o->slide_factor))
        return gpm_error(GPM_EUSAGE, "slide factor must be > 0, found %g", o->slide_factor);
    if (!(o->foot_factor > 0) || !isfinite(o->foot_factor) || !(o->floor_mm >= 0) || !isfinite(o->floor_mm) ||
        !(o->min_action >= 0 && o->min_action < 3600) || !(o->contact_edge >= 0 && o->contact_edge < 10))
        return gpm_error(GPM_EUSAGE, "foot factor %g, floor %g mm, min action %g s: out of range", o->foot_factor,
                         o->floor_mm, o->min_action);
    return gpm_contact_opts_check(&o->contact);
}

void gpm_eval_destroy(gpm_eval_t *e)
{
    if (!e) return;
    free(e->joints);
    free(e->paths);
    free(e->clips);
    free(e);
}

static void get_row(const gpm_mat_t *M, int r, double *out)
{
    for (int c = 0; c < M->cols; c++) out[c] = GPM_AT(M, r, c);
}

int gpm_eval_node(const gpm_model_t *m, int node, double *pose, double *latent, int *segment,
                  int *row)
{
    int seg = -1, r = 0;
    if (m->stage >= GPM_STAGE_REFIT) {
        const gpm_model_refit_t *rf = &m->refit;
        if (node < 0 || node >= rf->Y.rows)
            return gpm_error(GPM_EDATA, "path node %d out of range [0, %d) of the refit set", node, rf->Y.rows);
        if (pose) get_row(&rf->Y, node, pose);
        if (latent) {
            if (node >= rf->X.rows) return gpm_error(GPM_EDATA, "path node %d has no refit latent row", node);
            get_row(&rf->X, node, latent);
        }
        if (node < rf->nbase) {
            seg = gpm_model_row_seq(m, node, &r);
            if (seg < 0) return gpm_error(GPM_EDATA, "refit row %d is in no sequence", node);
        } else {
            seg = m->nseq + m->ncandidates;
            r = node - rf->nbase;
        }
    } else {
        int N = m->X.rows;
        if (node < 0) return gpm_error(GPM_EDATA, "path node %d is negative", node);
        if (node < N) {
            if (pose) {
                if (node >= m->Y.rows) return gpm_error(GPM_EDATA, "path node %d: model holds no pose row", node);
                get_row(&m->Y, node, pose);
            }
            if (latent) get_row(&m->X, node, latent);
            seg = gpm_model_row_seq(m, node, &r);
            if (seg < 0) return gpm_error(GPM_EDATA, "sample row %d is in no sequence", node);
        } else {
            int c, k;
            if (gpm_model_node_candidate(m, node, &c, &k) < 0) return GPM_EDATA;
            const gpm_model_candidate_t *C = &m->candidates[c];
            if (pose) {
                if (k >= C->poses.rows) return gpm_error(GPM_EDATA, "candidate %d has no pose row %d", c, k);
                get_row(&C->poses, k, pose);
            }
            if (latent) {
                if (k >= C->latent.rows) return gpm_error(GPM_EDATA, "candidate %d has no latent row %d", c, k);
                get_row(&C->latent, k, latent);
            }
            seg = m->nseq + c;
            r = k;
        }
    }
    if (segment) *segment = seg;
    if (row) *row = r;
    return 0;
}

/* ---- per-joint rotations ---------------------------------------------------------------- */

int gpm_eval_rot_dims(const gpm_model_t *m, gpm_rotdims_t **out, int *nout)
{
    const gpm_layout_t *L = &m->layout;
    const gpm_skeleton_t *s = m->skel;
    int *colof = gpm_malloc((size_t)L->nfull, sizeof(int));
    gpm_rotdims_t *rd = gpm_calloc((size_t)s->njoints, sizeof(gpm_rotdims_t));
    int n = 0, rc = 0;
    if (!colof || !rd) {
        rc = GPM_ENOMEM;
        goto done;
    }
    for (int f = 0; f < L->nfull; f++) colof[f] = -1;
    for (int k = 0; k < L->ndims; k++)
        if (L->keep[k] >= 0 && L->keep[k] < L->nfull) colof[L->keep[k]] = k;
    for (int j = 0; j < s->njoints; j++) {
        const gpm_joint_t *J = &s->joints[j];
        if (J->end_site) continue;
        char want[3][256];
        if (j == L->traj_joint) {
            snprintf(want[0], sizeof want[0], "traj.tilt.rx");
            snprintf(want[1], sizeof want[1], "traj.tilt.ry");
            snprintf(want[2], sizeof want[2], "traj.tilt.rz");
        } else {
            snprintf(want[0], sizeof want[0], "%s.rx", J->name);
            snprintf(want[1], sizeof want[1], "%s.ry", J->name);
            snprintf(want[2], sizeof want[2], "%s.rz", J->name);
        }
        int full[3] = {-1, -1, -1};
        for (int f = 0; f < L->nfull; f++) {
            char name[300];
            if (gpm_layout_dim_name(L, s, f, name, sizeof name) < 0) continue;
            for (int a = 0; a < 3; a++)
                if (strcmp(name, want[a]) == 0) full[a] = f;
        }
        if (full[0] < 0 || full[1] < 0 || full[2] < 0) continue;
        gpm_rotdims_t *R = &rd[n];
        int kept = 0;
        R->joint = j;
        for (int a = 0; a < 3; a++) {
            R->col[a] = colof[full[a]];
            R->fix[a] = L->mean ? L->mean[full[a]] : 0;
            kept += R->col[a] >= 0;
        }
        if (kept) n++;
    }
done:
    free(colof);
    if (rc < 0) {
        free(rd);
        return rc;
    }
    *out = rd;
    *nout = n;
    return 0;
}

void gpm_eval_pose_rot(const gpm_rotdims_t *R, const double *pose, double M[9])
{
    double v[3];
    for (int a = 0; a < 3; a++) v[a] = R->col[a] >= 0 ? pose[R->col[a]] : R->fix[a];
    gpm_expmap_to_mat(v, M);
}

/* ---- small statistics --------------------------------------------------------------------- */

static double percentile(double *v, int n, double p) { return gpm_percentile(v, n, p); }

void gpm_eval_body_velocity(const double A[9], const double B[9], double w[3])
{
    double At[9], D[9];
    gpm_mat3_transpose(A, At);
    gpm_mat3_mul(At, B, D);
    gpm_mat_to_expmap(D, w);
}

static double norm3(const double v[3]) { return sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

/* ---- source clips ----------------------------------------------------------------------- */

typedef struct {
    const gpm_model_t *m;
    const gpm_eval_opts_t *o;
    int N, D, nrot;
    gpm_rotdims_t *rd;
    double *srot;         /* N x nrot x 9 sample rotations */
    int nfeet, feet[4];
    double *fpos;         /* N x nfeet x 3 source foot positions */
    unsigned char *contact; /* N x nfeet */
    double *minh;         /* nseq x nfeet */
    double hthr;          /* contact height in skeleton units */
} ctx_t;

static void find_feet(const gpm_skeleton_t *s, int *feet, int *nfeet)
{
    static const char *words[] = {"foot", "ankle", "toe"};
    *nfeet = 0;
    for (int w = 0; w < 3 && *nfeet == 0; w++)
        for (int j = 0; j < s->njoints && *nfeet < 4; j++)
            if (!s->joints[j].end_site && gpm_name_has(s->joints[j].name, words[w])) feet[(*nfeet)++] = j;
}

/* Decode rows 0..n-1 of P and write the feet's world positions (n x nfeet x 3) into fp. */
static int foot_positions(const ctx_t *c, const gpm_mat_t *P, const gpm_seq_start_t *start, double *fp)
{
    const gpm_model_t *m = c->m;
    gpm_clip_t *clip = NULL;
    int rc = gpm_feature_decode(&m->layout, m->skel, P, 0, P->rows, start, &clip);
    if (rc < 0) return rc;
    double *pos = gpm_malloc((size_t)m->skel->njoints, 3 * sizeof(double));
    if (!pos) {
        gpm_clip_destroy(clip);
        return GPM_ENOMEM;
    }
    for (int t = 0; t < P->rows; t++) {
        gpm_skeleton_fk(clip->skel, clip->data + (size_t)t * clip->skel->nchan, pos, NULL);
        for (int f = 0; f < c->nfeet; f++)
            memcpy(fp + ((size_t)t * c->nfeet + f) * 3, pos + 3 * c->feet[f], 3 * sizeof(double));
    }
    free(pos);
    gpm_clip_destroy(clip);
    return 0;
}

/* Rows r0..r0+n-1 of Y as their own matrix (decode wants row 0 to be the sequence start). */
static int sub_rows(const gpm_mat_t *Y, int r0, int n, gpm_mat_t *out)
{
    int rc = gpm_mat_init(out, n, Y->cols);
    if (rc < 0) return rc;
    for (int c = 0; c < Y->cols; c++)
        for (int r = 0; r < n; r++) GPM_AT(out, r, c) = GPM_AT(Y, r0 + r, c);
    return 0;
}

/* Eigenvectors of the symmetric 3x3 matrix A (row-major, destroyed) by cyclic Jacobi: V's
 * columns. Orthonormal even for repeated eigenvalues, which a closed form would not give. */
static void jacobi3(double A[9], double V[9])
{
    for (int i = 0; i < 9; i++) V[i] = i % 4 == 0;
    for (int sweep = 0; sweep < 50; sweep++) {
        double off = A[1] * A[1] + A[2] * A[2] + A[5] * A[5];
        if (off < 1e-30) break;
        for (int p = 0; p < 3; p++)
            for (int r = p + 1; r < 3; r++) {
                double apr = A[p * 3 + r];
                if (fabs(apr) < 1e-300) continue;
                double th = (A[r * 3 + r] - A[p * 3 + p]) / (2 * apr);
                double t = (th >= 0 ? 1 : -1) / (fabs(th) + sqrt(th * th + 1));
                double cs = 1 / sqrt(t * t + 1), sn = t * cs;
                for (int k = 0; k < 3; k++) {
                    double akp = A[k * 3 + p], akr = A[k * 3 + r];
                    A[k * 3 + p] = cs * akp - sn * akr;
                    A[k * 3 + r] = sn * akp + cs * akr;
                }
                for (int k = 0; k < 3; k++) {
                    double apk = A[p * 3 + k], ark = A[r * 3 + k];
                    A[p * 3 + k] = cs * apk - sn * ark;
                    A[r * 3 + k] = sn * apk + cs * ark;
                }
                for (int k = 0; k < 3; k++) {
                    double vkp = V[k * 3 + p], vkr = V[k * 3 + r];
                    V[k * 3 + p] = cs * vkp - sn * vkr;
                    V[k * 3 + r] = sn * vkp + cs * vkr;
                }
            }
    }
}

/* Ranges (sorted, largest first) of joint i's exp maps over the training rows along their three
 * principal axes: how many directions the joint really moves in, whatever its Euler channels. */
static void expmap_ranges(const ctx_t *c, int i, double range[3])
{
    double mean[3] = {0, 0, 0}, C[9] = {0}, V[9], v[3], lo[3], hi[3];
    for (int r = 0; r < c->N; r++) {
        gpm_mat_to_expmap(c->srot + ((size_t)r * c->nrot + i) * 9, v);
        for (int a = 0; a < 3; a++) mean[a] += v[a] / c->N;
    }
    for (int r = 0; r < c->N; r++) {
        gpm_mat_to_expmap(c->srot + ((size_t)r * c->nrot + i) * 9, v);
        for (int a = 0; a < 3; a++)
            for (int b = 0; b < 3; b++) C[3 * a + b] += (v[a] - mean[a]) * (v[b] - mean[b]) / c->N;
    }
    jacobi3(C, V);
    for (int a = 0; a < 3; a++) {
        lo[a] = INFINITY;
        hi[a] = -INFINITY;
    }
    for (int r = 0; r < c->N; r++) {
        gpm_mat_to_expmap(c->srot + ((size_t)r * c->nrot + i) * 9, v);
        for (int a = 0; a < 3; a++) {
            double x = V[a] * v[0] + V[3 + a] * v[1] + V[6 + a] * v[2];
            lo[a] = fmin(lo[a], x);
            hi[a] = fmax(hi[a], x);
        }
    }
    for (int a = 0; a < 3; a++) range[a] = c->N > 0 ? hi[a] - lo[a] : 0;
    qsort(range, 3, sizeof(double), gpm_cmp_double);
    double t = range[0];
    range[0] = range[2];
    range[2] = t;
}

/* A motion range counts as a degree of freedom above this share of the joint's largest one or
 * DOF_VARY_TOL, whichever is larger: capture noise moves every channel a little. */
static int count_varying(const double *range, int n, double largest)
{
    double thr = fmax(DOF_VARY_TOL, DOF_VARY_REL * largest);
    int d = 0;
    for (int k = 0; k < n; k++) d += range[k] > thr;
    return d;
}

/* Dof per joint and source foot data, from the decoded training sequences. */
static int scan_sources(ctx_t *c, int *dof, double *src_speed)
{
    const gpm_model_t *m = c->m;
    const gpm_skeleton_t *s = m->skel;
    int nch = s->nchan, rc = 0;
    double *lo = gpm_malloc((size_t)nch, sizeof(double)), *hi = gpm_malloc((size_t)nch, sizeof(double));
    double *speeds = gpm_malloc((size_t)c->N + 1, sizeof(double));
    double ssum = 0;
    long scount = 0;
    if (!lo || !hi || !speeds) {
        rc = GPM_ENOMEM;
        goto done;
    }
    for (int k = 0; k < nch; k++) {
        lo[k] = INFINITY;
        hi[k] = -INFINITY;
    }
    for (int q = 0; q < m->nseq; q++) {
        const gpm_model_seq_t *S = &m->seq[q];
        gpm_mat_t P = GPM_MAT_INIT;
        gpm_clip_t *clip = NULL;
        if ((rc = sub_rows(&m->Y, S->start, S->nframes, &P)) < 0) goto done;
        rc = gpm_feature_decode(&m->layout, s, &P, 0, P.rows, &S->origin, &clip);
        if (rc >= 0 && c->nfeet > 0) rc = foot_positions(c, &P, &S->origin, c->fpos + (size_t)S->start * c->nfeet * 3);
        gpm_mat_destroy(&P);
        if (rc < 0) {
            gpm_clip_destroy(clip);
            goto done;
        }
        for (int t = 0; t < clip->nframes; t++)
            for (int k = 0; k < nch; k++) {
                double v = clip->data[(size_t)t * nch + k];
                if (v < lo[k]) lo[k] = v;
                if (v > hi[k]) hi[k] = v;
            }
        gpm_clip_destroy(clip);
        for (int f = 0; f < c->nfeet; f++) {
            int up = s->up, n = S->nframes;
            double mh = INFINITY;
            for (int t = 0; t < n; t++) {
                double h = c->fpos[(((size_t)S->start + t) * c->nfeet + f) * 3 + up];
                if (h < mh) mh = h;
            }
            c->minh[(size_t)q * c->nfeet + f] = mh;
            for (int t = 0; t + 1 < n; t++) {
                const double *p0 = c->fpos + (((size_t)S->start + t) * c->nfeet + f) * 3;
                const double *p1 = p0 + (size_t)c->nfeet * 3;
                double d[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
                speeds[t] = norm3(d);
            }
            double *sorted = gpm_malloc((size_t)n + 1, sizeof(double));
            if (!sorted) {
                rc = GPM_ENOMEM;
                goto done;
            }
            memcpy(sorted, speeds, (size_t)(n > 1 ? n - 1 : 0) * sizeof(double));
            double sthr = n > 1 ? percentile(sorted, n - 1, c->o->contact_pct) : INFINITY;
            free(sorted);
            for (int t = 0; t < n; t++) {
                double h = c->fpos[(((size_t)S->start + t) * c->nfeet + f) * 3 + up];
                double sp = n > 1 ? speeds[t < n - 1 ? t : n - 2] : 0;
                c->contact[((size_t)S->start + t) * c->nfeet + f] = h - mh <= c->hthr && sp <= sthr;
            }
            for (int t = 0; t + 1 < n; t++)
                if (c->contact[((size_t)S->start + t) * c->nfeet + f] && c->contact[((size_t)S->start + t + 1) * c->nfeet + f]) {
                    ssum += speeds[t];
                    scount++;
                }
        }
    }
    for (int i = 0; i < c->nrot; i++) {
        const gpm_joint_t *J = &s->joints[c->rd[i].joint];
        double chr[3], er[3], largest = 0;
        int nr = 0;
        for (int k = 0; k < J->nchan && nr < 3; k++)
            if (J->chan[k] >= GPM_CH_XROT && J->chan[k] <= GPM_CH_ZROT) {
                chr[nr] = hi[J->chan0 + k] - lo[J->chan0 + k];
                largest = fmax(largest, chr[nr]);
                nr++;
            }
        if (s->source == GPM_SRC_ASF) {
            dof[i] = nr;
            continue;
        }
        /* Decoded Euler channels can swap branch near gimbal lock (a knee flexed past 90 degrees
         * in a ZXY order), so that constant channels appear to move: the count is capped by the
         * directions the rotations really span. */
        expmap_ranges(c, i, er);
        int d = count_varying(chr, nr, largest), e = count_varying(er, 3, er[0]);
        dof[i] = d < e ? d : e;
        gpm_log(GPM_LOG_DEBUG, "eval: %s: rotation channel ranges %.3g %.3g %.3g, principal ranges %.3g %.3g %.3g rad: %d dof",
                J->name, nr > 0 ? chr[0] : 0, nr > 1 ? chr[1] : 0, nr > 2 ? chr[2] : 0, er[0], er[1], er[2], dof[i]);
    }
    *src_speed = scount ? ssum / scount : NAN;
done:
    free(lo);
    free(hi);
    free(speeds);
    return rc;
}

/* ---- plausibility ------------------------------------------------------------------------ */

static int plausibility(const ctx_t *c, int i, const double *trans_v, int ntrans, gpm_eval_joint_t *J)
{
    const gpm_model_t *m = c->m;
    int every = c->o->heldout_every, ntr = 0, nho = 0, rc;
    double *tv = gpm_malloc((size_t)c->N, 3 * sizeof(double));
    double *hv = gpm_malloc((size_t)c->N, 3 * sizeof(double));
    double *nn = gpm_malloc((size_t)c->N, sizeof(double));
    gpm_mat_t X = GPM_MAT_INIT, T = GPM_MAT_INIT;
    gpm_gp_t *gp = NULL;
    double *work = NULL;
    if (!tv || !hv || !nn) {
        rc = GPM_ENOMEM;
        goto done;
    }
    for (int q = 0; q < m->nseq; q++)
        for (int k = 0; k < m->seq[q].nframes; k++) {
            int r = m->seq[q].start + k;
            double v[3];
            gpm_mat_to_expmap(c->srot + ((size_t)r * c->nrot + i) * 9, v);
            memcpy(k % every == every - 1 ? hv + 3 * nho++ : tv + 3 * ntr++, v, sizeof v);
        }
    if (ntr > MAX_TRAIN) {
        int step = (ntr + MAX_TRAIN - 1) / MAX_TRAIN, n = 0;
        for (int k = 0; k < ntr; k += step) memmove(tv + 3 * n++, tv + 3 * k, 3 * sizeof(double));
        ntr = n;
    }
    J->ntrain = ntr;
    J->nheld = nho;
    J->ntrans = ntrans;
    J->held_mean = J->trans_mean = J->ratio = J->lengthscale = NAN;
    if (ntr < 2) {
        rc = 0;
        goto done;
    }
    int npos = 0;
    for (int a = 0; a < ntr; a++) {
        double best = INFINITY;
        for (int b = 0; b < ntr; b++) {
            if (a == b) continue;
            double d[3] = {tv[3 * a] - tv[3 * b], tv[3 * a + 1] - tv[3 * b + 1], tv[3 * a + 2] - tv[3 * b + 2]};
            double dd = norm3(d);
            if (dd < best) best = dd;
        }
        nn[a] = best;
    }
    double ls = percentile(nn, ntr, 50);
    if (!(ls > 1e-9)) {
        /* Many repeated poses: the median of the distinct neighbours is the scale that matters. */
        for (int a = 0; a < ntr; a++)
            if (nn[a] > 1e-9) nn[npos++] = nn[a];
        if (npos == 0) {
            rc = 0;
            goto done;
        }
        ls = percentile(nn, npos, 50);
    }
    J->lengthscale = ls;
    if ((rc = gpm_mat_init(&X, ntr, 3)) < 0 || (rc = gpm_mat_init(&T, ntr, 1)) < 0) goto done;
    for (int a = 0; a < ntr; a++)
        for (int d = 0; d < 3; d++) GPM_AT(&X, a, d) = tv[3 * a + d];
    gpm_kernel_t k = {GPM_KERNEL_RBF, {1.0 / (ls * ls), 1.0, 1.0 / c->o->noise, 0}};
    if ((rc = gpm_gp_init(&gp, &k, &X, &T)) < 0) goto done;
    if (!(work = gpm_malloc((size_t)ntr, sizeof(double)))) {
        rc = GPM_ENOMEM;
        goto done;
    }
    double sum = 0, mean, var;
    for (int a = 0; a < nho; a++) {
        gpm_gp_predict1(gp, hv + 3 * a, 1, &mean, &var, work);
        sum += exp(-(var > 0 ? var : 0));
    }
    J->held_mean = nho ? sum / nho : NAN;
    sum = 0;
    for (int a = 0; a < ntrans; a++) {
        gpm_gp_predict1(gp, trans_v + 3 * a, 1, &mean, &var, work);
        sum += exp(-(var > 0 ? var : 0));
    }
    J->trans_mean = ntrans ? sum / ntrans : NAN;
    J->ratio = J->trans_mean / J->held_mean;
    rc = 0;
done:
    free(tv);
    free(hv);
    free(nn);
    free(work);
    gpm_gp_destroy(gp);
    gpm_mat_destroy(&X);
    gpm_mat_destroy(&T);
    return rc;
}

/* Every joint's plausibility (into joints[]) and their pooled ratios over all joints, the 3-dof and
 * the 1-dof ones (transition mean over held-out mean; NaN where no joint of the kind applies). */
static int plausibility_all(const ctx_t *c, double *const *tv, int ntv, gpm_eval_joint_t *joints, double *all,
                            double *dof3, double *dof1)
{
    double st[3] = {0, 0, 0}, sh[3] = {0, 0, 0}; /* all, 3-dof, 1-dof */
    for (int i = 0; i < c->nrot; i++) {
        gpm_eval_joint_t *J = &joints[i];
        int rc = plausibility(c, i, tv[i], ntv, J);
        if (rc < 0) return rc;
        if (isnan(J->ratio)) continue;
        st[0] += J->trans_mean;
        sh[0] += J->held_mean;
        int g = J->dof == 3 ? 1 : J->dof == 1 ? 2 : -1;
        if (g > 0) {
            st[g] += J->trans_mean;
            sh[g] += J->held_mean;
        }
    }
    *all = sh[0] > 0 ? st[0] / sh[0] : NAN;
    *dof3 = sh[1] > 0 ? st[1] / sh[1] : NAN;
    *dof1 = sh[2] > 0 ? st[2] / sh[2] : NAN;
    return 0;
}

/* ---- paths ----------------------------------------------------------------------------- */

static double fmax_nan(double a, double b)
{
    if (isnan(a)) return b;
    if (isnan(b)) return a;
    return a > b ? a : b;
}

typedef struct {
    double seam_sum;
    long seam_n;
} footacc_t;

static int clampi(int v, int lo, int hi) { return v < lo ? lo : v > hi ? hi : v; }

/* Contact label of foot f in frame k of candidate cand: planted when both frames it blends are
 * planted in their clips (interpolate.h: source row i+da+k, target row j+db-n+1+k, clamped). */
static int blend_label(const ctx_t *c, int cand, int k, int f)
{
    const gpm_model_t *m = c->m;
    const gpm_model_candidate_t *C = &m->candidates[cand];
    if (C->endpoint < 0 || C->endpoint >= m->nendpoints) return -1;
    const gpm_model_endpoint_t *E = &m->endpoints[C->endpoint];
    if (E->a < 0 || E->a >= m->nseq || E->b < 0 || E->b >= m->nseq) return -1;
    const gpm_model_seq_t *A = &m->seq[E->a], *B = &m->seq[E->b];
    int ra = clampi(E->i + C->from_offset + k, 0, A->nframes - 1);
    int rb = clampi(E->j + C->to_offset - C->length + 1 + k, 0, B->nframes - 1);
    return c->contact[((size_t)A->start + ra) * c->nfeet + f] && c->contact[((size_t)B->start + rb) * c->nfeet + f];
}

/* Contact label of foot f in a path frame: the source label for a sample row, the blend label for
 * a candidate row (a refit extra row is matched to the candidate row it copies), -1 when unknown. */
static int frame_label(const ctx_t *c, int seg, int row, const double *pose, int f)
{
    const gpm_model_t *m = c->m;
    if (seg < m->nseq) return c->contact[((size_t)m->seq[seg].start + row) * c->nfeet + f];
    if (seg < m->nseq + m->ncandidates) return blend_label(c, seg - m->nseq, row, f);
    for (int k = 0; k < m->ncandidates; k++) {
        const gpm_mat_t *P = &m->candidates[k].poses;
        if (P->cols != c->D) continue;
        for (int r = 0; r < P->rows; r++) {
            int d = 0;
            while (d < c->D && GPM_AT(P, r, d) == pose[d]) d++;
            if (d == c->D) return blend_label(c, k, r, f);
        }
    }
    return -1;
}

/* A refit extra row does not say which candidate it copies (refit.c numbers them by first use),
 * and matching its pose alone takes the first candidate holding an equal pose: candidates of one
 * end point share poses, and eval on CMU 16 then read the foot labels of a candidate the path
 * does not run through. So each run of extra rows t0..t1-1 of a path is matched as a whole to the
 * first candidate holding those poses as consecutive rows; lseg/lrow receive the candidate
 * segment and row for frame_label. An unmatched run keeps the per-frame search. */
static void resolve_extra_run(const ctx_t *c, const double *poses, int t0, int t1, int *lseg, int *lrow)
{
    const gpm_model_t *m = c->m;
    const int L = t1 - t0, D = c->D;
    for (int k = 0; k < m->ncandidates; k++) {
        const gpm_mat_t *P = &m->candidates[k].poses;
        if (P->cols != D) continue;
        for (int r0 = 0; r0 + L <= P->rows; r0++) {
            int u = 0;
            for (; u < L; u++) {
                int d = 0;
                while (d < D && GPM_AT(P, r0 + u, d) == poses[(size_t)(t0 + u) * D + d]) d++;
                if (d < D) break;
            }
            if (u < L) continue;
            for (u = 0; u < L; u++) {
                lseg[t0 + u] = m->nseq + k;
                lrow[t0 + u] = r0 + u;
            }
            return;
        }
    }
}

/* Smoothness and foot figures of path p; appends its transition frames' exp maps (per joint) to
 * tv (nrot arrays) at *ntv. */
static int eval_path(ctx_t *c, int p, const gpm_eval_joint_t *joints, gpm_eval_path_t *E, double **tv,
                     int *ntv, footacc_t *fa)
{
    const gpm_model_t *m = c->m;
    const gpm_model_path_t *P = &m->paths[p];
    int D = c->D, nseg_seq = m->nseq, rc = 0;
    int n = P->nnodes, ne;
    int *seg = gpm_malloc((size_t)n + 2, sizeof(int)), *row = gpm_malloc((size_t)n + 2, sizeof(int));
    int *lseg = gpm_malloc((size_t)n + 2, sizeof(int)), *lrow = gpm_malloc((size_t)n + 2, sizeof(int));
    double *poses = gpm_malloc((size_t)n + 2, (size_t)D * sizeof(double));
    double *rot = NULL, *w = NULL, *fp = NULL;
    unsigned char *seam = NULL;
    gpm_mat_t PM = GPM_MAT_INIT;
    memset(E, 0, sizeof *E);
    E->from = P->from;
    E->to = P->to;
    E->rank = P->rank;
    E->nnodes = n;
    E->seam_vel = E->seam_acc = E->inner_vel = E->inner_acc = E->foot_seam_speed = NAN;
    if (!seg || !row || !lseg || !lrow || !poses) {
        rc = GPM_ENOMEM;
        goto done;
    }
    /* Extended path: a source frame before, a target frame after, when the clips have them. */
    ne = 0;
    int first_seg, first_row, last_seg, last_row;
    if (n > 0) {
        if ((rc = gpm_eval_node(m, P->nodes[0], NULL, NULL, &first_seg, &first_row)) < 0) goto done;
        if ((rc = gpm_eval_node(m, P->nodes[n - 1], NULL, NULL, &last_seg, &last_row)) < 0) goto done;
        if (first_seg < nseg_seq && first_row > 0) {
            seg[ne] = first_seg;
            row[ne] = first_row - 1;
            get_row(&m->Y, m->seq[first_seg].start + first_row - 1, poses);
            ne++;
        }
        for (int k = 0; k < n; k++, ne++) {
            if ((rc = gpm_eval_node(m, P->nodes[k], poses + (size_t)ne * D, NULL, &seg[ne], &row[ne])) < 0) goto done;
            if (seg[ne] >= nseg_seq) {
                for (int i = 0; i < c->nrot; i++) {
                    double R[9];
                    gpm_eval_pose_rot(&c->rd[i], poses + (size_t)ne * D, R);
                    gpm_mat_to_expmap(R, tv[i] + 3 * (size_t)*ntv);
                }
                (*ntv)++;
                E->ntrans++;
            }
        }
        if (last_seg < nseg_seq && last_row + 1 < m->seq[last_seg].nframes) {
            seg[ne] = last_seg;
            row[ne] = last_row + 1;
            get_row(&m->Y, m->seq[last_seg].start + last_row + 1, poses + (size_t)ne * D);
            ne++;
        }
    }
    if (ne < 2) goto done;
    rot = gpm_malloc((size_t)ne * c->nrot, 9 * sizeof(double));
    w = gpm_malloc((size_t)ne * c->nrot, 3 * sizeof(double));
    seam = gpm_calloc((size_t)ne, 1);
    if (!rot || !w || !seam) {
        rc = GPM_ENOMEM;
        goto done;
    }
    for (int t = 0; t + 1 < ne; t++) {
        seam[t] = !(seg[t] == seg[t + 1] && row[t + 1] == row[t] + 1);
        E->nseams += seam[t];
    }
    for (int t = 0; t < ne; t++)
        for (int i = 0; i < c->nrot; i++) gpm_eval_pose_rot(&c->rd[i], poses + (size_t)t * D, rot + ((size_t)t * c->nrot + i) * 9);
    for (int t = 0; t + 1 < ne; t++)
        for (int i = 0; i < c->nrot; i++) {
            double *wt = w + ((size_t)t * c->nrot + i) * 3;
            gpm_eval_body_velocity(rot + ((size_t)t * c->nrot + i) * 9, rot + ((size_t)(t + 1) * c->nrot + i) * 9, wt);
            if (joints[i].vel_ref > 0) {
                double r = norm3(wt) / joints[i].vel_ref;
                if (seam[t]) E->seam_vel = fmax_nan(E->seam_vel, r);
                else E->inner_vel = fmax_nan(E->inner_vel, r);
            }
            if (t > 0 && joints[i].acc_ref > 0) {
                const double *wp = wt - (size_t)c->nrot * 3;
                double d[3] = {wt[0] - wp[0], wt[1] - wp[1], wt[2] - wp[2]};
                double r = norm3(d) / joints[i].acc_ref;
                if (seam[t] || seam[t - 1]) E->seam_acc = fmax_nan(E->seam_acc, r);
                else E->inner_acc = fmax_nan(E->inner_acc, r);
            }
        }
    E->smooth_ok = !(E->seam_vel > c->o->smooth_factor) && !(E->seam_acc > c->o->smooth_factor);
    /* Foot sliding near the seams. */
    if (c->nfeet > 0 && E->nseams > 0) {
        const int extra = m->nseq + m->ncandidates; /* gpm_eval_node's segment of refit extra rows */
        memcpy(lseg, seg, (size_t)ne * sizeof(int));
        memcpy(lrow, row, (size_t)ne * sizeof(int));
        for (int t = 0; t < ne;) {
            if (seg[t] != extra) {
                t++;
                continue;
            }
            int t1 = t + 1;
            while (t1 < ne && seg[t1] == extra && row[t1] == row[t1 - 1] + 1) t1++;
            resolve_extra_run(c, poses, t, t1, lseg, lrow);
            t = t1;
        }
        if ((rc = gpm_mat_init(&PM, ne, D)) < 0) goto done;
        for (int t = 0; t < ne; t++)
            for (int d = 0; d < D; d++) GPM_AT(&PM, t, d) = poses[(size_t)t * D + d];
        if (!(fp = gpm_malloc((size_t)ne * c->nfeet, 3 * sizeof(double)))) {
            rc = GPM_ENOMEM;
            goto done;
        }
        int sq = P->from >= 0 && P->from < m->nseq ? P->from : 0;
        if ((rc = foot_positions(c, &PM, &m->seq[sq].origin, fp)) < 0) goto done;
        double sum = 0;
        long cnt = 0;
        for (int f = 0; f < c->nfeet; f++) {
            double mh = INFINITY;
            if (P->from >= 0 && P->from < m->nseq) mh = fmin(mh, c->minh[(size_t)P->from * c->nfeet + f]);
            if (P->to >= 0 && P->to < m->nseq) mh = fmin(mh, c->minh[(size_t)P->to * c->nfeet + f]);
            for (int t = 0; t + 1 < ne; t++) {
                int near = 0;
                for (int s = t - c->o->seam_window; s <= t + c->o->seam_window && !near; s++)
                    if (s >= 0 && s + 1 < ne && seam[s]) near = 1;
                if (!near) continue;
                int in[2];
                for (int e = 0; e < 2; e++) {
                    int u = t + e, lab = frame_label(c, lseg[u], lrow[u], poses + (size_t)u * D, f);
                    in[e] = lab >= 0 ? lab : fp[((size_t)u * c->nfeet + f) * 3 + m->skel->up] - mh <= c->hthr;
                }
                if (!in[0] || !in[1]) continue;
                const double *p0 = fp + ((size_t)t * c->nfeet + f) * 3, *p1 = p0 + (size_t)c->nfeet * 3;
                double d[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]};
                sum += norm3(d);
                cnt++;
            }
        }
        E->foot_steps = (int)cnt;
        E->foot_seam_speed = cnt ? sum / cnt : NAN;
        fa->seam_sum += sum;
        fa->seam_n += cnt;
    }
done:
    free(seg);
    free(row);
    free(lseg);
    free(lrow);
    free(poses);
    free(rot);
    free(w);
    free(seam);
    free(fp);
    gpm_mat_destroy(&PM);
    return rc;
}

/* Percentile references of the joints' angular velocity and acceleration over the sample steps. */
static int smooth_refs(const ctx_t *c, gpm_eval_joint_t *joints)
{
    const gpm_model_t *m = c->m;
    double *vel = gpm_malloc((size_t)c->N + 1, sizeof(double)), *acc = gpm_malloc((size_t)c->N + 1, sizeof(double));
    if (!vel || !acc) {
        free(vel);
        free(acc);
        return GPM_ENOMEM;
    }
    for (int i = 0; i < c->nrot; i++) {
        int nv = 0, na = 0;
        for (int q = 0; q < m->nseq; q++) {
            double wp[3] = {0, 0, 0};
            for (int k = 0; k + 1 < m->seq[q].nframes; k++) {
                int r = m->seq[q].start + k;
                double wt[3];
                gpm_eval_body_velocity(c->srot + ((size_t)r * c->nrot + i) * 9, c->srot + ((size_t)(r + 1) * c->nrot + i) * 9, wt);
                vel[nv++] = norm3(wt);
                if (k > 0) {
                    double d[3] = {wt[0] - wp[0], wt[1] - wp[1], wt[2] - wp[2]};
                    acc[na++] = norm3(d);
                }
                memcpy(wp, wt, sizeof wp);
            }
        }
        joints[i].vel_ref = percentile(vel, nv, c->o->smooth_pct);
        joints[i].acc_ref = percentile(acc, na, c->o->smooth_pct);
    }
    free(vel);
    free(acc);
    return 0;
}

int gpm_eval_run(const gpm_model_t *m, const gpm_eval_opts_t *o, gpm_eval_t **out)
{
    gpm_eval_opts_t defaults;
    ctx_t c;
    gpm_eval_t *e = NULL;
    double **tv = NULL;
    int *dof = NULL, ntv = 0, rc;
    footacc_t fa = {0, 0};

    *out = NULL;
    if (!o) {
        gpm_eval_opts_init(&defaults);
        o = &defaults;
    }
    if ((rc = gpm_eval_opts_check(o)) < 0) return rc;
    if (m->stage < GPM_STAGE_GRAPH)
        return gpm_error(GPM_EUSAGE, "eval: model is at stage %s, expected graph or later", gpm_model_stage_name(m->stage));
    if (!m->skel || m->layout.nfull == 0)
        return gpm_error(GPM_EUSAGE, "eval: model has no skeleton or feature layout (a matrix fit)");
    if (m->Y.rows == 0 || m->Y.cols != m->layout.ndims || m->Y.rows != m->X.rows)
        return gpm_error(GPM_EUSAGE, "eval: model holds no training poses in its layout (Y %d x %d)", m->Y.rows, m->Y.cols);
    memset(&c, 0, sizeof c);
    c.m = m;
    c.o = o;
    c.N = m->Y.rows;
    c.D = m->Y.cols;
    for (int q = 0; q < m->nseq; q++)
        if (m->seq[q].start < 0 || m->seq[q].nframes < 1 || m->seq[q].start + m->seq[q].nframes > c.N)
            return gpm_error(GPM_EDATA, "eval: sequence %d rows out of range", q);
    if ((rc = gpm_eval_rot_dims(m, &c.rd, &c.nrot)) < 0) return rc;
    find_feet(m->skel, c.feet, &c.nfeet);
    {
        double unit = m->skel->unit_m;
        c.hthr = unit > 0 ? o->contact_height / unit : 0.02 * gpm_skeleton_height(m->skel);
    }
    e = gpm_calloc(1, sizeof *e);
    dof = gpm_calloc((size_t)c.nrot + 1, sizeof(int));
    c.srot = gpm_malloc((size_t)c.N * (c.nrot + 1), 9 * sizeof(double));
    c.fpos = gpm_malloc((size_t)c.N * (c.nfeet + 1), 3 * sizeof(double));
    c.contact = gpm_calloc((size_t)c.N * (c.nfeet + 1), 1);
    c.minh = gpm_malloc((size_t)m->nseq * (c.nfeet + 1) + 1, sizeof(double));
    tv = gpm_calloc((size_t)c.nrot + 1, sizeof(double *));
    if (!e || !dof || !c.srot || !c.fpos || !c.contact || !c.minh || !tv) {
        rc = GPM_ENOMEM;
        goto fail;
    }
    e->njoints = c.nrot;
    e->npaths = m->npaths;
    e->joints = gpm_calloc((size_t)c.nrot + 1, sizeof(gpm_eval_joint_t));
    e->paths = gpm_calloc((size_t)m->npaths + 1, sizeof(gpm_eval_path_t));
    if (!e->joints || !e->paths) {
        rc = GPM_ENOMEM;
        goto fail;
    }
    e->nfeet = c.nfeet;
    memcpy(e->feet, c.feet, sizeof c.feet);
    e->contact_height_units = c.hthr;
    {
        double *pose = gpm_malloc((size_t)c.D, sizeof(double));
        if (!pose) {
            rc = GPM_ENOMEM;
            goto fail;
        }
        for (int r = 0; r < c.N; r++) {
            get_row(&m->Y, r, pose);
            for (int i = 0; i < c.nrot; i++) gpm_eval_pose_rot(&c.rd[i], pose, c.srot + ((size_t)r * c.nrot + i) * 9);
        }
        free(pose);
    }
    if ((rc = scan_sources(&c, dof, &e->source_contact_speed)) < 0) goto fail;
    for (int i = 0; i < c.nrot; i++) {
        e->joints[i].joint = c.rd[i].joint;
        e->joints[i].dof = dof[i];
    }
    if ((rc = smooth_refs(&c, e->joints)) < 0) goto fail;
    long total_nodes = 0;
    for (int p = 0; p < m->npaths; p++) total_nodes += m->paths[p].nnodes;
    for (int i = 0; i < c.nrot; i++)
        if (!(tv[i] = gpm_malloc((size_t)total_nodes + 1, 3 * sizeof(double)))) {
            rc = GPM_ENOMEM;
            goto fail;
        }
    e->seam_vel_ratio = e->seam_acc_ratio = e->inner_vel_ratio = e->inner_acc_ratio = NAN;
    e->min_len = e->max_len = 0;
    double lsum = 0;
    for (int p = 0; p < m->npaths; p++) {
        gpm_eval_path_t *E = &e->paths[p];
        if ((rc = eval_path(&c, p, e->joints, E, tv, &ntv, &fa)) < 0) {
            gpm_error_wrap(rc, "eval: path %d", p);
            goto fail;
        }
        e->seam_vel_ratio = fmax_nan(e->seam_vel_ratio, E->seam_vel);
        e->seam_acc_ratio = fmax_nan(e->seam_acc_ratio, E->seam_acc);
        e->inner_vel_ratio = fmax_nan(e->inner_vel_ratio, E->inner_vel);
        e->inner_acc_ratio = fmax_nan(e->inner_acc_ratio, E->inner_acc);
        e->smooth_fail += !E->smooth_ok;
        lsum += E->nnodes;
        if (p == 0 || E->nnodes < e->min_len) e->min_len = E->nnodes;
        if (p == 0 || E->nnodes > e->max_len) e->max_len = E->nnodes;
    }
    e->mean_len = m->npaths ? lsum / m->npaths : NAN;
    e->seam_contact_speed = fa.seam_n ? fa.seam_sum / fa.seam_n : NAN;
    e->foot_slide_ratio = e->seam_contact_speed / e->source_contact_speed;
    if ((rc = plausibility_all(&c, tv, ntv, e->joints, &e->plaus_all, &e->plaus_3dof, &e->plaus_1dof)) < 0) goto fail;
    rc = 0;
    *out = e;
    e = NULL;
fail:
    if (tv)
        for (int i = 0; i < c.nrot; i++) free(tv[i]);
    free(tv);
    free(dof);
    free(c.rd);
    free(c.srot);
    free(c.fpos);
    free(c.contact);
    free(c.minh);
    gpm_eval_destroy(e);
    return rc;
}

/* ---- output -------------------------------------------------------------------------------- */

static int put_real(gpm_str_t *s, const char *key, double v)
{
    if (isnan(v) || isinf(v)) return gpm_str_printf(s, "\t%s=nan", key);
    return gpm_str_printf(s, "\t%s=%.4f", key, v);
}

int gpm_eval_line(const gpm_eval_t *e, gpm_str_t *out)
{
    int rc = 0;
    if ((rc = gpm_str_puts(out, "eval")) < 0) return rc;
    if ((rc = put_real(out, "plaus_all", e->plaus_all)) < 0 || (rc = put_real(out, "plaus_3dof", e->plaus_3dof)) < 0 ||
        (rc = put_real(out, "plaus_1dof", e->plaus_1dof)) < 0 ||
        (rc = put_real(out, "seam_vel_ratio", e->seam_vel_ratio)) < 0 ||
        (rc = put_real(out, "seam_acc_ratio", e->seam_acc_ratio)) < 0 ||
        (rc = put_real(out, "inner_vel_ratio", e->inner_vel_ratio)) < 0 ||
        (rc = put_real(out, "inner_acc_ratio", e->inner_acc_ratio)) < 0 ||
        (rc = gpm_str_printf(out, "\tsmooth_fail=%d", e->smooth_fail)) < 0 ||
        (rc = put_real(out, "foot_slide_ratio", e->foot_slide_ratio)) < 0 ||
        (rc = gpm_str_printf(out, "\tpaths=%d", e->npaths)) < 0 || (rc = put_real(out, "mean_len", e->mean_len)) < 0 ||
        (rc = gpm_str_printf(out, "\tmin_len=%d\tmax_len=%d\n", e->min_len, e->max_len)) < 0)
        return rc;
    return 0;
}

static const char *fmt4(char *buf, size_t n, double v)
{
    if (isnan(v) || isinf(v)) snprintf(buf, n, "nan");
    else snprintf(buf, n, "%.4f", v);
    return buf;
}

int gpm_eval_report(const gpm_eval_t *e, const gpm_model_t *m, gpm_str_t *out)
{
    char a[32], b[32], c[32], d[32], f[32];
    int rc;
#define P(...) do { if ((rc = gpm_str_printf(out, __VA_ARGS__)) < 0) return rc; } while (0)
    P("# kinematic plausibility: score exp(-posterior variance), transition frames vs held-out frames\n");
    P("joint\tdof\ttrain\theld\ttrans\tlengthscale\theld_mean\ttrans_mean\tratio\tvel_ref\tacc_ref\n");
    for (int i = 0; i < e->njoints; i++) {
        const gpm_eval_joint_t *J = &e->joints[i];
        char g[32], h[32];
        P("%s\t%d\t%d\t%d\t%d\t%s\t%s\t%s\t%s\t%s\t%s\n", m->skel->joints[J->joint].name, J->dof, J->ntrain, J->nheld,
          J->ntrans, fmt4(a, sizeof a, J->lengthscale), fmt4(b, sizeof b, J->held_mean), fmt4(c, sizeof c, J->trans_mean),
          fmt4(d, sizeof d, J->ratio), fmt4(g, sizeof g, J->vel_ref), fmt4(h, sizeof h, J->acc_ref));
    }
    P("plausibility\tall %s\t3-dof %s\t1-dof %s\n", fmt4(a, sizeof a, e->plaus_all), fmt4(b, sizeof b, e->plaus_3dof),
      fmt4(c, sizeof c, e->plaus_1dof));
    P("# smoothness: largest ratio of joint angular velocity / acceleration to the source percentile\n");
    P("path\tfrom\tto\trank\tnodes\ttrans\tseams\tseam_vel\tseam_acc\tinner_vel\tinner_acc\tfoot_speed\tsmooth\n");
    for (int p = 0; p < e->npaths; p++) {
        const gpm_eval_path_t *E = &e->paths[p];
        const char *fa = E->from >= 0 && E->from < m->nseq ? m->seq[E->from].action : "?";
        const char *ta = E->to >= 0 && E->to < m->nseq ? m->seq[E->to].action : "?";
        P("%d\t%s\t%s\t%d\t%d\t%d\t%d\t%s\t%s\t%s\t%s\t%s\t%s\n", p + 1, fa, ta, E->rank + 1, E->nnodes, E->ntrans, E->nseams,
          fmt4(a, sizeof a, E->seam_vel), fmt4(b, sizeof b, E->seam_acc), fmt4(c, sizeof c, E->inner_vel),
          fmt4(d, sizeof d, E->inner_acc), fmt4(f, sizeof f, E->foot_seam_speed), E->smooth_ok ? "ok" : "FAIL");
    }
    P("# foot sliding: contact = within %s units of the clip's lowest foot height and slow; feet:",
      fmt4(a, sizeof a, e->contact_height_units));
    for (int k = 0; k < e->nfeet; k++) P(" %s", m->skel->joints[e->feet[k]].name);
    P("\nfoot_contact_speed\tsource %s\tseams %s\tratio %s (units per frame)\n", fmt4(a, sizeof a, e->source_contact_speed),
      fmt4(b, sizeof b, e->seam_contact_speed), fmt4(c, sizeof c, e->foot_slide_ratio));
    P("paths\t%d\tmean length %s\tmin %d\tmax %d\tsmoothness failures %d\n", e->npaths, fmt4(a, sizeof a, e->mean_len),
      e->min_len, e->max_len, e->smooth_fail);
#undef P
    return gpm_eval_line(e, out);
}

/* ---- the clips as written ------------------------------------------------------------------- */

/* A model source as the BVH writer (export's default unit) and reader give it back: one skeleton
 * form with the clips. */
static int source_bvh(const gpm_model_t *m, int q, gpm_clip_t **out)
{
    gpm_clip_t *c = NULL;
    *out = NULL;
    int rc = gpm_export_source_clip(m, q, &c);
    if (rc >= 0) rc = gpm_bvh_reread(c, NULL, m->seq[q].source ? m->seq[q].source : "source", out);
    gpm_clip_destroy(c);
    return rc;
}

/* A copy of c in skeleton units of unit_m metres (clips may be written with --out-unit). NULL on
 * failure. */
static gpm_clip_t *clip_in_unit(const gpm_clip_t *c, double unit_m)
{
    gpm_clip_t *d = gpm_clip_dup(c);
    if (!d || !(c->skel->unit_m > 0) || !(unit_m > 0)) return d;
    double k = c->skel->unit_m / unit_m;
    gpm_skeleton_t *s = d->skel;
    for (int j = 0; j < s->njoints; j++) {
        gpm_joint_t *J = &s->joints[j];
        for (int i = 0; i < 3; i++) J->offset[i] *= k;
        for (int ch = 0; ch < J->nchan; ch++)
            if (J->chan[ch] >= GPM_CH_XPOS && J->chan[ch] <= GPM_CH_ZPOS)
                for (int t = 0; t < d->nframes; t++) d->data[(size_t)t * s->nchan + J->chan0 + ch] *= k;
    }
    s->unit_m = unit_m;
    return d;
}

/* Largest world displacement of a non-end-site joint between consecutive frames (pos: 3 per joint). */
static double largest_step(const gpm_skeleton_t *s, const double *p0, const double *p1)
{
    double best = 0;
    for (int j = 0; j < s->njoints; j++) {
        if (s->joints[j].end_site) continue;
        double d[3] = {p1[3 * j] - p0[3 * j], p1[3 * j + 1] - p0[3 * j + 1], p1[3 * j + 2] - p0[3 * j + 2]};
        best = fmax(best, norm3(d));
    }
    return best;
}

/* Append to pool the speed of each foot in the frames it is in contact, more than `edge` frames
 * (at most a quarter of the contact) inside that contact (touch-down and lift-off move fast by
 * nature): the slowest of its points in
 * contact, as a foot rolling over its toe is planted at the toe while its heel rises, and a
 * skating foot moves every point. Returns the new count. */
static int pool_core(const unsigned char *con, const double *speed, int nf, int np, int edge, double *pool, int npool)
{
    for (int f = 0; 2 * f < np; f++) {
        int pa = 2 * f, pt = 2 * f + 1 < np ? 2 * f + 1 : 2 * f;
#define ON(t) (con[(size_t)(t) * np + pa] || con[(size_t)(t) * np + pt])
        for (int t = 0; t < nf;) {
            if (!ON(t)) {
                t++;
                continue;
            }
            int e = t, k;
            while (e < nf && ON(e)) e++;
            /* a short contact keeps its middle half; one shorter than 4 frames, whose quarter is
             * no frame, is kept whole */
            k = edge < (e - t) / 4 ? edge : (e - t) / 4;
            /* an end the clip cuts is no touch-down or lift-off */
            for (int u = t > 0 ? t + k : t; u < (e < nf ? e - k : e); u++) {
                double v = INFINITY;
                if (con[(size_t)u * np + pa]) v = speed[(size_t)u * np + pa];
                if (con[(size_t)u * np + pt]) v = fmin(v, speed[(size_t)u * np + pt]);
                gpm_log(GPM_LOG_DEBUG, "eval: foot %d frame %d (contact %d-%d) speed %.3f m/s", f + 1, u + 1, t + 1, e, v);
                pool[npool++] = v;
            }
            t = e;
        }
#undef ON
    }
    return npool;
}

/* The seconds of an action a clip of n frames must show (eval.h). */
static double min_action_s(const gpm_eval_opts_t *o, int n, double ft)
{
    double len = n * ft;
    return len < 3 * o->min_action ? len / 3 : o->min_action;
}

int gpm_eval_clips(const gpm_model_t *m, const gpm_eval_opts_t *o, const gpm_eval_clip_t *clips, int n,
                   gpm_eval_t **out)
{
    gpm_eval_opts_t defaults;
    gpm_eval_t *e = NULL;
    gpm_clip_t **src = NULL;
    ctx_t c;
    double **tv = NULL, *pos = NULL, *pts = NULL, *speed = NULL, *pool = NULL, *steps = NULL, *spool = NULL;
    int *soff = NULL;
    gpm_clip_t *scaled = NULL;
    double *lo = NULL, *hi = NULL, floor[GPM_CONTACT_MAX_POINTS];
    unsigned char *con = NULL;
    gpm_slide_t *ep = NULL, *slpool = NULL;
    int *sloff = NULL, maxep = 0;
    int rc = GPM_ENOMEM, ntv = 0;
    *out = NULL;
    memset(&c, 0, sizeof c);
    if (!o) {
        gpm_eval_opts_init(&defaults);
        o = &defaults;
    }
    if ((rc = gpm_eval_opts_check(o)) < 0) return rc;
    if (!m->skel || m->layout.nfull == 0 || m->Y.rows == 0 || m->Y.cols != m->layout.ndims)
        return gpm_error(GPM_EUSAGE, "eval: the model holds no skeleton, layout or training poses");
    if (n < 0 || (n > 0 && !clips)) return gpm_error(GPM_EUSAGE, "eval: %d clips", n);
    c.m = m;
    c.o = o;
    c.N = m->Y.rows;
    rc = GPM_ENOMEM;
    if (!(e = gpm_calloc(1, sizeof *e)) || !(src = gpm_calloc((size_t)m->nseq + 1, sizeof *src))) goto fail;
    for (int q = 0; q < m->nseq; q++) {
        if ((rc = source_bvh(m, q, &src[q])) < 0) goto fail;
        if (src[q]->nframes != m->seq[q].nframes) {
            rc = gpm_error(GPM_EDATA, "eval: source %d decodes to %d frames, expected %d", q, src[q]->nframes,
                           m->seq[q].nframes);
            goto fail;
        }
    }
    const gpm_skeleton_t *S = src[0]->skel;
    const double unit = gpm_contact_unit(S), ft = src[0]->frame_time;
    const int nj = S->njoints, N = c.N;
    /* joints: every rotating joint but the trajectory joint and those above it (their rotation is
     * the heading and the static top joints) */
    int traj = m->layout.traj_joint >= 0 && m->layout.traj_joint < m->skel->njoints
                   ? gpm_skeleton_find(S, m->skel->joints[m->layout.traj_joint].name) : -1;
    rc = GPM_ENOMEM;
    if (!(c.rd = gpm_calloc((size_t)nj + 1, sizeof *c.rd))) goto fail;
    for (int j = 0; j < nj; j++) {
        const gpm_joint_t *J = &S->joints[j];
        int nr = 0, above = 0;
        for (int k = 0; k < J->nchan; k++) nr += J->chan[k] >= GPM_CH_XROT && J->chan[k] <= GPM_CH_ZROT;
        for (int a = traj; a >= 0 && !above; a = S->joints[a].parent) above = a == j;
        if (J->end_site || nr == 0 || above) continue;
        c.rd[c.nrot++].joint = j;
    }
    if (!(c.srot = gpm_malloc((size_t)N * (size_t)(c.nrot + 1), 9 * sizeof(double))) ||
        !(pos = gpm_malloc((size_t)nj, 12 * sizeof(double))) || !(e->joints = gpm_calloc((size_t)c.nrot + 1, sizeof *e->joints)) ||
        !(tv = gpm_calloc((size_t)c.nrot + 1, sizeof *tv)) || !(steps = gpm_malloc((size_t)N + 1, sizeof *steps)) ||
        !(lo = gpm_malloc((size_t)S->nchan + 1, sizeof *lo)) || !(hi = gpm_malloc((size_t)S->nchan + 1, sizeof *hi)))
        goto fail;
    for (int k = 0; k < S->nchan; k++) {
        lo[k] = INFINITY;
        hi[k] = -INFINITY;
    }
    /* sources: rotations, channel ranges, per-frame largest step */
    int nsteps = 0;
    for (int q = 0; q < m->nseq; q++) {
        const gpm_clip_t *C = src[q];
        double *prev = NULL;
        if (!(prev = gpm_malloc((size_t)nj, 3 * sizeof *prev))) goto fail;
        for (int t = 0; t < C->nframes; t++) {
            const double *fr = C->data + (size_t)t * S->nchan;
            size_t r = (size_t)m->seq[q].start + t;
            for (int i = 0; i < c.nrot; i++) gpm_joint_local_rotation(&S->joints[c.rd[i].joint], fr, c.srot + (r * c.nrot + i) * 9);
            for (int k = 0; k < S->nchan; k++) {
                lo[k] = fmin(lo[k], fr[k]);
                hi[k] = fmax(hi[k], fr[k]);
            }
            gpm_skeleton_fk(S, fr, pos, NULL);
            if (t > 0) steps[nsteps++] = largest_step(S, prev, pos) * unit;
            memcpy(prev, pos, (size_t)nj * 3 * sizeof *prev);
        }
        free(prev);
    }
    e->src_step_p99 = percentile(steps, nsteps, 99);
    /* dof per joint as (i) counts it: the model's ASF dof, else the varying channels capped by the
     * exp maps' principal ranges */
    for (int i = 0; i < c.nrot; i++) {
        const gpm_joint_t *J = &S->joints[c.rd[i].joint];
        gpm_eval_joint_t *EJ = &e->joints[i];
        EJ->joint = c.rd[i].joint;
        snprintf(EJ->name, sizeof EJ->name, "%s", J->name);
        int mj = gpm_skeleton_find(m->skel, J->name), nr = 0;
        double chr[3], er[3], largest = 0;
        for (int k = 0; k < J->nchan && nr < 3; k++)
            if (J->chan[k] >= GPM_CH_XROT && J->chan[k] <= GPM_CH_ZROT) {
                chr[nr] = hi[J->chan0 + k] - lo[J->chan0 + k];
                largest = fmax(largest, chr[nr++]);
            }
        if (m->skel->source == GPM_SRC_ASF && mj >= 0) {
            const gpm_joint_t *MJ = &m->skel->joints[mj];
            EJ->dof = 0;
            for (int k = 0; k < MJ->nchan; k++) EJ->dof += MJ->chan[k] >= GPM_CH_XROT && MJ->chan[k] <= GPM_CH_ZROT;
        } else {
            expmap_ranges(&c, i, er);
            int d = count_varying(chr, nr, largest), x = count_varying(er, 3, er[0]);
            EJ->dof = d < x ? d : x;
        }
    }
    e->njoints = c.nrot;
    if ((rc = smooth_refs(&c, e->joints)) < 0) goto fail;
    /* feet, floor and the sources' contact speeds */
    if ((rc = gpm_feet_find(S, o->feet, &e->cfeet)) < 0) goto fail;
    const gpm_feet_t *F = &e->cfeet;
    const int np = F->npoints;
    for (int p = 0; p < GPM_CONTACT_MAX_POINTS; p++) floor[p] = INFINITY;
    for (int p = 0; p < np; p++) {
        int j = gpm_feet_point_joint(F, p);
        snprintf(e->cfeet_names[p], sizeof e->cfeet_names[p], "%s", j >= 0 ? S->joints[j].name : "-");
    }
    int maxf = 0;
    for (int k = 0; k < n; k++) maxf = clips[k].clip && clips[k].clip->nframes > maxf ? clips[k].clip->nframes : maxf;
    for (int q = 0; q < m->nseq; q++) maxf = src[q]->nframes > maxf ? src[q]->nframes : maxf;
    rc = GPM_ENOMEM;
    if (!(speed = gpm_malloc((size_t)maxf * (np + 1), sizeof *speed)) || !(con = gpm_malloc((size_t)maxf * (np + 1), 1)) ||
        !(pool = gpm_malloc((size_t)(N > maxf ? N : maxf) * (np + 1), sizeof *pool)) ||
        !(spool = gpm_malloc((size_t)N * (np + 1), sizeof *spool)) || !(soff = gpm_calloc((size_t)m->nseq + 2, sizeof *soff)) ||
        !(ep = gpm_malloc((size_t)(maxep = np * ((maxf + 1) / 2) + 1), sizeof *ep)) ||
        !(slpool = gpm_malloc((size_t)np * ((N + 1) / 2 + m->nseq) + 1, sizeof *slpool)) ||
        !(sloff = gpm_calloc((size_t)m->nseq + 2, sizeof *sloff)))
        goto fail;
    e->src_foot_med = e->src_foot_p95 = NAN;
    if (np > 0) {
        for (int q = 0; q < m->nseq; q++) {
            if ((rc = gpm_contact_track(src[q], F, &pts)) < 0) goto fail;
            gpm_contact_floor_add(pts, src[q]->nframes, np, S->up, &o->contact, floor);
            free(pts);
            pts = NULL;
        }
        int npool = 0;
        for (int q = 0; q < m->nseq; q++) {
            int nf = src[q]->nframes;
            if ((rc = gpm_contact_track(src[q], F, &pts)) < 0) goto fail;
            if ((rc = gpm_contact_detect(pts, nf, np, ft, unit, S->up, floor, &o->contact, con)) < 0) goto fail;
            gpm_contact_speed(pts, nf, np, ft, unit, speed);
            soff[q] = npool;
            npool = pool_core(con, speed, nf, np, (int)ceil(o->contact_edge / ft - 1e-9), spool, npool);
            soff[q + 1] = npool;
            int ns = gpm_contact_slides(pts, speed, con, nf, np, ft, unit, S->up, floor, &o->contact, ep, maxep);
            sloff[q + 1] = sloff[q] + ns;
            for (int i = 0; i < ns; i++) {
                slpool[sloff[q] + i] = ep[i];
                gpm_log(GPM_LOG_DEBUG, "eval: source %d %s frames %d-%d floor slide %.3f m (lowest %.3f m)", q + 1,
                        e->cfeet_names[ep[i].point], ep[i].first + 1, ep[i].first + ep[i].n, ep[i].dist, ep[i].hmin);
            }
            free(pts);
            pts = NULL;
        }
        if (npool > 0) {
            memcpy(pool, spool, (size_t)npool * sizeof *pool);
            e->src_foot_p95 = percentile(pool, npool, 95);
            e->src_foot_med = percentile(pool, npool, 50);
        }
    }
    /* the clips */
    long total = 0;
    for (int k = 0; k < n; k++) total += clips[k].clip ? clips[k].clip->nframes : 0;
    for (int i = 0; i < c.nrot; i++)
        if (!(tv[i] = gpm_malloc((size_t)total + 1, 3 * sizeof(double)))) goto fail;
    if (!(e->clips = gpm_calloc((size_t)n + 1, sizeof *e->clips))) goto fail;
    e->nclips = n;
    e->seam_vel_ratio = e->seam_acc_ratio = e->inner_vel_ratio = e->inner_acc_ratio = NAN;
    e->foot_ratio_max = e->floor_mm_max = e->slide_ratio_max = e->seam_jump_max = e->lead_min_s = e->trans_min_s = e->trans_max_s = NAN;
    for (int k = 0; k < n; k++) {
        const gpm_eval_clip_t *K = &clips[k];
        gpm_eval_clipres_t *R = &e->clips[k];
        char msg[256];
        snprintf(R->name, sizeof R->name, "%s", K->name ? K->name : "clip");
        gpm_clip_destroy(scaled);
        scaled = K->clip ? clip_in_unit(K->clip, S->unit_m) : NULL;
        const gpm_clip_t *C = scaled;
        if (K->clip && !C) {
            rc = GPM_ENOMEM;
            goto fail;
        }
        if (!C || gpm_skeleton_compare(S, C->skel, 1e-3 * gpm_skeleton_height(S), msg, sizeof msg)) {
            rc = gpm_error(GPM_EDATA, "eval: %s is not a clip of this model's skeleton (%s)", R->name, C ? msg : "empty");
            goto fail;
        }
        int nf = C->nframes;
        double cft = C->frame_time > 0 ? C->frame_time : ft;
        int known = K->lead_in >= 0 && K->path_frames >= 0 && K->lead_out >= 0 &&
                    K->lead_in + K->path_frames + K->lead_out == nf;
        int t0 = known ? K->lead_in : 0, t1 = known ? K->lead_in + K->path_frames : nf; /* transition [t0, t1) */
        R->nframes = nf;
        R->duration = nf * cft;
        R->trans_s = known ? K->path_frames * cft : NAN;
        R->lead_in_s = known ? K->lead_in * cft : NAN;
        R->lead_out_s = known ? K->lead_out * cft : NAN;
        R->min_in_s = K->source_seq >= 0 && K->source_seq < m->nseq ? min_action_s(o, m->seq[K->source_seq].nframes, ft) : o->min_action;
        R->min_out_s = K->target_seq >= 0 && K->target_seq < m->nseq ? min_action_s(o, m->seq[K->target_seq].nframes, ft) : o->min_action;
        R->seam_vel = R->seam_acc = R->inner_vel = R->inner_acc = R->seam_jump = NAN;
        R->foot_med = R->foot_p95 = R->foot_ratio = R->foot_ref = NAN;
        R->slide_m = R->slide_ratio = R->slide_ref[0] = R->slide_ref[1] = NAN;
        R->floor_mm = 0;
        /* seams: the steps from the path's first node (a source frame) into the blend and from the
         * blend into its last node (a target frame), as the path eval (ii) takes them. They were the
         * steps t0-1 -> t0 and t1-1 -> t1, two captured steps of the source and the target: on
         * Bandai walk + run the seam that failed the smoothness check was the run's own
         * shoulder at frames dst .. dst+2 (1.61x the pooled p99), for both methods alike. */
        int seam_a = known && K->path_frames >= 2 ? t0 : -1, seam_b = known && K->path_frames >= 2 ? t1 - 2 : -1;
        /* plausibility over the blended frames: the path's two end nodes are captured frames and
         * would score ~1 trivially, more so in a short path (as (i) leaves them out) */
        int p0 = known && K->path_frames > 2 ? t0 + 1 : t0, p1 = known && K->path_frames > 2 ? t1 - 1 : t1;
        double *prevpos = NULL, *rot = NULL;
        if (!(prevpos = gpm_malloc((size_t)nj, 3 * sizeof *prevpos)) ||
            !(rot = gpm_malloc((size_t)nf * (c.nrot + 1), 9 * sizeof *rot))) {
            free(prevpos);
            rc = GPM_ENOMEM;
            goto fail;
        }
        for (int t = 0; t < nf; t++) {
            const double *fr = C->data + (size_t)t * C->skel->nchan;
            gpm_skeleton_fk(C->skel, fr, pos, NULL);
            if (t > 0 && (t - 1 == seam_a || t - 1 == seam_b)) {
                double r = largest_step(S, prevpos, pos) * unit / e->src_step_p99;
                R->seam_jump = fmax_nan(R->seam_jump, r);
            }
            memcpy(prevpos, pos, (size_t)nj * 3 * sizeof *prevpos);
            for (int i = 0; i < c.nrot; i++) {
                double *Rm = rot + ((size_t)t * c.nrot + i) * 9;
                gpm_joint_local_rotation(&C->skel->joints[c.rd[i].joint], fr, Rm);
                if (t >= p0 && t < p1) gpm_mat_to_expmap(Rm, tv[i] + 3 * (size_t)ntv);
            }
            if (t >= p0 && t < p1) ntv++;
        }
        free(prevpos);
        for (int t = 0; t + 1 < nf; t++)
            for (int i = 0; i < c.nrot; i++) {
                double w[3], wp[3];
                gpm_eval_body_velocity(rot + ((size_t)t * c.nrot + i) * 9, rot + ((size_t)(t + 1) * c.nrot + i) * 9, w);
                int seam = t == seam_a || t == seam_b, inner = t >= t0 && t + 1 < t1;
                if (e->joints[i].vel_ref > 0) {
                    double r = norm3(w) / e->joints[i].vel_ref;
                    if (seam) R->seam_vel = fmax_nan(R->seam_vel, r);
                    else if (inner) R->inner_vel = fmax_nan(R->inner_vel, r);
                }
                if (t > 0 && e->joints[i].acc_ref > 0) {
                    gpm_eval_body_velocity(rot + ((size_t)(t - 1) * c.nrot + i) * 9, rot + ((size_t)t * c.nrot + i) * 9, wp);
                    double d[3] = {w[0] - wp[0], w[1] - wp[1], w[2] - wp[2]}, r = norm3(d) / e->joints[i].acc_ref;
                    int at_seam = seam || t - 1 == seam_a || t - 1 == seam_b, in = !at_seam && inner && t - 1 >= t0;
                    if (at_seam || in)
                        gpm_log(GPM_LOG_DEBUG, "eval: %s frame %d (transition %d-%d) %s %s acceleration %.3f x p99", R->name,
                                t + 1, t0 + 1, t1, at_seam ? "seam" : "inner", S->joints[c.rd[i].joint].name, r);
                    if (at_seam) R->seam_acc = fmax_nan(R->seam_acc, r);
                    else if (in) R->inner_acc = fmax_nan(R->inner_acc, r);
                }
            }
        free(rot);
        /* feet */
        if (np > 0) {
            if ((rc = gpm_contact_track(C, F, &pts)) < 0) goto fail;
            if ((rc = gpm_contact_detect(pts, nf, np, cft, unit, S->up, floor, &o->contact, con)) < 0) goto fail;
            gpm_contact_speed(pts, nf, np, cft, unit, speed);
            int npool = pool_core(con, speed, nf, np, (int)ceil(o->contact_edge / cft - 1e-9), pool, 0);
            for (int t = 0; t < nf; t++)
                for (int p = 0; p < np; p++) {
                    if (isfinite(floor[p]))
                        R->floor_mm = fmax(R->floor_mm, (floor[p] - pts[((size_t)t * np + p) * 3 + S->up]) * unit * 1000);
                }
            int ns = gpm_contact_slides(pts, speed, con, nf, np, cft, unit, S->up, floor, &o->contact, ep, maxep);
            free(pts);
            pts = NULL;
            R->ncontact = npool;
            if (npool > 0) {
                R->foot_p95 = percentile(pool, npool, 95);
                R->foot_med = percentile(pool, npool, 50);
                /* the reference: the sources of the clip's two actions (all, when not known) */
                int nr = 0;
                for (int q = 0; q < m->nseq; q++)
                    if (gpm_export_same_actions(m, q, K->source_seq, K->target_seq))
                        for (int u = soff[q]; u < soff[q + 1]; u++) pool[nr++] = spool[u];
                R->foot_ref = percentile(pool, nr, 95);
                R->foot_ratio = R->foot_p95 / R->foot_ref;
            }
            {
                int w;
                if ((rc = gpm_export_slide_ref_of(m, slpool, sloff, K->source_seq, K->target_seq, &o->contact,
                                                  R->slide_ref)) < 0)
                    goto fail;
                R->slide_ratio = gpm_contact_slide_worst(ep, ns, R->slide_ref, &w);
                R->slide_m = w >= 0 ? ep[w].dist : 0;
                for (int i = 0; i < ns; i++)
                    gpm_log(GPM_LOG_DEBUG, "eval: %s %s frames %d-%d floor slide %.3f m (lowest %.3f m), %.2f x the sources'",
                            R->name, e->cfeet_names[ep[i].point], ep[i].first + 1, ep[i].first + ep[i].n, ep[i].dist,
                            ep[i].hmin, ep[i].dist / R->slide_ref[ep[i].point % 2]);
            }
        }
        /* verdict */
        if (!isnan(R->seam_jump)) {
            R->known |= GPM_EVAL_FAIL_SEAM;
            if (R->seam_jump > 1) R->fails |= GPM_EVAL_FAIL_SEAM;
        }
        if (!isnan(R->seam_vel) || !isnan(R->seam_acc)) {
            R->known |= GPM_EVAL_FAIL_SMOOTH;
            if (R->seam_vel > o->smooth_factor || R->seam_acc > o->smooth_factor) R->fails |= GPM_EVAL_FAIL_SMOOTH;
        }
        if (!isnan(R->foot_ratio)) {
            R->known |= GPM_EVAL_FAIL_FOOT;
            if (R->foot_ratio > o->foot_factor) R->fails |= GPM_EVAL_FAIL_FOOT;
        }
        if (np > 0) {
            R->known |= GPM_EVAL_FAIL_FLOOR | GPM_EVAL_FAIL_SLIDE;
            if (R->floor_mm > o->floor_mm) R->fails |= GPM_EVAL_FAIL_FLOOR;
            if (R->slide_ratio > o->slide_factor) R->fails |= GPM_EVAL_FAIL_SLIDE;
        }
        if (known && !K->no_lead) {
            R->known |= GPM_EVAL_FAIL_LEAD;
            /* half a frame of slack: the seconds asked are met to the nearest frame */
            if (R->lead_in_s < R->min_in_s - 0.5 * cft || R->lead_out_s < R->min_out_s - 0.5 * cft)
                R->fails |= GPM_EVAL_FAIL_LEAD;
        }
        e->clips_ok += R->fails == 0;
        e->seam_vel_ratio = fmax_nan(e->seam_vel_ratio, R->seam_vel);
        e->seam_acc_ratio = fmax_nan(e->seam_acc_ratio, R->seam_acc);
        e->inner_vel_ratio = fmax_nan(e->inner_vel_ratio, R->inner_vel);
        e->inner_acc_ratio = fmax_nan(e->inner_acc_ratio, R->inner_acc);
        e->smooth_fail += (R->fails & GPM_EVAL_FAIL_SMOOTH) != 0;
        e->foot_ratio_max = fmax_nan(e->foot_ratio_max, R->foot_ratio);
        e->floor_mm_max = fmax_nan(e->floor_mm_max, np > 0 ? R->floor_mm : NAN);
        e->slide_ratio_max = fmax_nan(e->slide_ratio_max, R->slide_ratio);
        e->seam_jump_max = fmax_nan(e->seam_jump_max, R->seam_jump);
        if (known && !K->no_lead) {
            double l = fmin(R->lead_in_s, R->lead_out_s);
            e->lead_min_s = isnan(e->lead_min_s) ? l : fmin(e->lead_min_s, l);
        }
        if (known) {
            e->trans_min_s = isnan(e->trans_min_s) ? R->trans_s : fmin(e->trans_min_s, R->trans_s);
            e->trans_max_s = fmax_nan(e->trans_max_s, R->trans_s);
        }
    }
    /* plausibility over every clip's transition frames */
    if ((rc = plausibility_all(&c, tv, ntv, e->joints, &e->plaus_all, &e->plaus_3dof, &e->plaus_1dof)) < 0) goto fail;
    rc = 0;
    *out = e;
    e = NULL;
fail:
    if (tv)
        for (int i = 0; i < c.nrot; i++) free(tv[i]);
    free(tv);
    if (src)
        for (int q = 0; q < m->nseq; q++) gpm_clip_destroy(src[q]);
    free(src);
    free(c.rd);
    free(c.srot);
    free(pos);
    free(pts);
    free(speed);
    free(pool);
    free(spool);
    free(soff);
    free(ep);
    free(slpool);
    free(sloff);
    gpm_clip_destroy(scaled);
    free(con);
    free(steps);
    free(lo);
    free(hi);
    gpm_eval_destroy(e);
    return rc;
}

/* A real, or na(why) when it does not apply. */
static int put_na(gpm_str_t *s, const char *key, double v, const char *why)
{
    if (isnan(v) || isinf(v)) return gpm_str_printf(s, "\t%s=na(%s)", key, why);
    return gpm_str_printf(s, "\t%s=%.4f", key, v);
}

static const char *cell(char *buf, size_t n, double v, int decimals)
{
    if (isnan(v) || isinf(v)) snprintf(buf, n, "na");
    else snprintf(buf, n, "%.*f", decimals, v);
    return buf;
}

void gpm_eval_verdict(unsigned fails, char *buf, size_t n)
{
    static const char *names[] = {"seam", "smooth", "foot", "floor", "lead", "slide"};
    size_t l = 0;
    buf[0] = '\0';
    if (!fails) {
        snprintf(buf, n, "ok");
        return;
    }
    for (int b = 0; b < 6; b++)
        if (fails & (1u << b)) {
            snprintf(buf + l, n - l, "%s%s", l ? "," : "FAIL:", names[b]);
            l = strlen(buf);
        }
}

int gpm_eval_clips_report(const gpm_eval_t *e, gpm_str_t *out)
{
    char a[32], b[32], c[32], d[32], f[32], g[32], h[32], i1[32], j1[32], k1[32], l1[32], m1[32], n1[32], o1[32], v[64];
    int rc;
#define P(...) do { if ((rc = gpm_str_printf(out, __VA_ARGS__)) < 0) return rc; } while (0)
    P("# feet:");
    for (int p = 0; p < e->cfeet.npoints; p++) P(" %s", e->cfeet_names[p]);
    if (e->cfeet.npoints == 0) P(" none found (--feet names them)");
    P("\n# sources: foot speed in contact median %s p95 %s m/s; p99 per-frame joint motion %s mm\n",
      cell(a, sizeof a, e->src_foot_med, 3), cell(b, sizeof b, e->src_foot_p95, 3),
      cell(c, sizeof c, e->src_step_p99 * 1000, 1));
    P("# plausibility per joint: score exp(-posterior variance), transition frames vs held-out source frames\n");
    P("joint\tdof\ttrain\theld\ttrans\tratio\tvel_ref\tacc_ref\n");
    for (int i = 0; i < e->njoints; i++) {
        const gpm_eval_joint_t *J = &e->joints[i];
        P("%s\t%d\t%d\t%d\t%d\t%s\t%s\t%s\n", J->name, J->dof, J->ntrain, J->nheld, J->ntrans,
          cell(a, sizeof a, J->ratio, 4), cell(b, sizeof b, J->vel_ref, 4), cell(c, sizeof c, J->acc_ref, 4));
    }
    P("# clips: seconds; foot speed in contact m/s (ratio: p95 over the sources' p95); floor: mm below;\n"
      "# slide: the worst floor slide out of contact, m (weighted by closeness to the floor), and over the sources' p95\n"
      "# seam: largest joint step at a seam over the sources' p99; smoothness: ratios to the sources' p99\n");
    /* the floor slide's two columns come after the verdict, so that the columns scripts read by
     * number (scripts/compose_real.sh) stay where they were */
    P("clip\tframes\tduration\tlead_in\ttransition\tlead_out\tfoot_med\tfoot_p95\tfoot_ratio\tfloor_mm\tseam\t"
      "seam_vel\tseam_acc\tinner_vel\tinner_acc\tverdict\tslide_m\tslide_ratio\n");
    for (int k = 0; k < e->nclips; k++) {
        const gpm_eval_clipres_t *R = &e->clips[k];
        gpm_eval_verdict(R->fails, v, sizeof v);
        P("%s\t%d\t%.2f\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n", R->name, R->nframes, R->duration,
          cell(a, sizeof a, R->lead_in_s, 2), cell(b, sizeof b, R->trans_s, 2), cell(c, sizeof c, R->lead_out_s, 2),
          cell(d, sizeof d, R->foot_med, 3), cell(f, sizeof f, R->foot_p95, 3), cell(g, sizeof g, R->foot_ratio, 2),
          cell(h, sizeof h, e->cfeet.npoints ? R->floor_mm : NAN, 1), cell(i1, sizeof i1, R->seam_jump, 2),
          cell(j1, sizeof j1, R->seam_vel, 2), cell(k1, sizeof k1, R->seam_acc, 2),
          cell(l1, sizeof l1, R->inner_vel, 2), cell(m1, sizeof m1, R->inner_acc, 2), v,
          cell(n1, sizeof n1, R->slide_m, 3), cell(o1, sizeof o1, R->slide_ratio, 2));
    }
    P("summary\t%d of %d clips ok\tplausibility all %s 3-dof %s 1-dof %s\n", e->clips_ok, e->nclips,
      cell(a, sizeof a, e->plaus_all, 4), cell(b, sizeof b, e->plaus_3dof, 4), cell(c, sizeof c, e->plaus_1dof, 4));
    P("eval\tclips=%d\tclips_ok=%d", e->nclips, e->clips_ok);
    const char *notrans = e->nclips ? "no transition frames" : "no clips";
    if ((rc = put_na(out, "plaus_all", e->plaus_all, notrans)) < 0 ||
        (rc = put_na(out, "plaus_3dof", e->plaus_3dof, "no 3-dof joint")) < 0 ||
        (rc = put_na(out, "plaus_1dof", e->plaus_1dof, "no 1-dof joint")) < 0 ||
        (rc = put_na(out, "seam_vel_ratio", e->seam_vel_ratio, "no seam known")) < 0 ||
        (rc = put_na(out, "seam_acc_ratio", e->seam_acc_ratio, "no seam known")) < 0 ||
        (rc = put_na(out, "inner_vel_ratio", e->inner_vel_ratio, "no inner step")) < 0 ||
        (rc = put_na(out, "inner_acc_ratio", e->inner_acc_ratio, "no inner step")) < 0 ||
        (rc = put_na(out, "seam_jump_ratio", e->seam_jump_max, "no seam known")) < 0 ||
        (rc = put_na(out, "foot_p95_ratio", e->foot_ratio_max, e->cfeet.npoints ? "no contact" : "no feet")) < 0 ||
        (rc = put_na(out, "floor_mm", e->floor_mm_max, "no feet")) < 0 ||
        (rc = put_na(out, "slide_ratio", e->slide_ratio_max, e->cfeet.npoints ? "no clips" : "no feet")) < 0 ||
        (rc = put_na(out, "lead_min_s", e->lead_min_s, "no index")) < 0 ||
        (rc = put_na(out, "trans_min_s", e->trans_min_s, "no index")) < 0 ||
        (rc = put_na(out, "trans_max_s", e->trans_max_s, "no index")) < 0)
        return rc;
#undef P
    return gpm_str_puts(out, "\n");
}
