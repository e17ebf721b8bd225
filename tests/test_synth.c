/* test_synth.c: the project's own walk and jog (src/synth.c): the skeleton every golden file and
 * test depends on, determinism, variation by seed, and a gait that plants its feet. Contact is
 * found by the rule `gpmgm eval` uses (pipeline/eval.h): a foot joint within 3 cm of its lowest
 * height in the clip and no faster than the 40th percentile of its speeds. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "bvh.h"
#include "legik.h"
#include "rotation.h"
#include "synth.h"

static gpm_clip_t *make(gpm_synth_action_t a, double seconds, double fps, unsigned long seed)
{
    gpm_synth_opts_t o;
    gpm_clip_t *c = NULL;
    gpm_synth_opts_init(&o);
    o.action = a;
    o.seconds = seconds;
    o.fps = fps;
    o.seed = seed;
    assert_int_equal(gpm_synth_clip(&o, &c), 0);
    return c;
}

/* One leg through a clip: world positions (cm) of hip, knee and ankle ("Foot", what eval tracks). */
typedef struct {
    int n;
    double *hip, *knee, *ankle; /* n x 3 */
    double *speed;              /* n - 1: |ankle_{t+1} - ankle_t| */
    double *flex;               /* n: knee flexion, degrees */
    unsigned char *contact;     /* n: eval's rule */
    double minh;
} leg_t;

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

static double dist3(const double *a, const double *b)
{
    return sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

static void leg_init(leg_t *L, const gpm_clip_t *c, const char *side)
{
    const gpm_skeleton_t *s = c->skel;
    char name[3][32];
    snprintf(name[0], sizeof name[0], "%sUpLeg", side);
    snprintf(name[1], sizeof name[1], "%sLeg", side);
    snprintf(name[2], sizeof name[2], "%sFoot", side);
    int j[3];
    for (int k = 0; k < 3; k++) assert_true((j[k] = gpm_skeleton_find(s, name[k])) >= 0);
    int n = L->n = c->nframes;
    L->hip = calloc((size_t)n * 3, sizeof(double));
    L->knee = calloc((size_t)n * 3, sizeof(double));
    L->ankle = calloc((size_t)n * 3, sizeof(double));
    L->speed = calloc((size_t)n, sizeof(double));
    L->flex = calloc((size_t)n, sizeof(double));
    L->contact = calloc((size_t)n, 1);
    double *pos = calloc((size_t)s->njoints * 3, sizeof(double)), *sorted = calloc((size_t)n, sizeof(double));
    assert_true(L->hip && L->knee && L->ankle && L->speed && L->flex && L->contact && pos && sorted);
    L->minh = INFINITY;
    for (int t = 0; t < n; t++) {
        gpm_skeleton_fk(s, c->data + (size_t)t * s->nchan, pos, NULL);
        memcpy(L->hip + 3 * t, pos + 3 * j[0], 3 * sizeof(double));
        memcpy(L->knee + 3 * t, pos + 3 * j[1], 3 * sizeof(double));
        memcpy(L->ankle + 3 * t, pos + 3 * j[2], 3 * sizeof(double));
        double u[3], v[3];
        for (int i = 0; i < 3; i++) {
            u[i] = L->knee[3 * t + i] - L->hip[3 * t + i];
            v[i] = L->ankle[3 * t + i] - L->knee[3 * t + i];
        }
        double cs = (u[0] * v[0] + u[1] * v[1] + u[2] * v[2]) / (dist3(L->knee + 3 * t, L->hip + 3 * t) * dist3(L->ankle + 3 * t, L->knee + 3 * t));
        L->flex[t] = acos(cs > 1 ? 1 : cs < -1 ? -1 : cs) * 180 / M_PI;
        L->minh = fmin(L->minh, L->ankle[3 * t + 1]);
    }
    for (int t = 0; t + 1 < n; t++) sorted[t] = L->speed[t] = dist3(L->ankle + 3 * t + 3, L->ankle + 3 * t);
    qsort(sorted, (size_t)n - 1, sizeof(double), cmp_double);
    double pos40 = 0.4 * (n - 2);
    int i = (int)floor(pos40);
    double thr = i >= n - 2 ? sorted[n - 2] : sorted[i] + (pos40 - i) * (sorted[i + 1] - sorted[i]);
    for (int t = 0; t < n; t++)
        L->contact[t] = L->ankle[3 * t + 1] - L->minh <= 3.0 && L->speed[t < n - 1 ? t : n - 2] <= thr;
    free(pos);
    free(sorted);
}

static void leg_free(leg_t *L)
{
    free(L->hip);
    free(L->knee);
    free(L->ankle);
    free(L->speed);
    free(L->flex);
    free(L->contact);
}

/* ---- tests -------------------------------------------------------------------------------- */

/* The golden model and every synth-based test assume this skeleton: names, parents, offsets. */
static void test_skeleton_unchanged(void **state)
{
    (void)state;
    gpm_skeleton_t *s = gpm_synth_skeleton();
    assert_non_null(s);
    static const struct {
        const char *name, *parent;
        double off[3];
    } want[] = {{"Hips", NULL, {0, 0, 0}},          {"LeftUpLeg", "Hips", {9, -5, 0}},
                {"LeftLeg", "LeftUpLeg", {0, -42, 0}}, {"LeftFoot", "LeftLeg", {0, -42, 0}},
                {"LeftToeBase", "LeftFoot", {0, -7, 12}}, {"RightUpLeg", "Hips", {-9, -5, 0}},
                {"Spine1", "Spine", {0, 16, 0}},     {"Head", "Neck", {0, 9, 2}},
                {"LeftForeArm", "LeftArm", {28, 0, 0}}, {"RightHand", "RightForeArm", {-25, 0, 0}}};
    for (size_t k = 0; k < sizeof want / sizeof want[0]; k++) {
        int j = gpm_skeleton_find(s, want[k].name);
        assert_true(j >= 0);
        int p = s->joints[j].parent;
        if (want[k].parent) assert_string_equal(s->joints[p].name, want[k].parent);
        else assert_int_equal(p, -1);
        for (int i = 0; i < 3; i++) assert_true(s->joints[j].offset[i] == want[k].off[i]);
    }
    int ends = 0;
    for (int j = 0; j < s->njoints; j++) ends += s->joints[j].end_site;
    assert_int_equal(s->njoints - ends, 21);
    assert_int_equal(ends, 5);
    assert_int_equal(s->nchan, 6 + 20 * 3);
    gpm_skeleton_destroy(s);
}

/* Same options, same bytes; another seed, another clip; the steps differ from cycle to cycle. */
static void test_deterministic_and_varied(void **state)
{
    (void)state;
    for (int a = 0; a < 2; a++) {
        gpm_clip_t *c1 = make(a, 4, 30, 7), *c2 = make(a, 4, 30, 7), *c3 = make(a, 4, 30, 8);
        size_t n = (size_t)c1->nframes * c1->skel->nchan;
        assert_int_equal(c1->nframes, 120);
        assert_memory_equal(c1->data, c2->data, n * sizeof(double));
        gpm_str_t s1 = GPM_STR_INIT, s2 = GPM_STR_INIT;
        gpm_bvh_write_opts_t wo;
        gpm_bvh_write_opts_init(&wo);
        assert_int_equal(gpm_bvh_write(c1, &wo, &s1), 0);
        assert_int_equal(gpm_bvh_write(c2, &wo, &s2), 0);
        assert_int_equal(s1.l, s2.l);
        assert_memory_equal(s1.s, s2.s, s1.l);
        double diff = 0;
        for (size_t k = 0; k < n; k++) diff = fmax(diff, fabs(c1->data[k] - c3->data[k]));
        printf("%s: largest channel difference between seeds 7 and 8: %.3f\n", a ? "jog" : "walk", diff);
        assert_true(diff > 1);
        /* step lengths: ankle travel between the middles of consecutive contact runs */
        leg_t L;
        leg_init(&L, c1, "Left");
        double lo = INFINITY, hi = -INFINITY, prev = NAN;
        for (int t = 0; t < L.n;) {
            if (!L.contact[t]) {
                t++;
                continue;
            }
            int e = t;
            while (e + 1 < L.n && L.contact[e + 1]) e++;
            double z = L.ankle[3 * ((t + e) / 2) + 2];
            if (t > 0 && e < L.n - 1) {
                if (!isnan(prev)) {
                    lo = fmin(lo, z - prev);
                    hi = fmax(hi, z - prev);
                }
                prev = z;
            }
            t = e + 1;
        }
        printf("%s: stride %.2f .. %.2f cm\n", a ? "jog" : "walk", lo, hi);
        assert_true(hi - lo > 0.5);
        assert_true(lo > 80);
        leg_free(&L);
        gpm_str_free(&s1);
        gpm_str_free(&s2);
        gpm_clip_destroy(c1);
        gpm_clip_destroy(c2);
        gpm_clip_destroy(c3);
    }
}

/* The walk plants each foot once per cycle: eval finds the contact, and while in contact the foot
 * moves well under 1 cm per frame (at 30 and 120 fps), drifting little more than its 2 cm roll. */
static void test_walk_plants_feet(void **state)
{
    (void)state;
    static const double fps[2] = {30, 120};
    for (int r = 0; r < 2; r++)
        for (unsigned long seed = 1; seed <= 4; seed++) {
            gpm_clip_t *c = make(GPM_SYNTH_WALK, 4, fps[r], seed);
            for (int side = 0; side < 2; side++) {
                leg_t L;
                leg_init(&L, c, side ? "Right" : "Left");
                int runs = 0, full = 0, shortest = L.n;
                double worst = 0, drift = 0;
                for (int t = 0; t < L.n; t++) {
                    if (!L.contact[t]) continue;
                    if (t == 0 || !L.contact[t - 1]) runs++;
                    if (t + 1 < L.n && L.contact[t + 1]) worst = fmax(worst, L.speed[t]);
                }
                for (int t = 0; t < L.n;) {
                    if (!L.contact[t]) {
                        t++;
                        continue;
                    }
                    int e = t;
                    while (e + 1 < L.n && L.contact[e + 1]) e++;
                    if (t > 0 && e < L.n - 1) {
                        full++;
                        shortest = e - t + 1 < shortest ? e - t + 1 : shortest;
                        drift = fmax(drift, dist3(L.ankle + 3 * e, L.ankle + 3 * t));
                    }
                    t = e + 1;
                }
                if (seed == 1)
                    printf("walk %g fps %s foot: %d contact runs (%d whole, shortest %d frames), largest contact step "
                           "%.3f cm, largest drift in a run %.3f cm\n",
                           fps[r], side ? "right" : "left", runs, full, shortest, worst, drift);
                /* 4 s at 0.95 cycles/s: 3 to 5 stances, each one run */
                assert_true(runs >= 3 && runs <= 5);
                assert_true(full >= 3);
                assert_true(worst < 1.0);
                /* the 2 cm roll, plus the slow first or last swing frames eval counts in */
                assert_true(drift < 3.5);
                assert_true(shortest >= (int)(0.25 * fps[r]));
                leg_free(&L);
            }
            gpm_clip_destroy(c);
        }
}

/* The knee flexes in swing and stays nearly straight in stance but for the loading flexion just
 * after the foot strikes; a walk never leaves the ground with both feet. */
static void test_walk_knee_phase(void **state)
{
    (void)state;
    gpm_clip_t *c = make(GPM_SYNTH_WALK, 4, 30, 1);
    leg_t L[2];
    leg_init(&L[0], c, "Left");
    leg_init(&L[1], c, "Right");
    for (int side = 0; side < 2; side++) {
        double stance_max = 0, swing_max = 0, strike = 0, load = 0, *fl = calloc((size_t)L[side].n, sizeof(double));
        int nload = 0, nst = 0;
        assert_non_null(fl);
        for (int t = 0; t < L[side].n; t++) {
            if (L[side].contact[t]) {
                stance_max = fmax(stance_max, L[side].flex[t]);
                fl[nst++] = L[side].flex[t];
            } else swing_max = fmax(swing_max, L[side].flex[t]);
        }
        qsort(fl, (size_t)nst, sizeof(double), cmp_double);
        double median = fl[nst / 2];
        free(fl);
        /* loading: the largest flexion in the first half of each whole run, over the one at strike */
        for (int t = 1; t < L[side].n;) {
            if (!L[side].contact[t]) {
                t++;
                continue;
            }
            int e = t;
            while (e + 1 < L[side].n && L[side].contact[e + 1]) e++;
            if (e < L[side].n - 1) {
                double m = 0;
                for (int k = t; k <= (t + e) / 2; k++) m = fmax(m, L[side].flex[k]);
                strike = fmax(strike, L[side].flex[t]);
                load = fmax(load, m - L[side].flex[t]);
                nload++;
            }
            t = e + 1;
        }
        printf("%s knee: stance median %.1f max %.1f, swing max %.1f, at strike at most %.1f, loading flexion up "
               "to +%.1f degrees (%d stances)\n", side ? "right" : "left", median, stance_max, swing_max, strike, load,
               nload);
        assert_true(nload >= 3);
        /* the largest stance values are the last contact frames, as the heel rises */
        assert_true(median < 15);
        assert_true(stance_max < 30);
        assert_true(swing_max > 50);
        assert_true(strike < 10);
        assert_true(load > 5);
    }
    int flight = 0;
    for (int t = 0; t < c->nframes; t++)
        flight += L[0].ankle[3 * t + 1] - L[0].minh > 3 && L[1].ankle[3 * t + 1] - L[1].minh > 3;
    printf("walk: %d frames with both ankles over 3 cm up\n", flight);
    assert_true(flight <= 2);
    leg_free(&L[0]);
    leg_free(&L[1]);
    gpm_clip_destroy(c);
}

/* The jog: flight twice a cycle, the planted foot still, a deeper knee in swing than the walk's. */
static void test_jog(void **state)
{
    (void)state;
    gpm_clip_t *c = make(GPM_SYNTH_JOG, 4, 30, 2);
    leg_t L[2];
    leg_init(&L[0], c, "Left");
    leg_init(&L[1], c, "Right");
    int flights = 0;
    for (int t = 0; t < c->nframes; t++) {
        int up = L[0].ankle[3 * t + 1] - L[0].minh > 1 && L[1].ankle[3 * t + 1] - L[1].minh > 1;
        int was = t > 0 && L[0].ankle[3 * t - 2] - L[0].minh > 1 && L[1].ankle[3 * t - 2] - L[1].minh > 1;
        flights += up && !was;
    }
    for (int side = 0; side < 2; side++) {
        double planted = 0, swing_max = 0, stance_max = 0;
        for (int t = 0; t < L[side].n; t++) {
            swing_max = fmax(swing_max, L[side].flex[t]);
            /* planted: both frames of the step on the lowest height (eval's 40% rule also takes in
             * the frames either side of a jog's shorter stance) */
            if (t + 1 < L[side].n && L[side].ankle[3 * t + 1] - L[side].minh < 0.05 &&
                L[side].ankle[3 * t + 4] - L[side].minh < 0.05) {
                planted = fmax(planted, L[side].speed[t]);
                stance_max = fmax(stance_max, L[side].flex[t]);
            }
        }
        printf("jog %s: largest planted step %.3f cm, knee up to %.1f planted, %.1f degrees in all\n",
               side ? "right" : "left", planted, stance_max, swing_max);
        assert_true(planted > 0 && planted < 1.0);
        assert_true(stance_max > 35 && stance_max < 70);
        assert_true(swing_max > 80);
        leg_free(&L[side]);
    }
    printf("jog: %d flight phases in 4 s\n", flights);
    assert_true(flights >= 8);
    gpm_clip_destroy(c);
}

/* Start and heading move the whole walk, feet included. */
static void test_heading(void **state)
{
    (void)state;
    gpm_synth_opts_t o;
    gpm_clip_t *c = NULL;
    gpm_synth_opts_init(&o);
    o.start[0] = 100;
    o.start[1] = 50;
    o.heading = M_PI / 2;
    assert_int_equal(gpm_synth_clip(&o, &c), 0);
    leg_t L;
    leg_init(&L, c, "Left");
    const double *first = L.hip, *last = L.hip + 3 * (L.n - 1);
    printf("heading 90: hip from (%.1f, %.1f) to (%.1f, %.1f)\n", first[0], first[2], last[0], last[2]);
    assert_true(fabs(first[0] - 100) < 20 && fabs(first[2] - 50) < 20);
    assert_true(last[0] - first[0] > 400);
    assert_true(fabs(last[2] - first[2]) < 5);
    double worst = 0;
    for (int t = 0; t + 1 < L.n; t++)
        if (L.contact[t] && L.contact[t + 1]) worst = fmax(worst, L.speed[t]);
    assert_true(worst < 1.0);
    leg_free(&L);
    gpm_clip_destroy(c);
}

/* The synth legs come from legik with the hinge rule (gpm_leg_ik_hinge): every knee's local
 * rotation is a pure bend about its own X axis, as the gait is drawn (Rx(k) on a thigh that
 * swings then twists). Through gpm_leg_ik's smallest rotation the knees took a twist of their own. */
static void test_knee_is_a_hinge(void **state)
{
    (void)state;
    for (int a = 0; a < 2; a++) {
        gpm_clip_t *c = make(a ? GPM_SYNTH_JOG : GPM_SYNTH_WALK, 3, 30, 5);
        const gpm_skeleton_t *s = c->skel;
        double worst = 0, most = 0;
        for (int side = 0; side < 2; side++) {
            const gpm_joint_t *kn = &s->joints[gpm_skeleton_find(s, side ? "RightLeg" : "LeftLeg")];
            for (int f = 0; f < c->nframes; f++) {
                double L[9];
                gpm_joint_local_rotation(kn, c->data + (size_t)f * (size_t)s->nchan, L);
                /* L's first column is L e_x */
                worst = fmax(worst, fabs(L[0] - 1) + fabs(L[3]) + fabs(L[6]));
                most = fmax(most, acos(fmin(1, L[4])) * 180 / M_PI);
            }
        }
        assert_true(worst < 1e-9);
        assert_true(most > 30); /* the knees do bend */
        gpm_clip_destroy(c);
    }
}

/* gpm_leg_ik_hinge on the synth leg from its rest pose, over targets and twists: the ankle lands
 * on the target and the knee bends about the hinge across the thigh turned by the twist (h = t x v
 * for thigh t and bend direction v, against Rot(t, twist) of g across t). */
static void test_legik_hinge(void **state)
{
    (void)state;
    gpm_skeleton_t *s = gpm_synth_skeleton();
    assert_non_null(s);
    gpm_leg_t leg = {gpm_skeleton_find(s, "LeftUpLeg"), gpm_skeleton_find(s, "LeftLeg"), gpm_skeleton_find(s, "LeftFoot")};
    double *fr = calloc((size_t)s->nchan, sizeof *fr), *pos = calloc((size_t)s->njoints * 12, sizeof *pos);
    assert_non_null(fr);
    assert_non_null(pos);
    const double g[3] = {0.9, 0.1, -0.2}, twists[3] = {0, 0.3, -0.5};
    const double targets[3][3] = {{9, -70, 10}, {15, -60, -20}, {5, -80, 25}};
    int n = 0;
    for (int ti = 0; ti < 3; ti++)
        for (int k = 0; k < 3; k++) {
            memset(fr, 0, (size_t)s->nchan * sizeof *fr);
            double left = gpm_leg_ik_hinge(s, &leg, targets[k], NULL, g, twists[ti], 1.0, 0, fr);
            assert_true(left >= 0 && left < 1e-6);
            gpm_skeleton_fk(s, fr, pos, pos + 3 * (size_t)s->njoints);
            const double *H = pos + 3 * leg.hip, *K = pos + 3 * leg.knee, *A = pos + 3 * leg.ankle;
            double t[3], v[3], h[3], h0[3], th[3], want[3];
            double lt = sqrt((K[0] - H[0]) * (K[0] - H[0]) + (K[1] - H[1]) * (K[1] - H[1]) + (K[2] - H[2]) * (K[2] - H[2]));
            for (int i = 0; i < 3; i++) t[i] = (K[i] - H[i]) / lt;
            assert_true(gpm_leg_bend(H, K, A, v) > 0.1);
            h[0] = t[1] * v[2] - t[2] * v[1];
            h[1] = t[2] * v[0] - t[0] * v[2];
            h[2] = t[0] * v[1] - t[1] * v[0];
            double gt = g[0] * t[0] + g[1] * t[1] + g[2] * t[2], n0 = 0;
            for (int i = 0; i < 3; i++) n0 += (g[i] - gt * t[i]) * (g[i] - gt * t[i]);
            for (int i = 0; i < 3; i++) h0[i] = (g[i] - gt * t[i]) / sqrt(n0);
            th[0] = t[1] * h0[2] - t[2] * h0[1];
            th[1] = t[2] * h0[0] - t[0] * h0[2];
            th[2] = t[0] * h0[1] - t[1] * h0[0];
            for (int i = 0; i < 3; i++) {
                want[i] = cos(twists[ti]) * h0[i] + sin(twists[ti]) * th[i];
                assert_true(fabs(h[i] - want[i]) < 1e-9);
            }
            n++;
        }
    assert_int_equal(n, 9);
    free(fr);
    free(pos);
    gpm_skeleton_destroy(s);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_skeleton_unchanged), cmocka_unit_test(test_deterministic_and_varied),
        cmocka_unit_test(test_walk_plants_feet),   cmocka_unit_test(test_walk_knee_phase),
        cmocka_unit_test(test_jog),                cmocka_unit_test(test_heading),
        cmocka_unit_test(test_knee_is_a_hinge),    cmocka_unit_test(test_legik_hinge),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
