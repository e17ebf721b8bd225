/* test_interpolate.c: the interpolate stage on constructed models whose blends are known: a joint
 * at 0 and 90 degrees, two rotations about different axes (slerp and exp-map variants differ),
 * root velocities, the candidate grid near and away from clip ends, the cap and the log. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "interpolate.h"
#include "rotation.h"
#include "synth.h"
#include "fixture.h"


#define assert_near(a, b, eps) assert_near_at((a), (b), (eps), __FILE__, __LINE__)
static void assert_near_at(double a, double b, double eps, const char *file, int line)
{
    if (!(fabs(a - b) <= eps)) {
        print_error("%.17g != %.17g (eps %g)\n", a, b, eps);
        _fail(file, line);
    }
}

/* Hips (6 channels, walks along +Z, Y up) > Spine (ZXY) > Spine_End. */
static gpm_skeleton_t *tiny_skel(void)
{
    static const gpm_chan_t six[6] = {GPM_CH_XPOS, GPM_CH_YPOS, GPM_CH_ZPOS, GPM_CH_ZROT, GPM_CH_XROT, GPM_CH_YROT};
    static const gpm_chan_t zxy[3] = {GPM_CH_ZROT, GPM_CH_XROT, GPM_CH_YROT};
    gpm_skeleton_t *s = gpm_skeleton_init();
    assert_non_null(s);
    assert_int_equal(gpm_skeleton_add_joint(s, "Hips", -1), 0);
    assert_int_equal(gpm_skeleton_add_joint(s, "Spine", 0), 1);
    assert_int_equal(gpm_skeleton_add_joint(s, "Spine_End", 1), 2);
    s->joints[0].nchan = 6;
    memcpy(s->joints[0].chan, six, sizeof six);
    s->joints[1].nchan = 3;
    memcpy(s->joints[1].chan, zxy, sizeof zxy);
    s->joints[2].end_site = 1;
    s->joints[1].offset[1] = 20;
    s->joints[2].offset[1] = 15;
    s->up = 1;
    assert_int_equal(gpm_skeleton_finish(s), 0);
    return s;
}

/* n frames at 30 fps, Hips moving speed units per frame along +Z; Spine Xrot rx, Yrot ry + dry t. */
static gpm_clip_t *tiny_clip(int n, double speed, double rx, double ry, double dry)
{
    gpm_clip_t *c = gpm_clip_init(tiny_skel(), n, 1.0 / 30);
    assert_non_null(c);
    for (int t = 0; t < n; t++) {
        double *f = c->data + (size_t)t * (size_t)c->skel->nchan;
        f[0] = 0;
        f[1] = 90;
        f[2] = speed * t;
        f[6] = 0;          /* Spine Z */
        f[7] = rx;         /* Spine X */
        f[8] = ry + dry * t; /* Spine Y */
    }
    return c;
}

static void set_endpoints(gpm_model_t *m, int n, const gpm_model_endpoint_t *e)
{
    m->endpoints = calloc((size_t)n, sizeof *e);
    memcpy(m->endpoints, e, (size_t)n * sizeof *e);
    m->nendpoints = n;
}

/* Full-layout dim named name (via feature.c's own naming), or fail. */
static int full_dim(const gpm_model_t *m, const char *name)
{
    char buf[64];
    for (int k = 0; k < m->layout.nfull; k++) {
        assert_int_equal(gpm_layout_dim_name(&m->layout, m->skel, k, buf, sizeof buf), 0);
        if (strcmp(buf, name) == 0) return k;
    }
    fail_msg("no dim %s", name);
    return -1;
}

static gpm_model_t *two_clip_model(int n, double rxa, double rya, double drya, double rxb, double ryb,
                                   double dryb)
{
    gpm_clip_t *c[2] = {tiny_clip(n, 1.0, rxa, rya, drya), tiny_clip(n, 3.0, rxb, ryb, dryb)};
    static const char *const act[2] = {"walk", "jog"};
    gpm_model_t *m = fx_model_from_clips(c, 2, act);
    gpm_clip_destroy(c[0]);
    gpm_clip_destroy(c[1]);
    return m;
}

/* ---- log capture ---- */
static char logbuf[16384];
static void sink(int level, const char *msg, void *ctx)
{
    (void)level;
    (void)ctx;
    size_t l = strlen(logbuf);
    snprintf(logbuf + l, sizeof logbuf - l, "%s\n", msg);
}
static int old_level;
static void log_start(void)
{
    logbuf[0] = '\0';
    old_level = gpm_log_get_level();
    gpm_log_set_level(GPM_LOG_DEBUG);
    gpm_log_set_sink(sink, NULL);
}
static void log_stop(void)
{
    gpm_log_set_sink(NULL, NULL);
    gpm_log_set_level(old_level);
}

static void test_weight(void **state)
{
    (void)state;
    assert_near(gpm_interp_weight(0, 11), 1, 0);
    assert_near(gpm_interp_weight(10, 11), 0, 1e-15);
    assert_near(gpm_interp_weight(5, 11), 0.5, 1e-15);
    /* smoothstep at t = 0.25: 2/64 - 3/16 + 1 */
    assert_near(gpm_interp_weight(1, 5), 2.0 / 64 - 3.0 / 16 + 1, 1e-15);
    for (int k = 1; k < 30; k++) assert_true(gpm_interp_weight(k, 30) < gpm_interp_weight(k - 1, 30));
}

/* The rotation dims found by gpm_pose_desc_init are exactly the dims feature.c names .rx/.ry/.rz. */
static void test_desc_matches_layout(void **state)
{
    (void)state;
    gpm_synth_opts_t so;
    gpm_synth_opts_init(&so);
    so.seconds = 1;
    gpm_clip_t *c = NULL;
    assert_int_equal(gpm_synth_clip(&so, &c), 0);
    gpm_layout_t L;
    assert_int_equal(gpm_layout_build((const gpm_clip_t *const *)&c, 1, 1e-6, &L), 0);
    gpm_pose_desc_t d;
    assert_int_equal(gpm_pose_desc_init(&L, c->skel, L.ndims, &d), 0);
    assert_int_equal(d.nfull, L.nfull);
    int nrotdims = 0;
    for (int k = 0; k < L.nfull; k++) {
        char buf[128];
        assert_int_equal(gpm_layout_dim_name(&L, c->skel, k, buf, sizeof buf), 0);
        size_t n = strlen(buf);
        int rot = n > 3 && buf[n - 3] == '.' && buf[n - 2] == 'r' && strchr("xyz", buf[n - 1]);
        assert_int_equal(rot, d.is_rot[k]);
        nrotdims += rot;
    }
    assert_int_equal(nrotdims, 3 * d.nrot);
    assert_true(d.nrot >= 10);
    for (int r = 0; r < d.nrot; r++) {
        char buf[128];
        assert_int_equal(gpm_layout_dim_name(&L, c->skel, d.rot0[r], buf, sizeof buf), 0);
        assert_string_equal(buf + strlen(buf) - 3, ".rx");
    }
    gpm_pose_desc_destroy(&d);
    gpm_layout_destroy(&L);
    gpm_clip_destroy(c);
}

/* Spine at 0 and at 90 degrees about Y, root at 1 and 3 units per frame: the candidate of length
 * 11 with zero offsets has, at its midpoint frame 5, Spine at 45 degrees about Y (both methods)
 * and forward velocity 2. With a drift of 0.01 rad per frame the expected angle is the mean of
 * the source (frame i+5) and target (frame j-5) angles. */
static void test_midpoint_same_axis(void **state)
{
    (void)state;
    for (int method = 0; method < 2; method++) {
        gpm_model_t *m = two_clip_model(40, 0, 0, 0.01, 0, PI / 2, 0.01);
        const gpm_model_endpoint_t e = {0, 20, 1, 22, 0.5};
        set_endpoints(m, 1, &e);
        gpm_interp_opts_t io;
        gpm_interp_opts_init(&io, NULL);
        io.method = method;
        io.S = 5;
        io.grid_steps = 1;
        io.nlengths = 1;
        io.lengths30[0] = 11;
        io.min_action_s = 0;
        assert_int_equal(gpm_interpolate_run(m, &io), 0);
        assert_int_equal(m->stage, GPM_STAGE_INTERPOLATED);
        assert_int_equal(m->ncandidates, 9);
        assert_int_equal(gpm_model_check(m), 0);
        int ry = full_dim(m, "Spine.ry"), rx = full_dim(m, "Spine.rx"), vf = full_dim(m, "traj.vfwd");
        int found = 0;
        double *full = malloc((size_t)m->layout.nfull * sizeof *full);
        for (int c = 0; c < m->ncandidates; c++) {
            const gpm_model_candidate_t *C = &m->candidates[c];
            assert_string_equal(C->method, method ? "expmap" : "slerp");
            assert_int_equal(C->length, 11);
            assert_int_equal(C->latent.rows, 0);
            if (C->from_offset != 0 || C->to_offset != 0) continue;
            found = 1;
            gpm_pose_row_to_full(&m->layout, &C->poses, 5, full);
            double expect = 0.5 * (0.01 * (20 + 5) + PI / 2 + 0.01 * (22 - 5));
            assert_near(full[ry], expect, 1e-9);
            assert_near(full[rx], 0, 1e-9);
            assert_near(full[vf], 2.0, 1e-9);
            /* both ends are the sequences' own poses */
            gpm_pose_row_to_full(&m->layout, &C->poses, 0, full);
            assert_near(full[ry], 0.01 * 20, 1e-12);
            assert_near(full[vf], 1.0, 1e-12);
            gpm_pose_row_to_full(&m->layout, &C->poses, 10, full);
            assert_near(full[ry], PI / 2 + 0.01 * 22, 1e-12);
            assert_near(full[vf], 3.0, 1e-12);
            /* frame 2: source weight w(2/10) = 0.896 */
            double w = 2 * 0.008 - 3 * 0.04 + 1;
            gpm_pose_row_to_full(&m->layout, &C->poses, 2, full);
            assert_near(full[vf], w * 1 + (1 - w) * 3, 1e-12);
        }
        assert_true(found);
        free(full);
        gpm_model_destroy(&m);
    }
}

/* Spine at 90 degrees about X vs 90 about Y: slerp's midpoint is 60 degrees from both (half of
 * the 120-degree arc) and turns 2 acos(sqrt(2/3)) = 70.53 degrees about (1,1,0)/sqrt 2; the
 * exp-map midpoint is (pi/4, pi/4, 0): the same axis but 63.64 degrees, 60.4 from both ends. */
static void test_midpoint_two_axes(void **state)
{
    (void)state;
    double ang[2][2], mag[2];
    for (int method = 0; method < 2; method++) {
        gpm_model_t *m = two_clip_model(30, PI / 2, 0, 0, 0, PI / 2, 0);
        const gpm_model_endpoint_t e = {0, 10, 1, 15, 0.5};
        set_endpoints(m, 1, &e);
        gpm_interp_opts_t io;
        gpm_interp_opts_init(&io, NULL);
        io.method = method;
        io.S = 3;
        io.grid_steps = 1;
        io.nlengths = 1;
        io.lengths30[0] = 21;
        io.min_action_s = 0;
        assert_int_equal(gpm_interpolate_run(m, &io), 0);
        int r0 = full_dim(m, "Spine.rx");
        double *full = malloc((size_t)m->layout.nfull * sizeof *full);
        const gpm_model_candidate_t *C = &m->candidates[4]; /* da = db = 0: grid order */
        assert_int_equal(C->from_offset, 0);
        assert_int_equal(C->to_offset, 0);
        gpm_pose_row_to_full(&m->layout, &C->poses, 10, full);
        double va[3] = {PI / 2, 0, 0}, vb[3] = {0, PI / 2, 0}, Ra[9], Rb[9], Rm[9];
        gpm_expmap_to_mat(va, Ra);
        gpm_expmap_to_mat(vb, Rb);
        gpm_expmap_to_mat(full + r0, Rm);
        ang[method][0] = gpm_mat3_angle_between(Ra, Rm);
        ang[method][1] = gpm_mat3_angle_between(Rm, Rb);
        mag[method] = sqrt(full[r0] * full[r0] + full[r0 + 1] * full[r0 + 1] + full[r0 + 2] * full[r0 + 2]);
        assert_near(full[r0], full[r0 + 1], 1e-9);
        assert_near(full[r0 + 2], 0, 1e-9);
        assert_near(gpm_mat3_angle_between(Ra, Rb), 2 * PI / 3, 1e-9);
        if (method == GPM_INTERP_EXPMAP) {
            assert_near(full[r0], PI / 4, 1e-9);
            assert_near(full[r0 + 1], PI / 4, 1e-9);
            assert_near(full[r0 + 2], 0, 1e-9);
        }
        free(full);
        gpm_model_destroy(&m);
    }
    assert_near(ang[0][0], PI / 3, 1e-9);
    assert_near(ang[0][1], PI / 3, 1e-9);
    /* exp-map midpoint is symmetric too, but off the geodesic: each angle differs from 60 */
    assert_near(ang[1][0], ang[1][1], 1e-9);
    assert_true(fabs(ang[1][0] - PI / 3) > 0.2 * PI / 180);
    assert_near(mag[0], 2 * acos(sqrt(2.0 / 3)), 1e-9);
    assert_near(mag[1], PI / (2 * sqrt(2.0)), 1e-9);
    print_message("two axes: slerp %.4f %.4f deg, expmap %.4f %.4f deg\n", ang[0][0] * 180 / PI,
                  ang[0][1] * 180 / PI, ang[1][0] * 180 / PI, ang[1][1] * 180 / PI);
}

/* Defaults (S 30, 7 offsets per side, lengths 10 20 30) on 61-frame clips: end point 0 (i = j =
 * 30) has 7 x 7 x 3 = 147 candidates, end point 1 (i = 5, j = 58) has its window clipped to 5
 * frames before i and 2 after j: offsets {-5 0 10 20 30} x {-30 -20 -10 0 2}, 5 x 5 x 3 = 75, and
 * the log says so (for end point 1 only). */
static void test_grid_and_clipping(void **state)
{
    (void)state;
    gpm_model_t *m = two_clip_model(61, 0, 0, 0.01, 0, 1.0, -0.01);
    const gpm_model_endpoint_t e[2] = {{0, 30, 1, 30, 0.5}, {0, 5, 1, 58, 0.7}};
    set_endpoints(m, 2, e);
    gpm_interp_opts_t io;
    gpm_interp_opts_init(&io, NULL);
    io.min_action_s = 0;
    io.nlengths = 3; /* 10, 20, 30 frames */
    io.lengths30[0] = 10;
    io.lengths30[1] = 20;
    io.lengths30[2] = 30;
    log_start();
    int rc = gpm_interpolate_run(m, &io);
    log_stop();
    assert_int_equal(rc, 0);
    assert_int_equal(m->ncandidates, 147 + 75);
    assert_int_equal(gpm_model_check(m), 0);
    /* (sequences, end points and the clip's own frames counted from 1, seconds beside them) */
    assert_non_null(strstr(logbuf, "sequence 1 ("));
    assert_non_null(strstr(logbuf, "end point 2 leaves at frame 6 (0.17 s) with 0.17 s before"));
    assert_non_null(strstr(logbuf, "sequence 2 ("));
    assert_non_null(strstr(logbuf, "end point 2 enters at frame 59 (1.93 s) with 1.00 s before and 0.07 s after"));
    assert_non_null(strstr(logbuf, "clipped"));
    assert_null(strstr(logbuf, "end point 1 "));
    assert_non_null(strstr(logbuf, "222 candidate segments (slerp)"));
    int n0 = 0, n1 = 0, minda1 = 99, maxdb1 = -99, maxda0 = -99;
    for (int c = 0; c < m->ncandidates; c++) {
        const gpm_model_candidate_t *C = &m->candidates[c];
        const gpm_model_endpoint_t *E = &m->endpoints[C->endpoint];
        assert_true(C->from_offset >= -30 && C->from_offset <= 30);
        assert_true(C->to_offset >= -30 && C->to_offset <= 30);
        int fa = E->i + C->from_offset, fb = E->j + C->to_offset;
        assert_true(fa >= 0 && fa < 61 && fb >= 0 && fb < 61);
        assert_true(C->length == 10 || C->length == 20 || C->length == 30);
        assert_int_equal(C->poses.rows, C->length);
        assert_int_equal(C->poses.cols, m->D);
        if (c > 0) assert_true(C->endpoint >= m->candidates[c - 1].endpoint);
        /* leaves exactly at source frame fa, arrives exactly at target frame fb */
        for (int d = 0; d < m->D; d++) {
            assert_near(GPM_AT(&C->poses, 0, d), GPM_AT(&m->Y, m->seq[0].start + fa, d), 1e-12);
            assert_near(GPM_AT(&C->poses, C->length - 1, d), GPM_AT(&m->Y, m->seq[1].start + fb, d), 1e-12);
        }
        if (C->endpoint == 0) {
            n0++;
            if (C->from_offset > maxda0) maxda0 = C->from_offset;
        } else {
            n1++;
            if (C->from_offset < minda1) minda1 = C->from_offset;
            if (C->to_offset > maxdb1) maxdb1 = C->to_offset;
        }
    }
    assert_int_equal(n0, 147);
    assert_int_equal(n1, 75);
    assert_int_equal(maxda0, 30);
    assert_int_equal(minda1, -5);
    assert_int_equal(maxdb1, 2);

    /* the stage refuses a model that is not at CONSTRAINED */
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    assert_int_equal(gpm_stage_interpolate(m, &o), GPM_EUSAGE);
    /* the exp-map variant names itself */
    m->stage = GPM_STAGE_CONSTRAINED;
    io.method = GPM_INTERP_EXPMAP;
    assert_int_equal(gpm_interpolate_run(m, &io), 0);
    assert_int_equal(m->ncandidates, 222);
    assert_string_equal(m->candidates[0].method, "expmap");
    gpm_model_destroy(&m);
}

/* A cap of 50 over 2 end points keeps 25 each, nearest the end point first (the zero offsets
 * survive), and logs it. */
static void test_cap(void **state)
{
    (void)state;
    gpm_model_t *m = two_clip_model(61, 0, 0, 0.01, 0, 1.0, -0.01);
    const gpm_model_endpoint_t e[2] = {{0, 30, 1, 30, 0.5}, {1, 20, 0, 40, 0.7}};
    set_endpoints(m, 2, e);
    gpm_interp_opts_t io;
    gpm_interp_opts_init(&io, NULL);
    io.max_candidates = 50;
    io.min_action_s = 0;
    io.nlengths = 3; /* 10, 20, 30 frames */
    io.lengths30[0] = 10;
    io.lengths30[1] = 20;
    io.lengths30[2] = 30;
    log_start();
    int rc = gpm_interpolate_run(m, &io);
    log_stop();
    assert_int_equal(rc, 0);
    assert_int_equal(m->ncandidates, 50);
    assert_non_null(strstr(logbuf, "exceed the cap 50"));
    int zero[2] = {0, 0}, per[2] = {0, 0};
    for (int c = 0; c < m->ncandidates; c++) {
        const gpm_model_candidate_t *C = &m->candidates[c];
        per[C->endpoint]++;
        if (C->from_offset == 0 && C->to_offset == 0) zero[C->endpoint]++;
        /* 25 of priority (|da|+|db|, length): sums 0 (3), 10 (12), 20 (30, partly) */
        assert_true(abs(C->from_offset) + abs(C->to_offset) <= 20);
    }
    assert_int_equal(per[0], 25);
    assert_int_equal(per[1], 25);
    assert_int_equal(zero[0], 3);
    assert_int_equal(zero[1], 3);
    gpm_model_destroy(&m);
}

/* Both actions on screen: with the stage's defaults (--min-action 0.5 s) no candidate leaves its
 * source or enters its target within 15 frames (0.5 s at 30 Hz) of a clip end, even for an end
 * point 5 frames from a clip's start; the blend lengths are the defaults in seconds. */
static void test_min_action(void **state)
{
    (void)state;
    gpm_model_t *m = two_clip_model(61, 0, 0, 0.01, 0, 1.0, -0.01);
    const gpm_model_endpoint_t e[2] = {{0, 30, 1, 30, 0.5}, {0, 5, 1, 58, 0.7}};
    set_endpoints(m, 2, e);
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.max_candidates = 100000;
    assert_int_equal(gpm_pipeline_min_action(m, &o, 0), 15);
    assert_int_equal(gpm_stage_interpolate(m, &o), 0);
    assert_true(m->ncandidates > 0);
    int lens[64] = {0}, nlens = 0;
    for (int c = 0; c < m->ncandidates; c++) {
        const gpm_model_candidate_t *C = &m->candidates[c];
        const gpm_model_endpoint_t *E = &m->endpoints[C->endpoint];
        int leave = E->i + C->from_offset - 1, enter = E->j + C->to_offset + 1;
        assert_true(leave >= 15 && leave <= 60 - 15);
        assert_true(enter >= 15 && enter <= 60 - 15);
        int seen = 0;
        for (int k = 0; k < nlens; k++) seen |= lens[k] == C->length;
        if (!seen && nlens < 64) lens[nlens++] = C->length;
    }
    assert_int_equal(nlens, 6); /* 0.2 .. 1.5 s: 6, 10, 15, 23, 30, 45 frames */
    /* a clip shorter than 1.5 s keeps a third at each end */
    m->seq[0].nframes = 30;
    assert_int_equal(gpm_pipeline_min_action(m, &o, 0), 10);
    gpm_model_destroy(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_weight),
        cmocka_unit_test(test_desc_matches_layout),
        cmocka_unit_test(test_midpoint_same_axis),
        cmocka_unit_test(test_midpoint_two_axes),
        cmocka_unit_test(test_grid_and_clipping),
        cmocka_unit_test(test_cap),
        cmocka_unit_test(test_min_action),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
