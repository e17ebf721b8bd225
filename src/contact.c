/* contact.c: foot contacts from the motion (see contact.h for the definitions). */
#include "contact.h"

#include <ctype.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

void gpm_contact_opts_init(gpm_contact_opts_t *o)
{
    /* Heights: a planted ankle rolls 2-3 cm up before the heel leaves the ground; speeds: a
     * planted point moves under 0.3 m/s at 30 Hz in the CMU and Bandai walks, a swinging foot
     * 2-5 m/s. The exit speed is much looser than the entry so that a foot that slides while
     * still on the ground stays "in contact" and its sliding is seen; a lift-off is told from a
     * slide by rising (lift) while it speeds up. */
    o->enter_height = 0.04;
    o->exit_height = 0.06;
    o->enter_speed = 0.35;
    o->exit_speed = 1.5;
    o->min_contact = 0.1;
    o->min_gap = 0.1;
    o->floor_pct = 2;
    o->lift = 0.01;
}

int gpm_contact_opts_check(const gpm_contact_opts_t *o)
{
    if (!(o->enter_height > 0 && o->exit_height >= o->enter_height) || !isfinite(o->exit_height))
        return gpm_error(GPM_EUSAGE, "contact heights must satisfy 0 < enter <= exit, found %g, %g",
                         o->enter_height, o->exit_height);
    if (!(o->enter_speed > 0 && o->exit_speed >= o->enter_speed) || !isfinite(o->exit_speed))
        return gpm_error(GPM_EUSAGE, "contact speeds must satisfy 0 < enter <= exit, found %g, %g",
                         o->enter_speed, o->exit_speed);
    if (!(o->min_contact >= 0 && o->min_contact < 60) || !(o->min_gap >= 0 && o->min_gap < 60))
        return gpm_error(GPM_EUSAGE, "contact durations must be in [0, 60) s, found %g, %g", o->min_contact,
                         o->min_gap);
    if (!(o->lift > 0) || !isfinite(o->lift)) return gpm_error(GPM_EUSAGE, "contact lift must be > 0, found %g", o->lift);
    if (!(o->floor_pct >= 0 && o->floor_pct <= 100))
        return gpm_error(GPM_EUSAGE, "floor percentile must be in [0, 100], found %g", o->floor_pct);
    return 0;
}

int gpm_name_has(const char *name, const char *word)
{
    size_t n = strlen(word);
    for (const char *p = name; *p; p++) {
        size_t k = 0;
        while (k < n && p[k] && tolower((unsigned char)p[k]) == word[k]) k++;
        if (k == n) return 1;
    }
    return 0;
}

static int is_ankle_name(const char *s) { return gpm_name_has(s, "foot") || gpm_name_has(s, "ankle"); }

/* The toe point below ankle a: a child named toe/ball, else the first joint child, else an end site. */
static int toe_of(const gpm_skeleton_t *s, int a)
{
    int first = -1, end = -1;
    for (int j = a + 1; j < s->njoints; j++) {
        if (s->joints[j].parent != a) continue;
        if (s->joints[j].end_site) {
            if (end < 0) end = j;
            continue;
        }
        if (gpm_name_has(s->joints[j].name, "toe") || gpm_name_has(s->joints[j].name, "ball")) return j;
        if (first < 0) first = j;
    }
    return first >= 0 ? first : end;
}

static int add_foot(const gpm_skeleton_t *s, gpm_feet_t *f, int a, int toe)
{
    int k = s->joints[a].parent, h = k >= 0 ? s->joints[k].parent : -1;
    if (k < 0 || h < 0)
        return gpm_error(GPM_EUSAGE, "foot joint %s has no knee and hip above it", s->joints[a].name);
    f->ankle[f->nfeet] = a;
    f->toe[f->nfeet] = toe;
    f->knee[f->nfeet] = k;
    f->hip[f->nfeet] = h;
    f->nfeet++;
    f->npoints = 2 * f->nfeet;
    return 0;
}

int gpm_feet_find(const gpm_skeleton_t *s, const char *spec, gpm_feet_t *f)
{
    memset(f, 0, sizeof *f);
    for (int k = 0; k < GPM_FEET_MAX; k++) f->ankle[k] = f->toe[k] = f->knee[k] = f->hip[k] = -1;
    if (spec && *spec) {
        const char *p = spec;
        while (*p) {
            char name[2][256] = {"", ""};
            int part = 0;
            size_t n = 0;
            for (; *p && *p != ','; p++) {
                if (*p == '+' && part == 0) {
                    part = 1;
                    n = 0;
                    continue;
                }
                if (n + 1 >= sizeof name[0]) return gpm_error(GPM_EUSAGE, "--feet: joint name too long");
                name[part][n++] = *p;
                name[part][n] = '\0';
            }
            if (*p == ',') p++;
            if (f->nfeet == GPM_FEET_MAX)
                return gpm_error(GPM_EUSAGE, "--feet: at most %d feet, found more in '%s'", GPM_FEET_MAX, spec);
            int a = gpm_skeleton_find(s, name[0]), t = part ? gpm_skeleton_find(s, name[1]) : toe_of(s, a < 0 ? 0 : a);
            if (a < 0) return gpm_error(GPM_EUSAGE, "--feet: the skeleton has no joint '%s'", name[0]);
            if (part && t < 0) return gpm_error(GPM_EUSAGE, "--feet: the skeleton has no joint '%s'", name[1]);
            int rc = add_foot(s, f, a, t);
            if (rc < 0) return rc;
        }
        return f->nfeet;
    }
    for (int j = 0; j < s->njoints && f->nfeet < GPM_FEET_MAX; j++) {
        if (s->joints[j].end_site || !is_ankle_name(s->joints[j].name)) continue;
        int nested = 0;
        for (int q = s->joints[j].parent; q >= 0 && !nested; q = s->joints[q].parent) nested = is_ankle_name(s->joints[q].name);
        if (nested) continue;
        if (add_foot(s, f, j, toe_of(s, j)) < 0) {
            gpm_error_clear();
            continue;
        }
    }
    return f->nfeet;
}

int gpm_feet_point_joint(const gpm_feet_t *f, int p)
{
    if (p < 0 || p >= f->npoints) return -1;
    return p % 2 ? f->toe[p / 2] : f->ankle[p / 2];
}

double gpm_contact_unit(const gpm_skeleton_t *s)
{
    if (s->unit_m > 0) return s->unit_m;
    double h = gpm_skeleton_height(s);
    return h > 0 ? 1.7 / h : 1.0;
}

int gpm_contact_track(const gpm_clip_t *c, const gpm_feet_t *f, double **pts)
{
    const gpm_skeleton_t *s = c->skel;
    int np = f->npoints, n = c->nframes;
    double *pos = gpm_malloc((size_t)s->njoints + 1, 3 * sizeof *pos);
    double *out = gpm_malloc((size_t)n * (size_t)np + 1, 3 * sizeof *out);
    *pts = NULL;
    if (!pos || !out) {
        free(pos);
        free(out);
        return GPM_ENOMEM;
    }
    for (int t = 0; t < n; t++) {
        gpm_skeleton_fk(s, c->data + (size_t)t * (size_t)s->nchan, pos, NULL);
        for (int p = 0; p < np; p++) {
            int j = gpm_feet_point_joint(f, p);
            if (j < 0) j = f->ankle[p / 2];
            memcpy(out + ((size_t)t * np + p) * 3, pos + 3 * j, 3 * sizeof *out);
        }
    }
    free(pos);
    *pts = out;
    return 0;
}

double gpm_percentile(double *v, int n, double p)
{
    if (n <= 0) return NAN;
    qsort(v, (size_t)n, sizeof(double), gpm_cmp_double);
    double pos = p / 100.0 * (n - 1);
    int i = (int)floor(pos);
    if (i >= n - 1) return v[n - 1];
    if (i < 0) return v[0];
    double t = pos - i;
    return v[i] * (1 - t) + v[i + 1] * t;
}

void gpm_contact_floor_add(const double *pts, int nframes, int npoints, int up, const gpm_contact_opts_t *o,
                           double *floor)
{
    double *h = malloc((size_t)nframes * sizeof *h + 1);
    if (!h) { /* the minimum needs no buffer */
        for (int p = 0; p < npoints; p++)
            for (int t = 0; t < nframes; t++) floor[p] = fmin(floor[p], pts[((size_t)t * npoints + p) * 3 + up]);
        return;
    }
    for (int p = 0; p < npoints; p++) {
        for (int t = 0; t < nframes; t++) h[t] = pts[((size_t)t * npoints + p) * 3 + up];
        if (nframes > 0) floor[p] = fmin(floor[p], gpm_percentile(h, nframes, o->floor_pct));
    }
    free(h);
}

void gpm_contact_speed(const double *pts, int nframes, int npoints, double frame_time, double unit_m,
                       double *speed)
{
    for (int t = 0; t < nframes; t++)
        for (int p = 0; p < npoints; p++) {
            int a = t > 0 ? t - 1 : t, b = t + 1 < nframes ? t + 1 : t;
            double d2 = 0;
            for (int i = 0; i < 3; i++) {
                double d = pts[((size_t)b * npoints + p) * 3 + i] - pts[((size_t)a * npoints + p) * 3 + i];
                d2 += d * d;
            }
            speed[(size_t)t * npoints + p] = b > a ? sqrt(d2) * unit_m / ((b - a) * frame_time) : 0;
        }
}

int gpm_contact_detect(const double *pts, int nframes, int npoints, double frame_time, double unit_m, int up,
                       const double *floor, const gpm_contact_opts_t *o, unsigned char *contact)
{
    int rc = gpm_contact_opts_check(o);
    if (rc < 0) return rc;
    if (!(frame_time > 0) || !(unit_m > 0) || up < 0 || up > 2)
        return gpm_error(GPM_EUSAGE, "contacts: frame time %g, unit %g, up axis %d", frame_time, unit_m, up);
    double *speed = gpm_malloc((size_t)nframes * (size_t)npoints + 1, sizeof *speed);
    if (!speed) return GPM_ENOMEM;
    gpm_contact_speed(pts, nframes, npoints, frame_time, unit_m, speed);
    int min_c = (int)ceil(o->min_contact / frame_time - 1e-9), min_g = (int)ceil(o->min_gap / frame_time - 1e-9);
    for (int p = 0; p < npoints; p++) {
        int on = 0;
        double hmin = 0;
        for (int t = 0; t < nframes; t++) {
            double h = (pts[((size_t)t * npoints + p) * 3 + up] - floor[p]) * unit_m, v = speed[(size_t)t * npoints + p];
            if (!isfinite(floor[p])) on = 0;
            else if (on) {
                /* a lift-off rises as it speeds up; a skating foot stays down */
                hmin = fmin(hmin, h);
                on = h <= o->exit_height && v <= o->exit_speed && !(v > o->enter_speed && h - hmin > o->lift);
            } else {
                on = h <= o->enter_height && v <= o->enter_speed;
                hmin = h;
            }
            contact[(size_t)t * npoints + p] = (unsigned char)on;
        }
        /* fill short gaps between two contacts, then drop short contacts */
        for (int pass = 0; pass < 2; pass++) {
            int t = 0;
            while (t < nframes) {
                unsigned char v = contact[(size_t)t * npoints + p];
                int e = t;
                while (e < nframes && contact[(size_t)e * npoints + p] == v) e++;
                int len = e - t;
                if (pass == 0 && !v && t > 0 && e < nframes && len < min_g)
                    for (int k = t; k < e; k++) contact[(size_t)k * npoints + p] = 1;
                if (pass == 1 && v && len < min_c)
                    for (int k = t; k < e; k++) contact[(size_t)k * npoints + p] = 0;
                t = e;
            }
        }
    }
    free(speed);
    return 0;
}

int gpm_contact_slides(const double *pts, const double *speed, const unsigned char *contact, int nframes, int npoints,
                       double frame_time, double unit_m, int up, const double *floor, const gpm_contact_opts_t *o,
                       gpm_slide_t *ep, int max)
{
    int count = 0;
    for (int p = 0; p < npoints; p++) {
        int mate = p % 2 ? p - 1 : p + 1 < npoints ? p + 1 : p, cur = -1; /* cur: the episode being extended */
        if (!isfinite(floor[p])) continue;
        for (int t = 0; t < nframes; t++) {
            double h = (pts[((size_t)t * npoints + p) * 3 + up] - floor[p]) * unit_m, v = speed[(size_t)t * npoints + p];
            int on = contact[(size_t)t * npoints + p] || contact[(size_t)t * npoints + mate];
            if (on || !(h <= o->enter_height) || !(v > o->enter_speed)) {
                cur = -1;
                continue;
            }
            if (cur < 0) {
                cur = count++;
                if (cur < max && ep) ep[cur] = (gpm_slide_t){p, t, 0, 0, INFINITY};
            }
            if (cur < max && ep) {
                /* a point on the floor counts fully, one at the band's top not at all: a swing
                 * foot comes down slowing, a skating one stays fast on the floor */
                ep[cur].n++;
                ep[cur].dist += v * frame_time * (1 - fmax(h, 0) / o->enter_height);
                ep[cur].hmin = fmin(ep[cur].hmin, h);
            }
        }
    }
    return count;
}

int gpm_contact_clip_detect(const gpm_clip_t *c, const gpm_feet_t *f, const double *floor, const gpm_contact_opts_t *o,
                            double **pts, unsigned char *contact)
{
    int rc = gpm_contact_track(c, f, pts);
    if (rc >= 0)
        rc = gpm_contact_detect(*pts, c->nframes, f->npoints, c->frame_time, gpm_contact_unit(c->skel), c->skel->up,
                                floor, o, contact);
    if (rc < 0) {
        free(*pts);
        *pts = NULL;
    }
    return rc < 0 ? rc : 0;
}

int gpm_contact_clip_slides(const gpm_clip_t *c, const gpm_feet_t *f, const double *floor, const gpm_contact_opts_t *o,
                            gpm_slide_t **ep, int *n)
{
    int nf = c->nframes, np = f->npoints, max = np * ((nf + 1) / 2) + 1, rc;
    double *pts = NULL, *speed = gpm_malloc((size_t)nf * (size_t)np + 1, sizeof *speed);
    unsigned char *con = gpm_malloc((size_t)nf * (size_t)np + 1, 1);
    const double unit = gpm_contact_unit(c->skel);
    *ep = gpm_malloc((size_t)max, sizeof **ep);
    *n = 0;
    rc = speed && con && *ep ? gpm_contact_clip_detect(c, f, floor, o, &pts, con) : GPM_ENOMEM;
    if (rc >= 0) {
        gpm_contact_speed(pts, nf, np, c->frame_time, unit, speed);
        *n = gpm_contact_slides(pts, speed, con, nf, np, c->frame_time, unit, c->skel->up, floor, o, *ep, max);
    }
    if (rc < 0) {
        free(*ep);
        *ep = NULL;
    }
    free(pts);
    free(speed);
    free(con);
    return rc < 0 ? rc : 0;
}

int gpm_contact_slide_ref(const gpm_slide_t *ep, int n, const gpm_contact_opts_t *o, double ref[2])
{
    double *v = gpm_malloc((size_t)n + 1, sizeof *v);
    if (!v) return GPM_ENOMEM;
    for (int kind = 0; kind < 2; kind++) {
        int k = 0;
        for (int i = 0; i < n; i++)
            if (ep[i].point % 2 == kind) v[k++] = ep[i].dist;
        /* a slide shorter than a contact the detector would drop is no slide */
        double least = o->enter_speed * o->min_contact;
        ref[kind] = k ? fmax(gpm_percentile(v, k, 95), least) : least;
    }
    free(v);
    return 0;
}

double gpm_contact_slide_worst(const gpm_slide_t *ep, int n, const double ref[2], int *which)
{
    double worst = 0;
    if (which) *which = -1;
    for (int i = 0; i < n; i++) {
        double r = ep[i].dist / ref[ep[i].point % 2];
        if (r > worst) {
            worst = r;
            if (which) *which = i;
        }
    }
    return worst;
}
