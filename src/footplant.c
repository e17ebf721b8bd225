/* footplant.c: foot cleanup (see footplant.h). */
#include "footplant.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "legik.h"
#include "rotation.h"

void gpm_footplant_opts_init(gpm_footplant_opts_t *o)
{
    o->slide_ref[0] = o->slide_ref[1] = INFINITY;
    o->slide_factor = 1.25;
    o->release = 0.2;
    o->release_speed = 0.25;
    o->hold_speed = 0.5;
    o->edge = 0.067;
    o->reach = 0.995;
}

static double ease(double s) { return s <= 0 ? 0 : s >= 1 ? 1 : s * s * s * (10 - 15 * s + 6 * s * s); }

/* The joint whose position channels carry the body: the first with all three (a static top
 * joint such as Bandai's joint_Root has them too, and moving it moves everything below). */
static int root_joint(const gpm_skeleton_t *s, int col[3])
{
    for (int j = 0; j < s->njoints; j++) {
        const gpm_joint_t *J = &s->joints[j];
        int n = 0;
        col[0] = col[1] = col[2] = -1;
        for (int c = 0; c < J->nchan; c++)
            if (J->chan[c] >= GPM_CH_XPOS && J->chan[c] <= GPM_CH_ZPOS) {
                col[J->chan[c] - GPM_CH_XPOS] = J->chan0 + c;
                n++;
            }
        if (n == 3 && col[0] >= 0 && col[1] >= 0 && col[2] >= 0) return j;
    }
    return -1;
}

/* Whether foot k holds a point at frame t (its ankle, or its toe when it has one). */
static int held_k(const unsigned char *contact, int np, int k, int has_toe, int t)
{
    return contact[(size_t)t * np + 2 * k] || (has_toe && contact[(size_t)t * np + 2 * k + 1]);
}

int gpm_footplant_apply(gpm_clip_t *c, const gpm_feet_t *f, const double *floor, const unsigned char *contact,
                        const double *clear, const gpm_footplant_opts_t *o, unsigned char *hold,
                        gpm_footplant_stats_t *st)
{
    gpm_footplant_stats_t dummy;
    if (!st) st = &dummy;
    memset(st, 0, sizeof *st);
    if (!(o->release >= 0 && o->release < 60) || !(o->reach > 0 && o->reach <= 1) || !(o->release_speed >= 0) ||
        !(o->hold_speed > 0) || !(o->edge >= 0))
        return gpm_error(GPM_EUSAGE, "foot cleanup: release %g s at %g m/s, reach %g", o->release, o->release_speed,
                         o->reach);
    const gpm_skeleton_t *s = c->skel;
    int n = c->nframes, np = f->npoints, nf = f->nfeet, up = s->up, col[3];
    if (hold) memset(hold, 0, (size_t)n * (size_t)nf);
    if (nf == 0 || n == 0) return 0;
    int rj = root_joint(s, col);
    if (rj < 0) return gpm_error(GPM_EUSAGE, "foot cleanup: the skeleton has no joint with three position channels");
    unsigned char *con = NULL;
    double *pts = NULL, *D = gpm_calloc((size_t)n * (size_t)nf * 3 + 1, sizeof *D);
    double *bend = gpm_calloc((size_t)n * (size_t)nf * 3 + 1, sizeof *bend);
    double *Q = gpm_calloc((size_t)n * (size_t)nf * 3 + 1, sizeof *Q);
    double *drop = gpm_calloc((size_t)n + 1, sizeof *drop), *need = gpm_calloc((size_t)n + 1, sizeof *need);
    double *pos = gpm_malloc((size_t)s->njoints, 12 * sizeof *pos);
    double *prevfr = gpm_malloc((size_t)s->nchan + 1, sizeof *prevfr);
    unsigned char *held = gpm_calloc((size_t)n + 1, 1);
    double *lneed = gpm_calloc((size_t)n + 1, sizeof *lneed), *lift_s = gpm_calloc((size_t)n + 1, sizeof *lift_s);
    double *speed = gpm_malloc((size_t)n * (size_t)np + 1, sizeof *speed);
    int rc = GPM_ENOMEM;
    if (!D || !Q || !bend || !drop || !need || !pos || !prevfr || !held || !lneed || !lift_s || !speed) goto done;
    if ((rc = gpm_contact_track(c, f, &pts)) < 0) goto done;
    int E = (int)lround(o->release / c->frame_time);
    const double unit = gpm_contact_unit(s);
    gpm_contact_speed(pts, n, np, c->frame_time, unit, speed);
    double *rot = pos + 3 * (size_t)s->njoints;

    /* Lift-off and touch-down move by nature: a point faster than hold_speed in the first or last
     * `edge` seconds of its contact is not held there (the detector keeps a rising toe in contact up
     * to 1.5 m/s; held for its last frame and then released, it kinked a CMU knee at 2.3x the
     * sources' p99 acceleration). A foot that skates mid-contact is still held. */
    if (!(con = gpm_malloc((size_t)n * (size_t)np + 1, 1))) goto done;
    memcpy(con, contact, (size_t)n * (size_t)np);
    {
        int ne = (int)lround(o->edge / c->frame_time);
#define FAST(u) (speed[(size_t)(u) * np + p] > o->hold_speed)
        for (int p = 0; p < np; p++)
            for (int t = 0; t < n;) {
                if (!con[(size_t)t * np + p]) {
                    t++;
                    continue;
                }
                int e = t;
                while (e < n && con[(size_t)e * np + p]) e++;
                /* as eval leaves out a contact's ends: a short contact keeps its middle half (one
                 * shorter than 4 frames is held whole), and an end the clip cuts is no touch-down or
                 * lift-off */
                int me = (ne < (e - t) / 4 ? ne : (e - t) / 4) - 1; /* the held frame beside the
                                                                      * release moves too (central
                                                                      * differences) */
                for (int u = e - 1, k = 0; e < n && u > t && k < me && FAST(u); u--, k++) con[(size_t)u * np + p] = 0;
                for (int u = t, k = 0; t > 0 && u < e - 1 && k < me && FAST(u); u++, k++) con[(size_t)u * np + p] = 0;
                t = e;
            }
#undef FAST
    }
    contact = con;

    /* 1. the ankle corrections D (n x nf x 3) and the foot rotations Q (expmaps, n x nf x 3) */
    for (int k = 0; k < nf; k++) {
        int pa = 2 * k, pt = 2 * k + 1, has_toe = f->toe[k] >= 0;
        int mode = 0, last = -1, Ek = E, lock = 0; /* mode: 0 none, 1 ankle held, 2 toe held; last:
                                                   * frame a contact ended; Ek: frames its correction
                                                   * eases out over; lock: the toe is held too */
        double anchor[3] = {0, 0, 0}, tanchor[3] = {0, 0, 0}, dend[3] = {0, 0, 0}, qend[3] = {0, 0, 0}, Qe[9];
        gpm_mat3_identity(Qe);
        for (int t = 0; t < n; t++) {
            int ca = contact[(size_t)t * np + pa], ct = has_toe && contact[(size_t)t * np + pt];
            int nm = ca ? 1 : ct ? 2 : 0;
            double *d = D + ((size_t)t * nf + k) * 3, *q = Q + ((size_t)t * nf + k) * 3;
            const double *prevd = t > 0 ? D + ((size_t)(t - 1) * nf + k) * 3 : NULL;
            const double *prevq = t > 0 ? Q + ((size_t)(t - 1) * nf + k) * 3 : NULL;
            const double *A = pts + ((size_t)t * np + pa) * 3, *T = pts + ((size_t)t * np + pt) * 3;
            double r[3], Rp[9], Rr[3];
            for (int i = 0; i < 3; i++) r[i] = T[i] - A[i]; /* ankle -> toe (0 without a toe) */
            if (prevq) gpm_expmap_to_mat(prevq, Rp);
            else gpm_mat3_identity(Rp);
            gpm_mat3_apply(Rp, r, Rr);
            /* heel rise: with both points down, holding the ankle while the foot pitches would push
             * the toe into the floor; from then on the toe is held and the heel lifts */
            if (ca && ct && mode == 2) nm = 2;
            else if (ca && ct && mode == 1 && isfinite(floor[pt])) {
                double ht = T[up] + anchor[up] - A[up];
                if (ht < floor[pt] - 1e-9) nm = 2;
            }
            if (nm == 1) {
                if (mode != 1) /* a new hold: the ankle where it is, plus the offset so far */
                    for (int i = 0; i < 3; i++) anchor[i] = A[i] + (prevd ? prevd[i] : 0);
                if (ct) {
                    /* both points down: the foot is planted, so its toe stays too. Held by the
                     * ankle alone, a blend that turns the foot slid the toe around it (Bandai
                     * turn -> walk: 4-6 mm a frame, the clip's foot p95 1.55x the sources') */
                    if (!lock) {
                        memcpy(Qe, Rp, sizeof Qe);
                        for (int i = 0; i < 3; i++) tanchor[i] = anchor[i] + Rr[i];
                        lock = 1;
                    }
                    double er[3], w[3], Rb[9], Rq[9];
                    gpm_mat3_apply(Qe, r, er);
                    for (int i = 0; i < 3; i++) w[i] = tanchor[i] - anchor[i];
                    gpm_rot_between(er, w, Rb);
                    gpm_mat3_mul(Rb, Qe, Rq);
                    gpm_mat_to_expmap(Rq, q);
                } else {
                    lock = 0;
                    if (prevq) memcpy(q, prevq, 3 * sizeof *q);
                }
                for (int i = 0; i < 3; i++) d[i] = anchor[i] - A[i];
            } else if (nm == 2) {
                /* the toe where it is, plus the offset so far (where it was held already, if so) */
                if (mode != 2 && !lock)
                    for (int i = 0; i < 3; i++) tanchor[i] = A[i] + (prevd ? prevd[i] : 0) + Rr[i];
                lock = 0;
                if (prevq) memcpy(q, prevq, 3 * sizeof *q);
                for (int i = 0; i < 3; i++) d[i] = tanchor[i] - Rr[i] - A[i];
            } else {
                lock = 0;
                if (last >= 0 && t - last < Ek) {
                    double w = 1 - ease((double)(t - last) / Ek);
                    for (int i = 0; i < 3; i++) {
                        d[i] = w * dend[i];
                        q[i] = w * qend[i];
                    }
                }
            }
            if (nm) {
                held[t] = 1;
                if (hold) hold[(size_t)t * nf + k] = (unsigned char)nm;
            }
            mode = nm;
            /* no contact point below its floor, and none out of contact below the height it must
             * clear (a floor slide lifted out of the contact band) */
            double lift = 0, Rq[9], rq[3];
            gpm_expmap_to_mat(q, Rq);
            gpm_mat3_apply(Rq, r, rq);
            for (int p2 = 0; p2 < 2; p2++) {
                int pp = 2 * k + p2;
                if (p2 == 1 && !has_toe) continue;
                if (!isfinite(floor[pp])) continue;
                double hgt = A[up] + d[up] + (p2 ? rq[up] : 0), lvl = floor[pp];
                if (!nm && clear) lvl += clear[(size_t)t * np + pp];
                if (lvl - hgt > lift) lift = lvl - hgt;
            }
            if (nm) {
                d[up] += lift;
                memcpy(dend, d, sizeof dend);
                memcpy(qend, q, sizeof qend);
                last = t;
                /* A large correction eases out over longer than `release`, so the foot returns
                 * at most o->release_speed (the quintic's peak speed is 1.875 x the mean): a
                 * 5 cm correction released in 0.2 s swung the knee at 2x the sources' p99
                 * acceleration on Bandai turn -> run. The toe's share of a rotation counts. */
                double len = (sqrt(dend[0] * dend[0] + dend[1] * dend[1] + dend[2] * dend[2]) +
                              sqrt(qend[0] * qend[0] + qend[1] * qend[1] + qend[2] * qend[2]) *
                                  sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2])) * unit;
                Ek = E;
                if (o->release_speed > 0 && 1.875 * len / o->release_speed > Ek * c->frame_time)
                    Ek = (int)ceil(1.875 * len / o->release_speed / c->frame_time);
            } else {
                lneed[t] = lift;
            }
        }
        /* A swinging foot is raised by a smooth upper envelope (over `release`) of what each
         * frame needs: raised by exactly what it needs, frame by frame, a blended foot that dips
         * 6 cm below the floor for five frames bent the knee at 2x the sources' p99 acceleration
         * (Bandai turn -> run). The envelope stays inside the swing: a held foot is not moved. */
        for (int t = 0; t < n; t++) {
            if (!(lneed[t] > 0)) continue;
            /* Towards a hold the envelope falls to zero at the held frame: cut off there, a foot
             * that sinks as it lifts off (a blend dragging it down) was raised 1.7 cm in the first
             * frame after its hold, and the knee took it (Bandai walk -> kick, 1.9x p99). */
            int wb = E + 1, wa = E + 1;
            for (int u = t - 1; u >= 0 && u > t - E - 1; u--)
                if (held_k(contact, np, k, has_toe, u)) {
                    wb = t - u;
                    break;
                }
            for (int u = t + 1; u < n && u < t + E + 1; u++)
                if (held_k(contact, np, k, has_toe, u)) {
                    wa = u - t;
                    break;
                }
            for (int u = t - E; u <= t + E; u++) {
                if (u < 0 || u >= n || held_k(contact, np, k, has_toe, u)) continue;
                double v = lneed[t] * (E > 0 ? 1 - ease(fabs((double)(u - t)) / (u < t ? wb : wa)) : 1);
                if (v > lift_s[u]) lift_s[u] = v;
            }
        }
        for (int t = 0; t < n; t++) {
            double *d = D + ((size_t)t * nf + k) * 3;
            d[up] += lift_s[t];
            lneed[t] = lift_s[t] = 0;
            double sh = sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
            if (sh > st->max_shift) st->max_shift = sh;
        }
    }
    for (int t = 0; t < n; t++) st->frames_locked += held[t] != 0;

    /* 2. the root drop each frame needs for the legs to reach, then its smooth upper envelope */
    for (int t = 0; t < n; t++) {
        gpm_skeleton_fk(s, c->data + (size_t)t * (size_t)s->nchan, pos, rot);
        for (int k = 0; k < nf; k++) {
            const double *H = pos + 3 * f->hip[k], *K = pos + 3 * f->knee[k], *A = pos + 3 * f->ankle[k];
            const double *d = D + ((size_t)t * nf + k) * 3;
            double *bv = bend + ((size_t)t * nf + k) * 3;
            if (gpm_leg_bend(H, K, A, bv) < GPM_LEG_STRAIGHT) bv[0] = bv[1] = bv[2] = 0;
            double l1 = 0, l2 = 0, w[3], r2 = 0;
            for (int i = 0; i < 3; i++) {
                l1 += (K[i] - H[i]) * (K[i] - H[i]);
                l2 += (A[i] - K[i]) * (A[i] - K[i]);
                w[i] = A[i] + d[i] - H[i];
                if (i != up) r2 += w[i] * w[i];
            }
            double R = o->reach * (sqrt(l1) + sqrt(l2)), dd;
            if (w[0] * w[0] + w[1] * w[1] + w[2] * w[2] <= R * R) continue;
            dd = r2 < R * R ? -w[up] - sqrt(R * R - r2) : -w[up];
            if (dd > need[t]) need[t] = dd;
        }
    }
    /* A knee the motion holds straight (a blend between two straight legs) has no bend plane:
     * take the nearest frame's where the knee is bent (the default, "backwards in world axes",
     * bent the knees of a figure facing sideways the wrong way on Bandai turn -> run). */
    for (int k = 0; k < nf; k++)
        for (int t = 0; t < n; t++) {
            double *bv = bend + ((size_t)t * nf + k) * 3;
            if (bv[0] != 0 || bv[1] != 0 || bv[2] != 0) continue;
            for (int r = 1; r < n; r++) {
                const double *b0 = t - r >= 0 ? bend + ((size_t)(t - r) * nf + k) * 3 : NULL;
                const double *b1 = t + r < n ? bend + ((size_t)(t + r) * nf + k) * 3 : NULL;
                if (b0 && (b0[0] != 0 || b0[1] != 0 || b0[2] != 0)) {
                    memcpy(bv, b0, 3 * sizeof *bv);
                    break;
                }
                if (b1 && (b1[0] != 0 || b1[1] != 0 || b1[2] != 0)) {
                    memcpy(bv, b1, 3 * sizeof *bv);
                    break;
                }
                if (!b0 && !b1) break;
            }
        }
    for (int t = 0; t < n; t++) {
        if (!(need[t] > 0)) continue;
        for (int u = t - E; u <= t + E; u++) {
            if (u < 0 || u >= n) continue;
            double v = need[t] * (E > 0 ? 1 - ease(fabs((double)(u - t)) / E) : 1);
            if (u == t) v = need[t];
            if (v > drop[u]) drop[u] = v;
        }
    }

    /* 3. lower the root, then put each ankle on its target */
    for (int t = 0; t < n; t++) {
        double *fr = c->data + (size_t)t * (size_t)s->nchan;
        if (drop[t] > 0) {
            double dw[3] = {0, 0, 0}, dl[3];
            dw[up] = -drop[t];
            if (s->joints[rj].parent >= 0) {
                double Pt[9];
                gpm_skeleton_fk(s, fr, pos, rot);
                gpm_mat3_transpose(rot + 9 * s->joints[rj].parent, Pt);
                gpm_mat3_apply(Pt, dw, dl);
            } else {
                memcpy(dl, dw, sizeof dl);
            }
            for (int i = 0; i < 3; i++) fr[col[i]] += dl[i];
            if (drop[t] > st->max_root_drop) st->max_root_drop = drop[t];
        }
        for (int k = 0; k < nf; k++) {
            const double *d = D + ((size_t)t * nf + k) * 3, *q = Q + ((size_t)t * nf + k) * 3;
            int turn = q[0] != 0 || q[1] != 0 || q[2] != 0;
            if (d[0] == 0 && d[1] == 0 && d[2] == 0 && drop[t] == 0 && !turn) continue;
            if (turn) { /* the foot's world rotation turned by q; the IK below keeps it */
                double Rq[9], G[9], Kt[9], L[9];
                gpm_skeleton_fk(s, fr, pos, rot);
                gpm_expmap_to_mat(q, Rq);
                gpm_mat3_mul(Rq, rot + 9 * f->ankle[k], G);
                gpm_mat3_transpose(rot + 9 * f->knee[k], Kt);
                gpm_mat3_mul(Kt, G, L);
                memcpy(prevfr, fr, (size_t)s->nchan * sizeof *prevfr);
                gpm_joint_set_local_rotation(&s->joints[f->ankle[k]], L, prevfr, fr);
            }
            double target[3];
            for (int i = 0; i < 3; i++) target[i] = pts[((size_t)t * np + 2 * k) * 3 + i] + d[i];
            gpm_leg_t leg = {f->hip[k], f->knee[k], f->ankle[k]};
            const double *bv = bend + ((size_t)t * nf + k) * 3;
            double left = gpm_leg_ik(s, &leg, target, bv[0] != 0 || bv[1] != 0 || bv[2] != 0 ? bv : NULL, o->reach,
                                     1, fr);
            if (left < 0) {
                rc = (int)left;
                goto done;
            }
            if (left > st->max_residual) st->max_residual = left;
        }
    }
    rc = 0;
done:
    free(con);
    free(pts);
    free(D);
    free(Q);
    free(bend);
    free(drop);
    free(need);
    free(pos);
    free(prevfr);
    free(held);
    free(lneed);
    free(lift_s);
    free(speed);
    return rc;
}

/* The height above its floor (skeleton units) each point must clear out of contact: the contact
 * band's top through every floor slide (contact.h) longer than o->slide_factor x the sources'
 * figure of its kind, 0 elsewhere, tapered to 0 over `release` towards a frame where the foot is
 * in contact. Returns how many slides that raises, or GPM_ENOMEM. */
static int slide_clearance(const double *pts, const unsigned char *contact, const gpm_clip_t *c, const gpm_feet_t *f,
                           const double *floor, const gpm_contact_opts_t *co, const gpm_footplant_opts_t *o,
                           double *clear)
{
    int n = c->nframes, np = f->npoints, max = np * ((n + 1) / 2) + 1, count = 0;
    const double unit = gpm_contact_unit(c->skel);
    double *speed = gpm_malloc((size_t)n * (size_t)np + 1, sizeof *speed);
    gpm_slide_t *ep = gpm_malloc((size_t)max, sizeof *ep);
    memset(clear, 0, (size_t)n * (size_t)np * sizeof *clear);
    if (!speed || !ep) {
        free(speed);
        free(ep);
        return GPM_ENOMEM;
    }
    gpm_contact_speed(pts, n, np, c->frame_time, unit, speed);
    int ns = gpm_contact_slides(pts, speed, contact, n, np, c->frame_time, unit, c->skel->up, floor, co, ep, max);
    int E = (int)lround(o->release / c->frame_time);
    for (int i = 0; i < ns; i++) {
        int p = ep[i].point, mate = p % 2 ? p - 1 : p + 1 < np ? p + 1 : p;
        if (!(ep[i].dist > o->slide_factor * o->slide_ref[p % 2])) continue;
        for (int t = ep[i].first; t < ep[i].first + ep[i].n; t++) {
            /* A slide that ends in a touch-down comes down to it as a swing foot does: raised
             * to the band's top up to the contact, the foot dropped 4 cm in a frame and the knee
             * took it (the demo's walk -> walk, 2x the sources' p99 acceleration). */
            int d = E;
            for (int u = t - E; u <= t + E; u++)
                if (u >= 0 && u < n && (contact[(size_t)u * np + p] || contact[(size_t)u * np + mate]) && abs(u - t) < d)
                    d = abs(u - t);
            clear[(size_t)t * np + p] = co->enter_height / unit * (E > 0 ? ease((double)d / E) : 1);
        }
        count++;
    }
    free(speed);
    free(ep);
    return count;
}

int gpm_footplant_fix(gpm_clip_t *c, const gpm_feet_t *f, const double *floor, const gpm_contact_opts_t *co,
                      const gpm_footplant_opts_t *o, gpm_footplant_stats_t *st)
{
    if (!(o->slide_factor > 0) || !(o->slide_ref[0] >= 0) || !(o->slide_ref[1] >= 0))
        return gpm_error(GPM_EUSAGE, "foot cleanup: slide factor %g, slide figures %g, %g", o->slide_factor,
                         o->slide_ref[0], o->slide_ref[1]);
    double *pts = NULL, *first = NULL;
    gpm_footplant_stats_t one, *acc = st;
    int rc = GPM_ENOMEM;
    size_t nc = (size_t)c->nframes * (size_t)f->npoints;
    size_t nh = (size_t)c->nframes * (size_t)f->nfeet;
    unsigned char *contact = gpm_malloc(nc + 1, 1), *hold = gpm_malloc(nh + 1, 1), *held = gpm_calloc(nh + 1, 1);
    double *clear = gpm_malloc(nc + 1, sizeof *clear);
    if (!contact || !clear || !hold || !held) goto done;
    rc = 0;
    if (acc) memset(acc, 0, sizeof *acc);
    /* Moving a foot can bring it down, slowly, in frames where it was not in contact before (a
     * hold eases out into a lowered swing): detect again on the result, as eval will, and hold
     * those too, until the contacts no longer change (a few passes). */
    for (int pass = 0; pass < 4; pass++) {
        if ((rc = gpm_contact_track(c, f, &pts)) < 0) break;
        if (pass == 0) first = pts; /* for the largest correction, below */
        unsigned char *prev = pass ? gpm_malloc(nc + 1, 1) : NULL;
        if (pass && !prev) {
            rc = GPM_ENOMEM;
            break;
        }
        if (prev) memcpy(prev, contact, nc);
        rc = gpm_contact_detect(pts, c->nframes, f->npoints, c->frame_time, gpm_contact_unit(c->skel), c->skel->up,
                                floor, co, contact);
        int same = prev && memcmp(prev, contact, nc) == 0, nslides = 0;
        free(prev);
        if (rc >= 0 && !same) rc = nslides = slide_clearance(pts, contact, c, f, floor, co, o, clear);
        if (pts != first) free(pts);
        pts = NULL;
        if (rc < 0 || same) break;
        if ((rc = gpm_footplant_apply(c, f, floor, contact, clear, o, hold, &one)) < 0) break;
        for (size_t k = 0; k < nh; k++) held[k] |= hold[k] != 0;
        if (acc) {
            if (one.frames_locked > acc->frames_locked) acc->frames_locked = one.frames_locked;
            acc->max_root_drop += one.max_root_drop;
            if (one.max_residual > acc->max_residual) acc->max_residual = one.max_residual;
            acc->slides_raised += nslides;
        }
    }
    /* the largest correction of an ankle over all passes, and that of a held one with its frame */
    if (rc >= 0 && acc && first && (rc = gpm_contact_track(c, f, &pts)) >= 0) {
        acc->max_hold_frame = -1;
        for (size_t t = 0; t < (size_t)c->nframes; t++)
            for (int k = 0; k < f->nfeet; k++) {
                const double *a = first + (t * (size_t)f->npoints + 2 * (size_t)k) * 3,
                             *b = pts + (t * (size_t)f->npoints + 2 * (size_t)k) * 3;
                double d = sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
                acc->max_shift = fmax(acc->max_shift, d);
                if (held[t * (size_t)f->nfeet + (size_t)k] && d > acc->max_hold_shift) {
                    acc->max_hold_shift = d;
                    acc->max_hold_frame = (int)t;
                }
            }
        rc = 0;
    }
done:
    free(hold);
    free(held);
    free(first);
    free(pts);
    free(contact);
    free(clear);
    return rc < 0 ? rc : 0;
}
