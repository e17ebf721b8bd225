#include "skeleton.h"

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "rotation.h"

gpm_skeleton_t *gpm_skeleton_init(void)
{
    gpm_skeleton_t *s = gpm_calloc(1, sizeof *s);
    if (!s) return NULL;
    s->up = 1; /* Y up unless a reader detects or is told otherwise */
    s->source = GPM_SRC_BVH;
    return s;
}

void gpm_skeleton_destroy(gpm_skeleton_t *s)
{
    if (!s) return;
    for (int i = 0; i < s->njoints; i++) free(s->joints[i].name);
    free(s->joints);
    free(s->name);
    free(s);
}

gpm_skeleton_t *gpm_skeleton_dup(const gpm_skeleton_t *s)
{
    gpm_skeleton_t *d = gpm_calloc(1, sizeof *d);
    if (!d) return NULL;
    *d = *s;
    d->joints = NULL;
    d->name = NULL;
    d->njoints = 0;
    d->mjoints = 0;
    if (s->name && !(d->name = gpm_strdup(s->name))) goto fail;
    if (s->njoints > 0) {
        d->joints = gpm_calloc((size_t)s->njoints, sizeof *d->joints);
        if (!d->joints) goto fail;
        for (int i = 0; i < s->njoints; i++) {
            d->joints[i] = s->joints[i];
            d->joints[i].name = NULL;
            d->njoints = i + 1;
            if (s->joints[i].name && !(d->joints[i].name = gpm_strdup(s->joints[i].name)))
                goto fail;
        }
    }
    d->njoints = s->njoints;
    return d;
fail:
    gpm_skeleton_destroy(d);
    return NULL;
}

int gpm_skeleton_add_joint(gpm_skeleton_t *s, const char *name, int parent)
{
    if (parent < -1 || parent >= s->njoints)
        return gpm_error(GPM_EUSAGE, "joint %s: parent index %d is not an earlier joint",
                         name ? name : "(null)", parent);
    char *nm = gpm_strdup(name ? name : "");
    if (!nm) return GPM_ENOMEM;
    /* geometric growth: one joint at a time would copy O(n^2) bytes for deep hierarchies */
    int cap = s->mjoints > s->njoints ? s->mjoints : s->njoints;
    if (s->njoints + 1 > cap) {
        int ncap = cap < 8 ? 8 : cap * 2;
        gpm_joint_t *j = gpm_realloc(s->joints, (size_t)ncap, sizeof *j);
        if (!j) {
            free(nm);
            return GPM_ENOMEM;
        }
        s->joints = j;
        s->mjoints = ncap;
    }
    gpm_joint_t *jt = &s->joints[s->njoints];
    memset(jt, 0, sizeof *jt);
    jt->name = nm;
    jt->parent = parent;
    gpm_mat3_identity(jt->axis);
    jt->euler = GPM_EULER_BVH;
    for (int c = 0; c < GPM_MAX_CHAN; c++) {
        jt->limits[c][0] = -INFINITY;
        jt->limits[c][1] = INFINITY;
    }
    return s->njoints++;
}

int gpm_skeleton_finish(gpm_skeleton_t *s)
{
    if (s->njoints <= 0) return gpm_error(GPM_EDATA, "skeleton has no joints");
    int n = 0;
    for (int i = 0; i < s->njoints; i++) {
        gpm_joint_t *j = &s->joints[i];
        if (j->parent < -1 || j->parent >= i)
            return gpm_error(GPM_EDATA, "joint %s: parent %d does not precede it", j->name, j->parent);
        if (j->nchan < 0 || j->nchan > GPM_MAX_CHAN)
            return gpm_error(GPM_EDATA, "joint %s: %d channels, expected 0 to %d", j->name, j->nchan,
                             GPM_MAX_CHAN);
        if (j->end_site && j->nchan)
            return gpm_error(GPM_EDATA, "end site %s has %d channels, expected none", j->name,
                             j->nchan);
        if (j->euler != GPM_EULER_BVH && j->euler != GPM_EULER_ASF)
            return gpm_error(GPM_EDATA, "joint %s: unknown Euler convention %d", j->name, j->euler);
        for (int c = 0; c < j->nchan; c++)
            if ((int)j->chan[c] < GPM_CH_XPOS || (int)j->chan[c] > GPM_CH_LEN)
                return gpm_error(GPM_EDATA, "joint %s: channel %d has unknown type %d", j->name, c,
                                 (int)j->chan[c]);
        j->chan0 = n;
        n += j->nchan;
    }
    if (s->up < 0 || s->up > 2) return gpm_error(GPM_EDATA, "up axis %d, expected 0, 1 or 2", s->up);
    s->nchan = n;
    return 0;
}

int gpm_skeleton_find(const gpm_skeleton_t *s, const char *name)
{
    for (int i = 0; i < s->njoints; i++)
        if (s->joints[i].name && strcmp(s->joints[i].name, name) == 0) return i;
    return -1;
}

void gpm_skeleton_rest_frame(const gpm_skeleton_t *s, double *frame)
{
    for (int i = 0; i < s->njoints; i++) {
        const gpm_joint_t *j = &s->joints[i];
        for (int c = 0; c < j->nchan; c++) {
            int ch = j->chan[c];
            frame[j->chan0 + c] = ch <= GPM_CH_ZPOS ? j->offset[ch - GPM_CH_XPOS] : 0.0;
        }
    }
}

double gpm_skeleton_height(const gpm_skeleton_t *s)
{
    if (s->njoints <= 0) return 0.0;
    double *frame = gpm_calloc((size_t)s->nchan + 1, sizeof *frame);
    double *pos = gpm_malloc((size_t)s->njoints, 3 * sizeof *pos);
    double h = 0.0;
    if (frame && pos) {
        gpm_skeleton_rest_frame(s, frame);
        gpm_skeleton_fk(s, frame, pos, NULL);
        double lo = INFINITY, hi = -INFINITY;
        for (int i = 0; i < s->njoints; i++) {
            lo = fmin(lo, pos[3 * i + s->up]);
            hi = fmax(hi, pos[3 * i + s->up]);
        }
        h = hi - lo;
    }
    free(frame);
    free(pos);
    return h;
}

void gpm_joint_local_rotation(const gpm_joint_t *j, const double *frame, double L[9])
{
    double M[9], T[9], A[9];
    gpm_mat3_identity(M);
    /* BVH: listed order left to right; ASF: the first listed is applied first (rightmost). */
    for (int k = 0; k < j->nchan; k++) {
        int c = j->euler == GPM_EULER_ASF ? j->nchan - 1 - k : k;
        int ch = j->chan[c];
        if (ch < GPM_CH_XROT || ch > GPM_CH_ZROT) continue;
        gpm_rot_axis(ch - GPM_CH_XROT, frame[j->chan0 + c], A);
        gpm_mat3_mul(M, A, T);
        memcpy(M, T, sizeof M);
    }
    double Ct[9];
    gpm_mat3_mul(j->axis, M, T);
    gpm_mat3_transpose(j->axis, Ct);
    gpm_mat3_mul(T, Ct, L);
}

static int is_rot(int ch) { return ch >= GPM_CH_XROT && ch <= GPM_CH_ZROT; }

/* M = R_a(al) R_b(be), a != b: al from M e_b = R_a(al) e_b and be from M^T e_a = R_b(-be) e_a,
 * both well conditioned for every angle (a three-axis decomposition padded with a zero angle is
 * not, at its gimbal lock). */
static void two_axis(const double M[9], int a, int b, double out[2])
{
    double eb[3] = {0, 0, 0}, w[3], z[3];
    eb[b] = 1;
    gpm_mat3_apply(M, eb, w);
    for (int k = 0; k < 3; k++) z[k] = M[a * 3 + k]; /* M^T e_a = row a of M */
    int a1 = (a + 1) % 3, a2 = (a + 2) % 3, b1 = (b + 1) % 3, b2 = (b + 2) % 3;
    out[0] = b == a1 ? atan2(w[a2], w[a1]) : atan2(-w[a1], w[a2]);
    out[1] = a == b1 ? atan2(-z[b2], z[b1]) : atan2(z[b1], z[b2]);
}

void gpm_joint_set_local_rotation(const gpm_joint_t *j, const double Lr[9], const double *prev,
                                  double *fr)
{
    int ci[GPM_MAX_CHAN], ax[GPM_MAX_CHAN], nr = 0;
    for (int c = 0; c < j->nchan; c++)
        if (is_rot(j->chan[c])) {
            ci[nr] = c;
            ax[nr++] = j->chan[c] - GPM_CH_XROT;
        }
    if (nr == 0) return;
    double Ct[9], T[9], M[9];
    gpm_mat3_transpose(j->axis, Ct);
    gpm_mat3_mul(Ct, Lr, T);
    gpm_mat3_mul(T, j->axis, M);
    for (int k = 0; k < nr; k++) fr[j->chan0 + ci[k]] = 0.0;
    if (nr == 1 || (nr == 2 && ax[0] == ax[1])) {
        int a = ax[0], b = (a + 1) % 3, d = (a + 2) % 3;
        double ang = atan2(M[d * 3 + b], M[b * 3 + b]);
        if (prev) {
            double p = prev[j->chan0 + ci[0]];
            ang += 2 * M_PI * nearbyint((p - ang) / (2 * M_PI));
        }
        fr[j->chan0 + ci[0]] = ang;
        return;
    }
    /* Two distinct axes: pad with the third axis, whose angle is ~0 for a representable M.
     * More than three: the extra channels are left 0, which both conventions then ignore. */
    int order[3] = {ax[0], ax[1], nr >= 3 ? ax[2] : 3 - ax[0] - ax[1]};
    double out[3];
    if (nr == 2) {
        if (j->euler == GPM_EULER_ASF) { /* M = R_b R_a, so M^T = R_a(-al) R_b(-be) */
            double Mt[9];
            gpm_mat3_transpose(M, Mt);
            two_axis(Mt, ax[0], ax[1], out);
            out[0] = -out[0];
            out[1] = -out[1];
        } else {
            two_axis(M, ax[0], ax[1], out);
        }
        for (int k = 0; k < 2; k++) {
            if (prev) {
                double p = prev[j->chan0 + ci[k]];
                out[k] += 2 * M_PI * nearbyint((p - out[k]) / (2 * M_PI));
            }
        }
    } else {
        double pv[3];
        if (prev)
            for (int k = 0; k < 3; k++) pv[k] = prev[j->chan0 + ci[k]];
        gpm_mat_to_euler_near(M, order, j->euler, prev ? pv : NULL, out);
    }
    for (int k = 0; k < nr && k < 3; k++) fr[j->chan0 + ci[k]] = out[k];
}

void gpm_joint_local_translation(const gpm_skeleton_t *s, int ji, const double *frame, double t[3])
{
    const gpm_joint_t *j = &s->joints[ji];
    memcpy(t, j->offset, 3 * sizeof(double));
    /* the parent's `l` channel lengthens the parent's bone, i.e. this joint's offset */
    if (j->parent >= 0) {
        const gpm_joint_t *p = &s->joints[j->parent];
        double n = sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
        for (int c = 0; c < p->nchan; c++)
            if (p->chan[c] == GPM_CH_LEN && n > 0) {
                double f = frame[p->chan0 + c] / n;
                for (int k = 0; k < 3; k++) t[k] += f * j->offset[k];
            }
    }
    for (int c = 0; c < j->nchan; c++) {
        int ch = j->chan[c];
        if (ch <= GPM_CH_ZPOS) t[ch - GPM_CH_XPOS] = frame[j->chan0 + c];
    }
}

enum { FK_STACK_JOINTS = 256 };

void gpm_skeleton_fk(const gpm_skeleton_t *s, const double *frame, double *pos, double *rot)
{
    double stack_rot[9 * FK_STACK_JOINTS];
    double *R = rot, *heap = NULL;
    if (!R) {
        if (s->njoints <= FK_STACK_JOINTS) {
            R = stack_rot;
        } else {
            R = heap = gpm_malloc((size_t)s->njoints, 9 * sizeof *R);
            if (!R) { /* no way to report from here: poison the output */
                for (int i = 0; i < 3 * s->njoints; i++) pos[i] = NAN;
                return;
            }
        }
    }
    static const double I[9] = {1, 0, 0, 0, 1, 0, 0, 0, 1};
    static const double zero[3] = {0, 0, 0};
    for (int i = 0; i < s->njoints; i++) {
        const gpm_joint_t *j = &s->joints[i];
        const double *Rp = j->parent >= 0 ? R + 9 * j->parent : I;
        const double *pp = j->parent >= 0 ? pos + 3 * j->parent : zero;
        double L[9], t[3], d[3];
        gpm_joint_local_rotation(j, frame, L);
        gpm_joint_local_translation(s, i, frame, t);
        gpm_mat3_mul(Rp, L, R + 9 * i);
        gpm_mat3_apply(Rp, t, d);
        for (int k = 0; k < 3; k++) pos[3 * i + k] = pp[k] + d[k];
    }
    free(heap);
}

gpm_clip_t *gpm_clip_init(gpm_skeleton_t *take_skel, int nframes, double frame_time)
{
    if (!take_skel) {
        gpm_error(GPM_EUSAGE, "clip without a skeleton");
        return NULL;
    }
    if (nframes < 0) {
        gpm_error(GPM_EUSAGE, "negative frame count %d", nframes);
        gpm_skeleton_destroy(take_skel);
        return NULL;
    }
    gpm_clip_t *c = gpm_calloc(1, sizeof *c);
    if (!c) {
        gpm_skeleton_destroy(take_skel);
        return NULL;
    }
    c->skel = take_skel;
    c->nframes = nframes;
    c->frame_time = frame_time;
    size_t n = (size_t)nframes * (size_t)(take_skel->nchan > 0 ? take_skel->nchan : 0);
    if (n > 0) {
        c->data = gpm_calloc((size_t)nframes, (size_t)take_skel->nchan * sizeof(double));
        if (!c->data) {
            gpm_clip_destroy(c);
            return NULL;
        }
    }
    return c;
}

gpm_clip_t *gpm_clip_dup(const gpm_clip_t *c)
{
    gpm_skeleton_t *s = gpm_skeleton_dup(c->skel);
    if (!s) return NULL;
    gpm_clip_t *d = gpm_clip_init(s, c->nframes, c->frame_time);
    if (!d) return NULL;
    if (d->data) memcpy(d->data, c->data, (size_t)c->nframes * (size_t)s->nchan * sizeof(double));
    if (c->source && !(d->source = gpm_strdup(c->source))) {
        gpm_clip_destroy(d);
        return NULL;
    }
    return d;
}

void gpm_clip_destroy(gpm_clip_t *c)
{
    if (!c) return;
    gpm_skeleton_destroy(c->skel);
    free(c->data);
    free(c->source);
    free(c);
}

const char *gpm_chan_name(gpm_chan_t c)
{
    static const char *const names[GPM_MAX_CHAN] = {"Xposition", "Yposition", "Zposition", "Xrotation",
                                                    "Yrotation", "Zrotation", "length"};
    return (unsigned)c < GPM_MAX_CHAN ? names[c] : "?";
}

int gpm_skeleton_compare(const gpm_skeleton_t *a, const gpm_skeleton_t *b, double tol, char *msg,
                         size_t size)
{
#define DIFF(...) do { if (size) snprintf(msg, size, __VA_ARGS__); return 1; } while (0)
    if (size) msg[0] = '\0';
    if (a->njoints != b->njoints) DIFF("%d joints vs %d", a->njoints, b->njoints);
    for (int i = 0; i < a->njoints; i++) {
        const gpm_joint_t *x = &a->joints[i], *y = &b->joints[i];
        if (strcmp(x->name, y->name) != 0) DIFF("joint %d is '%s' vs '%s'", i, x->name, y->name);
        if (x->parent != y->parent)
            DIFF("joint '%s' hangs from '%s' vs '%s'", x->name, x->parent >= 0 ? a->joints[x->parent].name : "(none)",
                 y->parent >= 0 ? b->joints[y->parent].name : "(none)");
        if (x->nchan != y->nchan) DIFF("joint '%s' has %d channels vs %d", x->name, x->nchan, y->nchan);
        for (int c = 0; c < x->nchan; c++)
            if (x->chan[c] != y->chan[c])
                DIFF("joint '%s' channel %d is %s vs %s", x->name, c + 1, gpm_chan_name(x->chan[c]), gpm_chan_name(y->chan[c]));
        if (x->euler != y->euler) DIFF("joint '%s' composes its rotations differently (BVH vs ASF)", x->name);
        for (int k = 0; k < 3; k++)
            if (fabs(x->offset[k] - y->offset[k]) > tol)
                DIFF("joint '%s' offset %c is %g vs %g (tolerance %g)", x->name, "XYZ"[k], x->offset[k], y->offset[k], tol);
        for (int k = 0; k < 9; k++)
            if (fabs(x->axis[k] - y->axis[k]) > 1e-9) DIFF("joint '%s' axis differs", x->name);
    }
    if (a->up != b->up) DIFF("up axis %c vs %c", "XYZ"[a->up % 3], "XYZ"[b->up % 3]);
    return 0;
#undef DIFF
}
