/* legik.c: two-link leg IK (see legik.h). */
#include "legik.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "rotation.h"

static double dot3(const double a[3], const double b[3]) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
static double norm3(const double a[3]) { return sqrt(dot3(a, a)); }
static void cross3(const double a[3], const double b[3], double c[3])
{
    c[0] = a[1] * b[2] - a[2] * b[1];
    c[1] = a[2] * b[0] - a[0] * b[2];
    c[2] = a[0] * b[1] - a[1] * b[0];
}

void gpm_rot_between(const double a[3], const double b[3], double R[9])
{
    double na = norm3(a), nb = norm3(b), c[3];
    gpm_mat3_identity(R);
    if (!(na > 0) || !(nb > 0)) return;
    cross3(a, b, c);
    double s = norm3(c), co = dot3(a, b) / (na * nb), ang = atan2(s / (na * nb), co);
    if (s < 1e-12 * na * nb) {
        if (co > 0) return;
        /* opposite: half a turn about any axis perpendicular to a */
        double e[3] = {0, 0, 0};
        int k = fabs(a[0]) < fabs(a[1]) ? (fabs(a[0]) < fabs(a[2]) ? 0 : 2) : (fabs(a[1]) < fabs(a[2]) ? 1 : 2);
        e[k] = 1;
        cross3(a, e, c);
        s = norm3(c);
    }
    double v[3] = {c[0] / s * ang, c[1] / s * ang, c[2] / s * ang};
    gpm_expmap_to_mat(v, R);
}

double gpm_leg_bend(const double H[3], const double K[3], const double A[3], double v[3])
{
    double u[3], sh[3];
    for (int i = 0; i < 3; i++) {
        u[i] = H[i] - K[i];
        sh[i] = A[i] - K[i];
    }
    double l1 = norm3(u), l2 = norm3(sh);
    if (!(l1 > 0) || !(l2 > 0)) return 0;
    double su = dot3(sh, u) / (l1 * l2), t[3];
    for (int i = 0; i < 3; i++) t[i] = sh[i] / l2 - su * u[i] / l1;
    double n = norm3(t);
    for (int i = 0; i < 3 && n > 0; i++) v[i] = t[i] / n;
    return n;
}

/* World rotation of joint j's parent (identity for a root). */
static const double *parent_rot(const gpm_skeleton_t *s, int j, const double *rot, const double *I)
{
    return s->joints[j].parent >= 0 ? rot + 9 * s->joints[j].parent : I;
}

/* Write world rotation G of joint j, whose parent has world rotation Gp, into frame (prev: the
 * frame before the change, for the nearest Euler angles). */
static void set_world(const gpm_skeleton_t *s, int j, const double Gp[9], const double G[9], const double *prev,
                      double *frame)
{
    double Pt[9], L[9];
    gpm_mat3_transpose(Gp, Pt);
    gpm_mat3_mul(Pt, G, L);
    gpm_joint_set_local_rotation(&s->joints[j], L, prev, frame);
}

double gpm_leg_ik(const gpm_skeleton_t *s, const gpm_leg_t *leg, const double target[3], const double *bend,
                  double reach, int keep_foot, double *frame)
{
    int h = leg->hip, k = leg->knee, a = leg->ankle, nj = s->njoints;
    if (h < 0 || k < 0 || a < 0 || h >= nj || k >= nj || a >= nj || s->joints[a].parent != k ||
        s->joints[k].parent != h)
        return gpm_error(GPM_EUSAGE, "leg IK: joints %d, %d, %d are not a hip -> knee -> ankle chain", h, k, a);
    double *pos = gpm_malloc((size_t)nj, 12 * sizeof *pos), *prev = gpm_malloc((size_t)s->nchan + 1, sizeof *prev);
    if (!pos || !prev) {
        free(pos);
        free(prev);
        return GPM_ENOMEM;
    }
    double *rot = pos + 3 * (size_t)nj, I[9], Ga[9], left = 0;
    gpm_mat3_identity(I);
    gpm_skeleton_fk(s, frame, pos, rot);
    memcpy(Ga, rot + 9 * a, sizeof Ga);
    for (int it = 0; it < 6; it++) {
        const double *H = pos + 3 * h, *K = pos + 3 * k, *A = pos + 3 * a;
        double u[3], sh[3], w[3];
        for (int i = 0; i < 3; i++) {
            u[i] = H[i] - K[i];
            sh[i] = A[i] - K[i];
            w[i] = target[i] - H[i];
        }
        double l1 = norm3(u), l2 = norm3(sh), d = norm3(w);
        if (!(l1 > 0) || !(l2 > 0)) break;
        double dmax = reach * (l1 + l2), dmin = fabs(l1 - l2) * 1.0001 + 1e-9;
        d = d > dmax ? dmax : d < dmin ? dmin : d;
        for (int i = 0; i < 3; i++) u[i] /= l1;
        double v[3];
        /* a leg within ~1 degree of straight has no plane of its own: numerical noise would pick
         * it, and a blend that clamps a knee straight then had it bent backwards by the IK */
        if (gpm_leg_bend(H, K, A, v) < (bend ? GPM_LEG_STRAIGHT : 1e-6)) {
            double b[3] = {0, 0, 0};
            if (bend) memcpy(b, bend, sizeof b);
            else b[(s->up + 1) % 3] = -1;
            double bu = dot3(b, u);
            for (int i = 0; i < 3; i++) v[i] = b[i] - bu * u[i];
        }
        double nv = norm3(v);
        if (!(nv > 0)) break;
        for (int i = 0; i < 3; i++) v[i] /= nv;
        double ct = (l1 * l1 + l2 * l2 - d * d) / (2 * l1 * l2);
        ct = ct > 1 ? 1 : ct < -1 ? -1 : ct;
        double st = sqrt(1 - ct * ct), s2[3], Rk[9], Rh[9], anew[3], T[9], Gh[9], Gk[9], Gf[9];
        for (int i = 0; i < 3; i++) s2[i] = ct * u[i] + st * v[i];
        gpm_rot_between(sh, s2, Rk);
        for (int i = 0; i < 3; i++) anew[i] = K[i] + l2 * s2[i] - H[i];
        gpm_rot_between(anew, w, Rh);
        memcpy(prev, frame, (size_t)s->nchan * sizeof *prev);
        gpm_mat3_mul(Rh, rot + 9 * h, Gh);
        gpm_mat3_mul(Rh, Rk, T);
        gpm_mat3_mul(T, rot + 9 * k, Gk);
        if (keep_foot) memcpy(Gf, Ga, sizeof Gf);
        else gpm_mat3_mul(T, rot + 9 * a, Gf);
        /* each joint from its parent's rotation as actually expressed (a hinge may not take Gh's) */
        set_world(s, h, parent_rot(s, h, rot, I), Gh, prev, frame);
        gpm_skeleton_fk(s, frame, pos, rot);
        set_world(s, k, rot + 9 * h, Gk, prev, frame);
        gpm_skeleton_fk(s, frame, pos, rot);
        set_world(s, a, rot + 9 * k, Gf, prev, frame);
        gpm_skeleton_fk(s, frame, pos, rot);
        double e[3] = {pos[3 * a] - target[0], pos[3 * a + 1] - target[1], pos[3 * a + 2] - target[2]};
        left = norm3(e);
        if (left < 1e-7 * (l1 + l2)) break;
    }
    free(pos);
    free(prev);
    return left;
}
