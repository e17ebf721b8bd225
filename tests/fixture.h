/* fixture.h: the test fixtures several test programs share (header-only, static). Test code only:
 * it asserts with cmocka, so include it after <cmocka.h>. */
#ifndef GPM_TEST_FIXTURE_H
#define GPM_TEST_FIXTURE_H

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "contact.h"
#include "feature.h"
#include "legik.h"
#include "model.h"
#include "strbuf.h"
#include "synth.h"

/* The tests' short name for M_PI (src/util.h holds the one definition). */
#ifndef PI
#define PI M_PI
#endif

/* One of the project's own synth clips, named "walk.bvh" / "jog.bvh". */
static inline gpm_clip_t *fx_synth(gpm_synth_action_t a, double seconds, unsigned long seed)
{
    gpm_synth_opts_t o;
    gpm_clip_t *c = NULL;
    gpm_synth_opts_init(&o);
    o.action = a;
    o.seconds = seconds;
    o.seed = seed;
    assert_int_equal(gpm_synth_clip(&o, &c), 0);
    c->source = gpm_strdup(a == GPM_SYNTH_JOG ? "jog.bvh" : "walk.bvh");
    return c;
}

/* The first swing of foot k (contacts con, n frames x np points) starting in [from, to): a run of
 * at least 8 frames in which neither of its points is in contact, [*a, *b). */
static inline void fx_swing(const unsigned char *con, int n, int np, int k, int from, int to, int *a, int *b)
{
    *a = *b = -1;
    for (int t = from; t < n && *b < 0; t++) {
        int on = con[t * np + 2 * k] || con[t * np + 2 * k + 1];
        if (!on && *a < 0 && t < to) *a = t;
        if (on && *a >= 0) {
            if (t - *a >= 8) *b = t;
            else *a = -1;
        }
    }
    assert_true(*a > 0 && *b > *a);
}

/* A foot gliding along the floor, as a blend that sweeps a swinging foot over it: from frame a to
 * b - 1 foot k's ankle of c is brought down to `level` (up coordinate, skeleton units; ramped in
 * and out over `ramp` frames), or as far down as the leg reaches, by two-link leg IK that keeps
 * the foot's world orientation, moving on as it did across the floor. Returns the distance the
 * ankle then covers across the floor from a to b - 1 (skeleton units). */
static inline double fx_glide(gpm_clip_t *c, const gpm_feet_t *f, int k, double level, int a, int b, int ramp)
{
    const gpm_skeleton_t *s = c->skel;
    double *pos = malloc((size_t)s->njoints * 3 * sizeof *pos), prev[3] = {0, 0, 0}, dist = 0;
    assert_non_null(pos);
    for (int t = a; t < b; t++) {
        double *fr = c->data + (size_t)t * s->nchan, target[3];
        int in = t - a + 1, out = b - t;
        double w = in < out ? in : out, d2 = 0;
        w = w >= ramp ? 1 : w / ramp;
        gpm_skeleton_fk(s, fr, pos, NULL);
        memcpy(target, pos + 3 * f->ankle[k], sizeof target);
        target[s->up] = (1 - w) * target[s->up] + w * level;
        gpm_leg_t leg = {f->hip[k], f->knee[k], f->ankle[k]};
        assert_true(gpm_leg_ik(s, &leg, target, NULL, 0.995, 1, fr) >= 0);
        gpm_skeleton_fk(s, fr, pos, NULL);
        const double *A = pos + 3 * f->ankle[k];
        for (int i = 0; i < 3; i++)
            if (i != s->up) d2 += (A[i] - prev[i]) * (A[i] - prev[i]);
        if (t > a) dist += sqrt(d2);
        memcpy(prev, A, sizeof prev);
    }
    free(pos);
    return dist;
}

/* A deep copy of a model, through its file form (write, parse). */
static inline gpm_model_t *fx_model_copy(const gpm_model_t *m)
{
    gpm_model_t *b = NULL;
    gpm_str_t t = GPM_STR_INIT;
    assert_int_equal(gpm_model_write(m, &t), 0);
    assert_int_equal(gpm_model_parse("copy.xml", t.s, t.l, &b), 0);
    gpm_str_free(&t);
    return b;
}

/* A stage-CONSTRAINED model of the clips (one sequence each), X a smooth curve per sequence. */
static inline gpm_model_t *fx_model_from_clips(gpm_clip_t **clips, int n, const char *const *actions)
{
    gpm_model_t *m = gpm_model_init();
    assert_non_null(m);
    assert_int_equal(gpm_layout_build((const gpm_clip_t *const *)clips, n, 1e-6, &m->layout), 0);
    m->skel = gpm_skeleton_dup(clips[0]->skel);
    assert_non_null(m->skel);
    m->seq = calloc((size_t)n, sizeof *m->seq);
    assert_non_null(m->seq);
    m->nseq = n;
    int N = 0;
    for (int c = 0; c < n; c++) N += clips[c]->nframes;
    int D = m->layout.ndims;
    assert_int_equal(gpm_mat_init(&m->Y, N, D), 0);
    assert_int_equal(gpm_mat_init(&m->X, N, 2), 0);
    int r = 0;
    for (int c = 0; c < n; c++) {
        gpm_mat_t R = GPM_MAT_INIT;
        gpm_model_seq_t *S = &m->seq[c];
        assert_int_equal(gpm_feature_encode(&m->layout, clips[c], &R, &S->origin), 0);
        S->action = strdup(actions[c]);
        S->first = 1;
        S->last = clips[c]->nframes;
        S->start = r;
        S->nframes = clips[c]->nframes;
        for (int t = 0; t < R.rows; t++, r++) {
            for (int d = 0; d < D; d++) GPM_AT(&m->Y, r, d) = GPM_AT(&R, t, d);
            double th = 2 * PI * t / R.rows;
            GPM_AT(&m->X, r, 0) = 3.0 * c + cos(th);
            GPM_AT(&m->X, r, 1) = sin(th);
        }
        gpm_mat_destroy(&R);
    }
    m->D = D;
    m->W = malloc((size_t)D * sizeof *m->W);
    for (int d = 0; d < D; d++) m->W[d] = 1;
    m->theta[0] = m->theta[1] = 1;
    m->theta[2] = 100;
    m->thetad[0] = 0.1;
    m->thetad[1] = m->thetad[2] = 1;
    m->thetad[3] = 100;
    m->stage = GPM_STAGE_CONSTRAINED;
    return m;
}

/* X := two fixed linear projections of the centred poses, each scaled to unit spread, so that
 * pose -> latent is a smooth function (a GP can near-interpolate it). */
static inline void fx_latent_from_poses(gpm_model_t *m)
{
    int N = m->Y.rows, D = m->D;
    for (int c = 0; c < 2; c++) {
        double s = 0, s2 = 0;
        for (int r = 0; r < N; r++) {
            double v = 0;
            for (int d = 0; d < D; d++) v += GPM_AT(&m->Y, r, d) * (c ? sin(1.7 * d + 0.3) : cos(0.9 * d));
            GPM_AT(&m->X, r, c) = v;
            s += v;
            s2 += v * v;
        }
        double mu = s / N, sd = sqrt(s2 / N - mu * mu);
        for (int r = 0; r < N; r++) GPM_AT(&m->X, r, c) = (GPM_AT(&m->X, r, c) - mu) / sd;
    }
}

#endif
