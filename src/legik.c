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

/* a across unit u, normalised into out; returns its length before (0: a along u). */
static double across(const double a[3], const double u[3], double out[3])
{
    double au = dot3(a, u);
    for (int i = 0; i < 3; i++) out[i] = a[i] - au * u[i];
    double n = norm3(out);
    for (int i = 0; i < 3 && n > 0; i++) out[i] /= n;
    return n;
}

/* The knee's hinge for a thigh along unit t: g across t, turned by twist about t (right-handed).
 * Returns |g across t| (0: no hinge). */
static double hinge_of(const double t[3], const double g[3], double twist, double h[3])
{
    double h0[3], th[3], r = across(g, t, h0);
    cross3(t, h0, th);
    for (int i = 0; i < 3; i++) h[i] = cos(twist) * h0[i] + sin(twist) * th[i];
    return r;
}

/* The thigh direction t and hinge h that put the ankle at distance d along unit w from the hip
 * (thigh and shank lengths l1, l2) with h = hinge_of(t). With the knee off the hip-ankle line along
 * n = cos(phi) e1 + sin(phi) e2 (e1 = g across w, e2 = w x e1), the thigh is cos(a) w + sin(a) n,
 * its bend direction v = sin(a) w - cos(a) n and its hinge n x w = -cos(phi) e2 + sin(phi) e1
 * (v = hinge x t). hinge_of's h0 = Rot(t, -twist) h must have no part along t x h0 =
 * sin(twist) h - cos(twist) v, i.e. cos(twist) g.v = sin(twist) g.h:
 * cos(a) cos(twist) cos(phi) + sin(twist) sin(phi) = cos(twist) sin(a) (g.w) / |e1|, two roots
 * phi; the one whose n x w is hinge_of(t) (the other bends the knee backwards) is kept.
 * Returns -1 when g lies along w. */
static int hinge_pose(const double w[3], double d, double l1, double l2, const double g[3], double twist, double t[3],
                      double h[3])
{
    double e1[3], e2[3], r = across(g, w, e1), gw = dot3(g, w);
    if (!(r > 1e-9 * norm3(g))) return -1;
    cross3(w, e1, e2);
    double ca = (l1 * l1 + d * d - l2 * l2) / (2 * l1 * d);
    ca = ca > 1 ? 1 : ca < -1 ? -1 : ca;
    double sa = sqrt(1 - ca * ca), A = ca * cos(twist), B = sin(twist), R = hypot(A, B);
    if (!(R > 1e-12)) return -1;
    double c = cos(twist) * sa * gw / (r * R), best = -2;
    double off = acos(c > 1 ? 1 : c < -1 ? -1 : c), delta = atan2(B, A);
    for (int root = 0; root < 2; root++) {
        double phi = (root ? -off : off) + delta, n[3], tt[3], hh[3], hk[3];
        for (int i = 0; i < 3; i++) {
            n[i] = cos(phi) * e1[i] + sin(phi) * e2[i];
            tt[i] = ca * w[i] + sa * n[i];
        }
        cross3(n, w, hh);
        hinge_of(tt, g, twist, hk);
        if (dot3(hh, hk) > best) {
            best = dot3(hh, hk);
            memcpy(t, tt, sizeof tt);
            memcpy(h, hh, sizeof hh);
        }
    }
    return 0;
}

/* Rotation taking the orthonormal pair (a1, a2) to (b1, b2). */
static void rot_pairs(const double a1[3], const double a2[3], const double b1[3], const double b2[3], double R[9])
{
    double a3[3], b3[3];
    cross3(a1, a2, a3);
    cross3(b1, b2, b3);
    for (int i = 0; i < 3; i++)
        for (int j = 0; j < 3; j++) R[3 * i + j] = b1[i] * a1[j] + b2[i] * a2[j] + b3[i] * a3[j];
}

double gpm_leg_ik(const gpm_skeleton_t *s, const gpm_leg_t *leg, const double target[3], const double *bend,
                  double reach, int keep_foot, double *frame)
{
    return gpm_leg_ik_hinge(s, leg, target, bend, NULL, 0, reach, keep_foot, frame);
}

double gpm_leg_ik_hinge(const gpm_skeleton_t *s, const gpm_leg_t *leg, const double target[3], const double *bend,
                        const double *hinge, double twist, double reach, int keep_foot, double *frame)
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
        double dw = d;
        d = d > dmax ? dmax : d < dmin ? dmin : d;
        for (int i = 0; i < 3; i++) u[i] /= l1;
        double s2[3], Rk[9], Rh[9], T[9], Gh[9], Gk[9], Gf[9], wu[3], tn[3], hn[3], tc[3], hc[3];
        for (int i = 0; i < 3; i++) {
            wu[i] = dw > 0 ? w[i] / dw : 0;
            tc[i] = -u[i];
        }
        if (hinge && dw > 0 && hinge_of(tc, hinge, twist, hc) > 1e-9 * norm3(hinge) &&
            hinge_pose(wu, d, l1, l2, hinge, twist, tn, hn) == 0) {
            /* the thigh's direction and hinge (the hinge across it) turn onto the solved ones, so a
             * knee that bent about that hinge still does; then the knee by the smallest rotation
             * onto the new shank */
            double sr[3];
            rot_pairs(tc, hc, tn, hn, Rh);
            gpm_mat3_apply(Rh, sh, sr);
            for (int i = 0; i < 3; i++) s2[i] = d * wu[i] - l1 * tn[i];
            gpm_rot_between(sr, s2, Rk);
            gpm_mat3_mul(Rk, Rh, T);
        } else {
            double v[3], anew[3];
            /* a leg within ~1 degree of straight has no plane of its own: numerical noise would
             * pick it, and a blend that clamps a knee straight then had it bent backwards by the IK */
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
            double st = sqrt(1 - ct * ct);
            for (int i = 0; i < 3; i++) s2[i] = ct * u[i] + st * v[i];
            gpm_rot_between(sh, s2, Rk);
            for (int i = 0; i < 3; i++) anew[i] = K[i] + l2 * s2[i] - H[i];
            gpm_rot_between(anew, w, Rh);
            gpm_mat3_mul(Rh, Rk, T);
        }
        memcpy(prev, frame, (size_t)s->nchan * sizeof *prev);
        gpm_mat3_mul(Rh, rot + 9 * h, Gh);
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
