/* test_contact.c: the foot contact detector (src/contact.c), two-link leg IK (src/legik.c) and
 * the foot cleanup (src/footplant.c) on constructed motion with known contacts and slides. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "contact.h"
#include "fixture.h"
#include "footplant.h"
#include "legik.h"
#include "rotation.h"
#include "synth.h"

/* One point at 30 Hz in metres (unit 1, Y up): planted [0, 15), swing [15, 30) forward 2 m/s and
 * up to 10 cm, planted [30, 50) with a one-frame 4 m/s twitch at 40 (a glitch, not a lift), a
 * two-frame stop on the ground inside a swing at [60, 62) (too short for a contact), planted from
 * 70 to the end. */
static void track(double *p, int n)
{
    double x = 0;
    for (int t = 0; t < n; t++) {
        double y = 0;
        int swing = (t >= 15 && t < 30) || (t >= 50 && t < 60) || (t >= 62 && t < 70);
        if (swing) {
            x += 2.0 / 30;
            int t0 = t < 30 ? 15 : t < 60 ? 50 : 62, len = t < 30 ? 15 : t < 60 ? 10 : 8;
            y = 0.1 * sin(M_PI * (t - t0 + 0.5) / len);
        }
        p[3 * t] = x + (t == 40 ? 4.0 / 30 : 0);
        p[3 * t + 1] = y;
        p[3 * t + 2] = 0;
    }
}

static void test_detector_known_contacts(void **state)
{
    (void)state;
    enum { N = 90 };
    double p[3 * N], floor = INFINITY;
    unsigned char c[N];
    gpm_contact_opts_t o;
    gpm_contact_opts_init(&o);
    track(p, N);
    gpm_contact_floor_add(p, N, 1, 1, &o, &floor);
    assert_true(fabs(floor) < 1e-12);
    assert_int_equal(gpm_contact_detect(p, N, 1, 1.0 / 30, 1.0, 1, &floor, &o, c), 0);
    /* the frames next to a lift see half its speed in the central difference: allow one frame */
    for (int t = 0; t < N; t++) {
        int want = (t < 15) || (t >= 30 && t < 50) || t >= 70;
        int edge = t == 14 || t == 15 || t == 29 || t == 30 || t == 49 || t == 50 || t == 69 || t == 70;
        if (!edge) assert_int_equal(c[t], want);
    }
    assert_int_equal(c[40], 1); /* the twitch is a gap shorter than min_gap: filled */
    for (int t = 58; t < 64; t++) assert_int_equal(c[t], 0); /* the short stop is dropped */
    /* without the minimum durations the twitch splits the contact and the stop counts */
    o.min_gap = 0;
    o.min_contact = 0;
    assert_int_equal(gpm_contact_detect(p, N, 1, 1.0 / 30, 1.0, 1, &floor, &o, c), 0);
    assert_int_equal(c[39] | c[41], 0);
    assert_int_equal(c[60], 1);
    /* thresholds are metres: the same track in centimetres with unit 0.01 gives the same labels */
    double q[3 * N];
    unsigned char c2[N];
    for (int k = 0; k < 3 * N; k++) q[k] = 100 * p[k];
    double fq = 0;
    assert_int_equal(gpm_contact_detect(q, N, 1, 1.0 / 30, 0.01, 1, &fq, &o, c2), 0);
    assert_memory_equal(c, c2, N);
    /* a point with no floor is never in contact */
    double nofloor = INFINITY;
    assert_int_equal(gpm_contact_detect(p, N, 1, 1.0 / 30, 1.0, 1, &nofloor, &o, c), 0);
    for (int t = 0; t < N; t++) assert_int_equal(c[t], 0);
}

/* Floor slides on a constructed foot (ankle and toe, 30 Hz, metres, Y up): planted [0, 15) and
 * from 35, between them gliding 2 m/s along the floor 5 mm above it (a blend sweeping it over the
 * floor), then from 40 a real swing that rises 10 cm and passes low only as it leaves and lands.
 * The glide is one episode per point: frames 15-34, the first and last at 1 m/s (central
 * differences across the stop), weight 1 - 0.005 / 0.04, so (19 x 2 + 1) / 30 x 0.875 m. */
static void test_slides_known(void **state)
{
    (void)state;
    enum { N = 70, NP = 2 };
    double p[N * NP * 3], floor[NP], speed[N * NP];
    unsigned char c[N * NP];
    gpm_slide_t ep[NP * ((N + 1) / 2)];
    gpm_contact_opts_t o;
    gpm_contact_opts_init(&o);
    for (int t = 0; t < N; t++) {
        double x = 2.0 / 30 * fmin(fmax(t - 14, 0), 20), y = 0.005;
        if (t >= 40 && t < 55) {
            x += 2.0 / 30 * (t - 39);
            y = 0.1 * sin(M_PI * (t - 39) / 16.0);
        } else if (t >= 55) {
            x += 2.0 / 30 * 16;
        }
        double *a = p + (t * NP) * 3, *q = p + (t * NP + 1) * 3;
        a[0] = x, a[1] = 0.08 + y, a[2] = 0; /* the ankle 8 cm above its floor when planted */
        q[0] = x + 0.15, q[1] = y, q[2] = 0;
    }
    floor[0] = 0.08, floor[1] = 0; /* planted and gliding 5 mm above */
    assert_int_equal(gpm_contact_detect(p, N, NP, 1.0 / 30, 1.0, 1, floor, &o, c), 0);
    for (int t = 0; t < 15; t++) assert_true(c[t * NP] && c[t * NP + 1]);
    for (int t = 15; t < 35; t++) assert_false(c[t * NP] || c[t * NP + 1]);
    assert_true(c[36 * NP] && c[36 * NP + 1]);
    gpm_contact_speed(p, N, NP, 1.0 / 30, 1.0, speed);
    int n = gpm_contact_slides(p, speed, c, N, NP, 1.0 / 30, 1.0, 1, floor, &o, ep, NP * ((N + 1) / 2));
    assert_true(n >= 2);
    const double glide = 39.0 / 30 * (1 - 0.005 / 0.04);
    int seen[NP] = {0, 0};
    for (int i = 0; i < n; i++) {
        printf("# slide: point %d frames %d-%d distance %.4f m, lowest %.4f m\n", ep[i].point, ep[i].first,
               ep[i].first + ep[i].n - 1, ep[i].dist, ep[i].hmin);
        if (ep[i].first == 15) {
            assert_int_equal(ep[i].n, 20);
            assert_true(fabs(ep[i].dist - glide) < 1e-9);
            assert_true(fabs(ep[i].hmin - 0.005) < 1e-9);
            seen[ep[i].point]++;
        } else {
            assert_true(ep[i].first >= 39 && ep[i].first + ep[i].n <= 57); /* the real swing leaves and lands */
            assert_true(ep[i].dist < 0.1 * glide);
        }
    }
    assert_int_equal(seen[0], 1);
    assert_int_equal(seen[1], 1);
    /* counted without storing, and no more stored than asked */
    assert_int_equal(gpm_contact_slides(p, speed, c, N, NP, 1.0 / 30, 1.0, 1, floor, &o, NULL, 0), n);
    assert_int_equal(gpm_contact_slides(p, speed, c, N, NP, 1.0 / 30, 1.0, 1, floor, &o, ep, 1), n);
    /* the same glide 3 cm up counts less, and at the band's top (4 cm) not at all */
    for (int t = 15; t < 35; t++) p[(t * NP) * 3 + 1] += 0.03, p[(t * NP + 1) * 3 + 1] += 0.03;
    n = gpm_contact_slides(p, speed, c, N, NP, 1.0 / 30, 1.0, 1, floor, &o, ep, NP * ((N + 1) / 2));
    for (int i = 0; i < n; i++)
        if (ep[i].first == 15) assert_true(fabs(ep[i].dist - 39.0 / 30 * (1 - 0.035 / 0.04)) < 1e-9);
    for (int t = 15; t < 35; t++) p[(t * NP) * 3 + 1] += 0.0051, p[(t * NP + 1) * 3 + 1] += 0.0051;
    n = gpm_contact_slides(p, speed, c, N, NP, 1.0 / 30, 1.0, 1, floor, &o, ep, NP * ((N + 1) / 2));
    for (int i = 0; i < n; i++) assert_true(ep[i].first != 15);
    /* the sources' figure: per kind the p95 of the episodes, at least enter_speed x min_contact */
    gpm_slide_t src[21];
    for (int i = 0; i < 20; i++) src[i] = (gpm_slide_t){2 * (i % 2), 3 * i, 2, 0.01 * (i + 1), 0};
    src[20] = (gpm_slide_t){1, 5, 2, 0.02, 0}; /* one toe slide, under the least figure */
    double ref[2];
    assert_int_equal(gpm_contact_slide_ref(src, 21, &o, ref), 0);
    assert_true(fabs(ref[0] - (0.19 + 0.05 * 0.01)) < 1e-12); /* 95% of 19 steps past the first */
    assert_true(fabs(ref[1] - 0.35 * 0.1) < 1e-12);
    int w = -2;
    assert_true(fabs(gpm_contact_slide_worst(src, 21, ref, &w) - 0.2 / ref[0]) < 1e-12);
    assert_int_equal(w, 19);
    assert_true(gpm_contact_slide_worst(src, 0, ref, &w) == 0 && w == -1);
}

static void test_feet_found(void **state)
{
    (void)state;
    gpm_skeleton_t *s = gpm_synth_skeleton();
    gpm_feet_t f;
    assert_non_null(s);
    assert_int_equal(gpm_feet_find(s, NULL, &f), 2);
    assert_string_equal(s->joints[f.ankle[0]].name, "LeftFoot");
    assert_string_equal(s->joints[f.toe[0]].name, "LeftToeBase");
    assert_string_equal(s->joints[f.knee[0]].name, "LeftLeg");
    assert_string_equal(s->joints[f.hip[0]].name, "LeftUpLeg");
    assert_string_equal(s->joints[f.ankle[1]].name, "RightFoot");
    assert_int_equal(f.npoints, 4);
    assert_int_equal(gpm_feet_find(s, "RightFoot+RightToeBase_End", &f), 1);
    assert_string_equal(s->joints[f.ankle[0]].name, "RightFoot");
    assert_string_equal(s->joints[f.toe[0]].name, "RightToeBase_End");
    assert_true(gpm_feet_find(s, "LeftPaw", &f) == GPM_EUSAGE);
    assert_non_null(strstr(gpm_last_error(), "LeftPaw"));
    assert_true(gpm_feet_find(s, "Hips", &f) == GPM_EUSAGE); /* no knee and hip above it */
    gpm_skeleton_destroy(s);
}

static void test_leg_ik_reaches(void **state)
{
    (void)state;
    gpm_clip_t *c = fx_synth(GPM_SYNTH_WALK, 1.0, 3);
    gpm_feet_t f;
    assert_int_equal(gpm_feet_find(c->skel, NULL, &f), 2);
    const gpm_skeleton_t *s = c->skel;
    double *fr = c->data + 5 * (size_t)s->nchan, pos[3 * 64], rot[9 * 64], pos2[3 * 64], rot2[9 * 64];
    assert_true(s->njoints <= 64);
    gpm_skeleton_fk(s, fr, pos, rot);
    gpm_leg_t leg = {f.hip[0], f.knee[0], f.ankle[0]};
    double target[3] = {pos[3 * leg.ankle] + 6, pos[3 * leg.ankle + 1] + 4, pos[3 * leg.ankle + 2] - 5};
    double left = gpm_leg_ik(s, &leg, target, NULL, 0.995, 1, fr);
    assert_true(left >= 0 && left < 1e-6);
    gpm_skeleton_fk(s, fr, pos2, rot2);
    for (int i = 0; i < 3; i++) assert_true(fabs(pos2[3 * leg.ankle + i] - target[i]) < 1e-6);
    /* the foot keeps its world orientation; the other leg and the root do not move */
    assert_true(gpm_mat3_angle_between(rot + 9 * leg.ankle, rot2 + 9 * leg.ankle) < 1e-9);
    for (int i = 0; i < 3; i++) assert_true(fabs(pos2[3 * f.ankle[1] + i] - pos[3 * f.ankle[1] + i]) < 1e-9);
    /* out of reach: the leg stops at 0.995 of its length and says how far it is left */
    double far[3] = {pos[3 * leg.hip], pos[3 * leg.hip + 1] - 200, pos[3 * leg.hip + 2]};
    left = gpm_leg_ik(s, &leg, far, NULL, 0.995, 1, fr);
    assert_true(left > 100);
    gpm_clip_destroy(c);
}

/* A knee within a degree of straight has no bend plane of its own: the IK bends it the way `bend` says (a blend that
 * held a Bandai knee straight had it bent backwards by the world-axis default), whichever way that
 * is, and gpm_leg_bend reads the direction back. */
static void test_leg_ik_straight_knee_bends_as_told(void **state)
{
    (void)state;
    gpm_clip_t *c = fx_synth(GPM_SYNTH_WALK, 1.0, 3);
    gpm_feet_t f;
    assert_int_equal(gpm_feet_find(c->skel, NULL, &f), 2);
    const gpm_skeleton_t *s = c->skel;
    gpm_leg_t leg = {f.hip[0], f.knee[0], f.ankle[0]};
    double pos[3 * 64], rot[9 * 64], v[3];
    assert_true(s->njoints <= 64);
    for (int sign = -1; sign <= 1; sign += 2) {
        double *fr = gpm_malloc((size_t)s->nchan, sizeof *fr);
        assert_non_null(fr);
        memcpy(fr, c->data + 5 * (size_t)s->nchan, (size_t)s->nchan * sizeof *fr);
        const gpm_joint_t *K = &s->joints[leg.knee];
        /* half a degree of bend about the knee's first rotation axis: within GPM_LEG_STRAIGHT, so
         * `bend` decides, for one of the two signs against that half degree */
        int first = 1;
        for (int k = 0; k < K->nchan; k++)
            if (K->chan[k] >= GPM_CH_XROT && K->chan[k] <= GPM_CH_ZROT) {
                fr[K->chan0 + k] = first ? 0.5 * M_PI / 180 : 0; /* radians */
                first = 0;
            }
        gpm_skeleton_fk(s, fr, pos, rot);
        assert_true(gpm_leg_bend(pos + 3 * leg.hip, pos + 3 * leg.knee, pos + 3 * leg.ankle, v) < GPM_LEG_STRAIGHT);
        /* a target 10% nearer the hip along the leg, and a bend across it: the lateral axis */
        double target[3], bend[3] = {0, 0, 0};
        for (int i = 0; i < 3; i++) target[i] = pos[3 * leg.hip + i] + 0.9 * (pos[3 * leg.ankle + i] - pos[3 * leg.hip + i]);
        bend[(s->up + 2) % 3] = sign;
        double left = gpm_leg_ik(s, &leg, target, bend, 0.995, 1, fr);
        assert_true(left >= 0 && left < 1e-6);
        gpm_skeleton_fk(s, fr, pos, rot);
        assert_true(gpm_leg_bend(pos + 3 * leg.hip, pos + 3 * leg.knee, pos + 3 * leg.ankle, v) > 0.1);
        /* the bend across the final thigh */
        double u[3], e[3], nu = 0, bu = 0, ne = 0, dot = 0;
        for (int i = 0; i < 3; i++) {
            u[i] = pos[3 * leg.hip + i] - pos[3 * leg.knee + i];
            nu += u[i] * u[i];
        }
        for (int i = 0; i < 3; i++) bu += bend[i] * u[i] / sqrt(nu);
        for (int i = 0; i < 3; i++) {
            e[i] = bend[i] - bu * u[i] / sqrt(nu);
            ne += e[i] * e[i];
        }
        for (int i = 0; i < 3; i++) dot += v[i] * e[i] / sqrt(ne);
        assert_true(dot > 0.99);
        free(fr);
    }
    gpm_clip_destroy(c);
}

/* The clean synth walk both cleanup tests start from (3 s, seed 5): its feet, floor, contacts
 * (*con, nframes x npoints) and contact points' track (*pts); free both. */
static gpm_clip_t *walk_contacts(gpm_feet_t *f, double floor[4], unsigned char **con, double **pts)
{
    gpm_clip_t *c = fx_synth(GPM_SYNTH_WALK, 3.0, 5);
    gpm_contact_opts_t co;
    gpm_contact_opts_init(&co);
    assert_int_equal(gpm_feet_find(c->skel, NULL, f), 2);
    int n = c->nframes, np = f->npoints;
    for (int p = 0; p < 4; p++) floor[p] = INFINITY;
    *con = malloc((size_t)n * np);
    assert_int_equal(gpm_contact_track(c, f, pts), 0);
    gpm_contact_floor_add(*pts, n, np, c->skel->up, &co, floor);
    assert_int_equal(gpm_contact_detect(*pts, n, np, c->frame_time, 0.01, c->skel->up, floor, &co, *con), 0);
    return c;
}

/* A planted foot through a constructed blend: the walk with its root pushed 12 cm sideways and
 * 3 cm down over one second, as a blend between two takes whose trajectories differ would; the
 * contacts come from the clean walk. After the cleanup every held point stays where its hold
 * began within 1 mm, and no contact point goes below its floor. */
static void test_footplant_holds_through_blend(void **state)
{
    (void)state;
    gpm_feet_t f;
    gpm_footplant_opts_t fo;
    gpm_footplant_opts_init(&fo);
    double *pts = NULL, floor[4];
    unsigned char *con = NULL;
    gpm_clip_t *c = walk_contacts(&f, floor, &con, &pts);
    const gpm_skeleton_t *s = c->skel;
    int n = c->nframes, np = f.npoints;
    int held = 0;
    for (int k = 0; k < n * np; k++) held += con[k];
    assert_true(held > n); /* the walk plants each foot for a good part of its cycle */
    free(pts);
    int hips = gpm_skeleton_find(s, "Hips");
    for (int t = 0; t < n; t++) {
        double u = (t - 30) / 30.0, w = u <= 0 ? 0 : u >= 1 ? 1 : u * u * (3 - 2 * u);
        c->data[(size_t)t * s->nchan + s->joints[hips].chan0 + 0] += 12 * w;
        c->data[(size_t)t * s->nchan + s->joints[hips].chan0 + 1] -= 3 * w;
    }
    /* the slide is there before the cleanup */
    assert_int_equal(gpm_contact_track(c, &f, &pts), 0);
    double before = 0;
    for (int t = 31; t < n; t++)
        for (int p = 0; p < np; p += 2)
            if (con[t * np + p] && con[(t - 1) * np + p])
                before = fmax(before, fabs(pts[(t * np + p) * 3] - pts[((t - 1) * np + p) * 3]));
    assert_true(before > 0.3);
    free(pts);
    gpm_footplant_stats_t st;
    unsigned char *hold = malloc((size_t)n * f.nfeet);
    assert_int_equal(gpm_footplant_apply(c, &f, floor, con, NULL, &fo, hold, &st), 0);
    assert_true(st.max_residual < 1e-4);
    assert_int_equal(gpm_contact_track(c, &f, &pts), 0);
    double worst = 0, sink = 0;
    int nheld = 0, unheld_edge = 0;
    for (int k = 0; k < f.nfeet; k++) {
        int mode = 0;
        double anchor[3] = {0, 0, 0};
        for (int t = 0; t < n; t++) {
            int nm = hold[t * f.nfeet + k], p = 2 * k + (nm == 2);
            /* a hold is where the contact says: the ankle's while it is down, else the toe's */
            if (nm == 1) assert_true(con[t * np + 2 * k]);
            if (nm == 2) assert_true(con[t * np + 2 * k + 1]);
            /* ... and a contact frame is held but at a touch-down or lift-off, where the point
             * moves faster than hold_speed (then within `edge` of the contact's end) */
            if (!nm && (con[t * np + 2 * k] || con[t * np + 2 * k + 1])) {
                int edge = (int)lround(fo.edge / c->frame_time), q = 2 * k + !con[t * np + 2 * k], near = 0;
                for (int u = t - edge; u <= t + edge; u++) near |= u < 0 || u >= n || !con[u * np + q];
                assert_true(near);
                unheld_edge++;
            }
            if (nm && nm != mode) memcpy(anchor, pts + (t * np + p) * 3, sizeof anchor);
            if (nm)
                for (int i = 0; i < 3; i++) worst = fmax(worst, fabs(pts[(t * np + p) * 3 + i] - anchor[i]));
            nheld += nm != 0;
            mode = nm;
            for (int q = 0; q < 2; q++) sink = fmax(sink, floor[2 * k + q] - pts[(t * np + 2 * k + q) * 3 + s->up]);
        }
    }
    assert_true(nheld > n / 2);
    free(hold);
    printf("# foot cleanup: slide before %.2f cm/frame, held points within %.4f mm, deepest %.4f mm below floor, "
           "root lowered up to %.2f cm, %d contact frames left unheld at touch-down / lift-off\n", before, 10 * worst,
           10 * sink, st.max_root_drop, unheld_edge);
    assert_true(worst < 0.1);  /* 1 mm in centimetres */
    assert_true(sink < 0.01);
    free(pts);
    free(con);
    gpm_clip_destroy(c);
}

/* Largest second difference (skeleton units per frame^2) of a point's world track over [a, b]. */
static double track_acc(const double *pts, int np, int p, int a, int b)
{
    double worst = 0;
    for (int t = a + 1; t < b; t++) {
        double d2 = 0;
        for (int i = 0; i < 3; i++) {
            double v = pts[((t + 1) * np + p) * 3 + i] - 2 * pts[(t * np + p) * 3 + i] + pts[((t - 1) * np + p) * 3 + i];
            d2 += v * v;
        }
        worst = fmax(worst, sqrt(d2));
    }
    return worst;
}

/* A lift-off that a blend drags down: from the last frame of one foot's contact the whole figure
 * sinks 12 cm over 5 frames, so the foot goes 4 cm below the floor as it leaves it (Bandai walk ->
 * kick). The cleanup must raise it without a pop: the correction's own acceleration across the
 * lift-off stays below the clean walk's largest foot acceleration (1.05 against 1.95 cm/frame^2;
 * before the fix 2.58: the envelope that raised the swinging foot started at nearly its full
 * height in the first frame after the hold). The other foot, planted meanwhile, holds within
 * 1 mm and no contact point goes below its floor. */
static void test_footplant_liftoff_smooth(void **state)
{
    (void)state;
    gpm_feet_t f;
    gpm_footplant_opts_t fo;
    gpm_footplant_opts_init(&fo);
    double *pts = NULL, *raw = NULL, floor[4];
    unsigned char *con = NULL;
    gpm_clip_t *c = walk_contacts(&f, floor, &con, &pts);
    const gpm_skeleton_t *s = c->skel;
    int n = c->nframes, np = f.npoints, up = s->up;
    unsigned char *hold = malloc((size_t)n * f.nfeet);
    /* the clean walk's largest foot acceleration, and the left foot's first lift-off after half a
     * second: its last frame with a point in contact */
    double clean = fmax(track_acc(pts, np, 0, 0, n - 1), track_acc(pts, np, 1, 0, n - 1));
    int te = -1;
    for (int t = 15; t + 15 < n && te < 0; t++)
        if ((con[t * np] || con[t * np + 1]) && !con[(t + 1) * np] && !con[(t + 1) * np + 1]) te = t;
    assert_true(te > 0);
    free(pts);
    int hips = gpm_skeleton_find(s, "Hips");
    for (int t = te; t < n; t++) {
        double u = (t - te) / 5.0, w = u >= 1 ? 1 : u * u * (3 - 2 * u);
        c->data[(size_t)t * s->nchan + s->joints[hips].chan0 + 1] -= 12 * w;
    }
    double sunk = 0;
    assert_int_equal(gpm_contact_track(c, &f, &raw), 0);
    for (int t = te + 1; t < te + 10; t++)
        for (int q = 0; q < 2; q++) sunk = fmax(sunk, floor[q] - raw[(t * np + q) * 3 + up]);
    assert_true(sunk > 2); /* the swinging foot goes below its floor before the cleanup */
    assert_int_equal(gpm_footplant_apply(c, &f, floor, con, NULL, &fo, hold, NULL), 0);
    assert_int_equal(gpm_contact_track(c, &f, &pts), 0);
    for (int k = 0; k < n * np * 3; k++) raw[k] = pts[k] - raw[k]; /* the correction */
    double pop = fmax(track_acc(raw, np, 0, te - 3, te + 10), track_acc(raw, np, 1, te - 3, te + 10));
    double worst = 0, sink = 0, anchor[3] = {0, 0, 0};
    for (int t = 0, mode = 0; t < n; t++) {
        int nm = hold[t * f.nfeet + 1], p = 2 + (nm == 2); /* the right foot */
        if (nm && nm != mode) memcpy(anchor, pts + (t * np + p) * 3, sizeof anchor);
        if (nm)
            for (int i = 0; i < 3; i++) worst = fmax(worst, fabs(pts[(t * np + p) * 3 + i] - anchor[i]));
        mode = nm;
        for (int q = 0; q < np; q++)
            if (con[t * np + q]) sink = fmax(sink, floor[q] - pts[(t * np + q) * 3 + up]);
    }
    printf("# lift-off sinking %.1f cm: the correction's acceleration across it %.3f cm/frame^2 (the clean walk's "
           "largest foot acceleration %.3f), planted foot within %.4f mm, deepest contact %.4f mm below floor\n",
           sunk, pop, clean, 10 * worst, 10 * sink);
    assert_true(pop < clean);
    assert_true(worst < 0.1); /* 1 mm in centimetres */
    assert_true(sink < 0.01);
    free(hold);
    free(pts);
    free(raw);
    free(con);
    gpm_clip_destroy(c);
}

/* The worst floor slide of clip c over ref (gpm_contact_slide_worst). */
static double worst_slide(const gpm_clip_t *c, const gpm_feet_t *f, const double *floor, const double ref[2])
{
    gpm_contact_opts_t co;
    gpm_slide_t *ep = NULL;
    int n = 0;
    gpm_contact_opts_init(&co);
    assert_int_equal(gpm_contact_clip_slides(c, f, floor, &co, &ep, &n), 0);
    double w = gpm_contact_slide_worst(ep, n, ref, NULL);
    free(ep);
    return w;
}

/* A swinging foot a blend sweeps along the floor: the clean walk's left foot brought down to 3 mm
 * above its floor through the middle of a swing (fx_glide). The cleanup, given the clean walk's own
 * floor-slide figure, raises it out of the contact band: the clip's worst slide ends within
 * slide_factor of that figure (from several times it), smoothly (the correction's acceleration under
 * the clean walk's largest foot acceleration) and with no point below its floor; without the
 * figure (the default) it is left as it was. */
static void test_footplant_lifts_glide(void **state)
{
    (void)state;
    gpm_feet_t f;
    gpm_footplant_opts_t fo;
    gpm_contact_opts_t co;
    gpm_footplant_opts_init(&fo);
    gpm_contact_opts_init(&co);
    double *pts = NULL, *raw = NULL, floor[4], ref[2];
    unsigned char *con = NULL;
    gpm_clip_t *c = walk_contacts(&f, floor, &con, &pts);
    int n = c->nframes, np = f.npoints, up = c->skel->up;
    double clean = fmax(track_acc(pts, np, 0, 0, n - 1), track_acc(pts, np, 1, 0, n - 1));
    gpm_slide_t *ep = NULL;
    int nep = 0;
    assert_int_equal(gpm_contact_clip_slides(c, &f, floor, &co, &ep, &nep), 0);
    assert_int_equal(gpm_contact_slide_ref(ep, nep, &co, ref), 0);
    free(ep);
    double w0 = worst_slide(c, &f, floor, ref);
    /* the left foot's first swing after half a second: a run out of contact */
    int a, b;
    fx_swing(con, n, np, 0, 15, n, &a, &b);
    double dist = fx_glide(c, &f, 0, floor[0] + 0.3, a + 1, b - 1, 2);
    double w1 = worst_slide(c, &f, floor, ref);
    assert_int_equal(gpm_contact_track(c, &f, &raw), 0);
    gpm_clip_t *keep = gpm_clip_dup(c);
    gpm_footplant_stats_t st;
    assert_int_equal(gpm_footplant_fix(keep, &f, floor, &co, &fo, &st), 0);
    double w_default = worst_slide(keep, &f, floor, ref);
    memcpy(fo.slide_ref, ref, sizeof fo.slide_ref);
    assert_int_equal(gpm_footplant_fix(c, &f, floor, &co, &fo, &st), 0);
    double w2 = worst_slide(c, &f, floor, ref);
    free(pts);
    assert_int_equal(gpm_contact_track(c, &f, &pts), 0);
    for (int k = 0; k < n * np * 3; k++) raw[k] = pts[k] - raw[k]; /* the correction */
    double pop = fmax(track_acc(raw, np, 0, a - 8, b + 8), track_acc(raw, np, 1, a - 8, b + 8)), sink = 0;
    for (int t = 0; t < n; t++)
        for (int q = 0; q < np; q++) sink = fmax(sink, floor[q] - pts[(t * np + q) * 3 + up]);
    printf("# glide over frames %d-%d, %.1f cm across the floor: worst slide %.2f x the clean walk's (clean %.2f, "
           "left by the default cleanup %.2f), %.2f after the cleanup raised %d; the correction's acceleration "
           "%.3f cm/frame^2 (the clean walk's largest foot acceleration %.3f), deepest %.4f mm below floor\n",
           a + 2, b - 1, dist, w1, w0, w_default, w2, st.slides_raised, pop, clean, 10 * sink);
    assert_true(w0 <= fo.slide_factor);
    assert_true(w1 > 2 * fo.slide_factor);
    assert_true(w_default > 2 * fo.slide_factor);
    assert_true(st.slides_raised >= 1);
    /* the largest move is the lift; a held ankle moves less (the synth walk's planted feet creep
     * up to 1.7 mm a frame, and a hold keeps them where they were planted) */
    printf("# largest ankle move %.2f cm, of a held ankle %.4f cm (frame %d)\n", st.max_shift, st.max_hold_shift,
           st.max_hold_frame);
    assert_true(st.max_shift > 4 && st.max_hold_shift < 3 && st.max_hold_frame >= 0);
    assert_true(w2 <= fo.slide_factor);
    assert_true(pop < clean);
    assert_true(sink < 0.01);
    free(pts);
    free(raw);
    free(con);
    gpm_clip_destroy(keep);
    gpm_clip_destroy(c);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_detector_known_contacts),
        cmocka_unit_test(test_slides_known),
        cmocka_unit_test(test_feet_found),
        cmocka_unit_test(test_leg_ik_reaches),
        cmocka_unit_test(test_leg_ik_straight_knee_bends_as_told),
        cmocka_unit_test(test_footplant_holds_through_blend),
        cmocka_unit_test(test_footplant_liftoff_smooth),
        cmocka_unit_test(test_footplant_lifts_glide),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
