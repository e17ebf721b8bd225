/* test_track: the particle filter of pipeline/track.h on cases whose answer is known, its
 * arithmetic (src/particle.h), the annotations reader and the transition windows. */
#include <math.h>
#include <setjmp.h>
#include <stdarg.h>
#include <stddef.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <cmocka.h>

#include "annotations.h"
#include "feature.h"
#include "fixture.h"
#include "model.h"
#include "particle.h"
#include "rng.h"
#include "track.h"

/* ---- particle arithmetic ------------------------------------------------------------------- */

static void test_normalise(void **st)
{
    (void)st;
    double w[3] = {-1000.0, -1001.0, -INFINITY}, ess;
    assert_int_equal(gpm_particle_normalise(w, 3, &ess), 0);
    /* the ratio survives although exp(-1000) underflows */
    assert_true(fabs(w[0] / w[1] - exp(1.0)) < 1e-12);
    assert_true(w[2] == 0.0);
    assert_true(fabs(w[0] + w[1] - 1.0) < 1e-15);
    assert_true(fabs(ess - 1.0 / (w[0] * w[0] + w[1] * w[1])) < 1e-12);
    double u[4] = {2, 2, 2, 2};
    assert_int_equal(gpm_particle_normalise(u, 4, &ess), 0);
    assert_true(fabs(ess - 4.0) < 1e-12 && fabs(u[3] - 0.25) < 1e-15);
    double z[2] = {-INFINITY, -INFINITY};
    assert_int_equal(gpm_particle_normalise(z, 2, NULL), GPM_ENUM);
    double nn[2] = {0, NAN};
    assert_int_equal(gpm_particle_normalise(nn, 2, NULL), GPM_ENUM);
    assert_int_equal(gpm_particle_normalise(nn, 0, NULL), GPM_EUSAGE);
}

static void test_systematic(void **st)
{
    (void)st;
    const double w[4] = {0.5, 0.25, 0.25, 0.0};
    int idx[8], cnt[4];
    for (double u = 0.0; u < 1.0; u += 0.125) {
        gpm_particle_systematic(w, 4, 4, u, idx);
        memset(cnt, 0, sizeof cnt);
        for (int k = 0; k < 4; k++) cnt[idx[k]]++;
        /* floor or ceil of m w_i copies; a zero weight is never drawn */
        assert_int_equal(cnt[0], 2);
        assert_int_equal(cnt[1], 1);
        assert_int_equal(cnt[2], 1);
        assert_int_equal(cnt[3], 0);
        for (int k = 1; k < 4; k++) assert_true(idx[k] >= idx[k - 1]);
    }
    /* m draws from n: 8 from 4 */
    gpm_particle_systematic(w, 4, 8, 0.3, idx);
    memset(cnt, 0, sizeof cnt);
    for (int k = 0; k < 8; k++) cnt[idx[k]]++;
    assert_int_equal(cnt[0], 4);
    assert_int_equal(cnt[1] + cnt[2], 4);
    assert_int_equal(cnt[3], 0);
    double m[2], X[6] = {0, 10, 1, 20, 2, 30}; /* 3 x 2, row-major */
    const double ww[3] = {0.5, 0.5, 0};
    gpm_particle_mean(X, 3, 2, ww, m);
    assert_true(fabs(m[0] - 0.5) < 1e-15 && fabs(m[1] - 15) < 1e-15);
}

/* The adaptive proposal's arithmetic: levels picked by their shares, and the EM step moving the
 * shares to the level that made the weighted particles' moves. */
static void test_mixture(void **st)
{
    (void)st;
    const double a3[3] = {0.2, 0.5, 0.3};
    assert_int_equal(gpm_particle_pick(a3, 3, 0.0), 0);
    assert_int_equal(gpm_particle_pick(a3, 3, 0.19), 0);
    assert_int_equal(gpm_particle_pick(a3, 3, 0.2), 1);
    assert_int_equal(gpm_particle_pick(a3, 3, 0.69), 1);
    assert_int_equal(gpm_particle_pick(a3, 3, 0.71), 2);
    assert_int_equal(gpm_particle_pick(a3, 3, 0.999999), 2);
    /* 8 particles in 2 dims, base variance 0.01, levels adding 0.01 and 1: the first four moved
     * about the narrow level's sd (0.14), the last four about the wide one's (1) */
    enum { N = 8 };
    double d2[N], base[N], w[N], lev[2] = {0.01, 1.0};
    for (int i = 0; i < N; i++) {
        base[i] = 0.01;
        d2[i] = i < 4 ? 2 * 0.02 : 2 * 1.01;
    }
    /* the weight on the narrow movers: the shares go (almost all) to the narrow level */
    for (int i = 0; i < N; i++) w[i] = i < 4 ? 0.25 : 0.0;
    double al[2] = {0.5, 0.5};
    assert_int_equal(gpm_particle_mixture_update(N, 2, w, d2, base, 2, lev, 0.05, al), 0);
    assert_true(fabs(al[0] + al[1] - 1) < 1e-12);
    assert_true(al[0] > 0.9 && al[1] >= 0.05 - 1e-12);
    /* on the wide movers: to the wide level, and a share at its floor stays there */
    for (int i = 0; i < N; i++) w[i] = i < 4 ? 0.0 : 0.25;
    double aw[2] = {0.95, 0.05};
    assert_int_equal(gpm_particle_mixture_update(N, 2, w, d2, base, 2, lev, 0.05, aw), 0);
    assert_true(aw[1] > 0.9 && aw[0] >= 0.05 - 1e-12);
    /* a move of 100 sd of the narrow level: its density underflows, the update does not */
    double far = 2e4, one = 1.0, b1 = 0.01, ab[2] = {0.5, 0.5};
    assert_int_equal(gpm_particle_mixture_update(1, 2, &one, &far, &b1, 2, lev, 0.0, ab), 0);
    assert_true(ab[1] == 1.0 && ab[0] == 0.0);
    /* even weight on both kinds of move: the shares stay near even */
    for (int i = 0; i < N; i++) w[i] = 1.0 / N;
    double ae[2] = {0.5, 0.5};
    assert_int_equal(gpm_particle_mixture_update(N, 2, w, d2, base, 2, lev, 0.05, ae), 0);
    assert_true(fabs(ae[0] - 0.5) < 0.05);
    assert_int_equal(gpm_particle_mixture_update(N, 2, w, d2, base, 2, lev, 0.5, ae), GPM_EUSAGE);
}

static void test_rng(void **st)
{
    (void)st;
    gpm_rng_t a, b, c;
    gpm_rng_seed(&a, gpm_track_seed(7, "16_06.amc"));
    gpm_rng_seed(&b, gpm_track_seed(7, "16_06.amc"));
    gpm_rng_seed(&c, gpm_track_seed(7, "16_09.amc"));
    int same = 1, differ = 0;
    double s = 0, s2 = 0;
    for (int i = 0; i < 20000; i++) {
        double x = gpm_rng_normal(&a), y = gpm_rng_normal(&b), z = gpm_rng_normal(&c);
        same &= x == y;
        differ += x != z;
        s += x;
        s2 += x * x;
    }
    assert_true(same);
    assert_true(differ > 19000);
    assert_true(fabs(s / 20000) < 0.03 && fabs(s2 / 20000 - 1) < 0.05);
}

/* The linear scan gpm_nearest_row must agree with exactly. */
static int scan_nearest(const double *X, int n, int q, const double *x)
{
    int best = 0;
    double bd = INFINITY;
    for (int i = 0; i < n; i++) {
        double d2 = 0;
        for (int k = 0; k < q; k++) d2 += (X[i * q + k] - x[k]) * (X[i * q + k] - x[k]);
        if (d2 < bd) bd = d2, best = i;
    }
    return best;
}

/* Random points on a coarse grid (so coordinates and whole points repeat: ties), queried at
 * random places, at the points themselves and far outside: the same row as the scan every time;
 * once as drawn, once stretched 10x along the last coordinate, which the index then sorts on. */
static void test_nearest(void **st)
{
    (void)st;
    enum { N = 300, Q = 3 };
    double X[N * Q], x[Q];
    gpm_rng_t r;
    gpm_rng_seed(&r, 11);
    for (int stretch = 0; stretch <= 1; stretch++) {
        for (int i = 0; i < N * Q; i++)
            X[i] = floor(8 * gpm_rng_uniform(&r)) / 4 - 1;
        for (int i = 0; stretch && i < N; i++) X[i * Q + Q - 1] *= 10;
        gpm_nearest_t nn;
        assert_int_equal(gpm_nearest_init(&nn, X, N, Q), 0);
        if (stretch) assert_int_equal(nn.axis, Q - 1);
        int agree = 0, probes = 0, far = 0;
        for (int t = 0; t < 3000; t++) {
            for (int k = 0; k < Q; k++)
                x[k] = t % 3 == 0 ? X[(t / 3 % N) * Q + k] : (t % 3 == 1 ? 4 : 40) * (gpm_rng_uniform(&r) - 0.5);
            int a = gpm_nearest_row(&nn, x), b = scan_nearest(X, N, Q, x);
            agree += a == b;
            far += fabs(x[0]) > 3;
            probes++;
        }
        assert_int_equal(agree, probes);
        assert_true(far > 500);
        gpm_nearest_destroy(&nn);
    }
    gpm_nearest_t nn;
    double bad[3] = {0, NAN, 0};
    assert_int_equal(gpm_nearest_init(&nn, bad, 1, 3), GPM_EUSAGE);
    assert_int_equal(gpm_nearest_init(&nn, X, 0, 3), GPM_EUSAGE);
}

/* ---- the known answer: a model of a 1-D cycle ---------------------------------------------- */

#define PERIOD 16
#define CYCLES 4

/* A fit-stage matrix model whose latent points run round the unit circle, PERIOD frames a turn,
 * and whose poses are y = (2 cos p, 2 sin p, cos 2p): a 1-D cycle, seen in 3 dims. */
static gpm_model_t *cycle_model(void)
{
    gpm_model_t *m = gpm_model_init();
    int N = PERIOD * CYCLES;
    assert_int_equal(gpm_mat_init(&m->X, N, 2), 0);
    assert_int_equal(gpm_mat_init(&m->Y, N, 3), 0);
    m->D = 3;
    m->W = calloc(3, sizeof(double));
    m->seq = calloc(1, sizeof *m->seq);
    assert_non_null(m->W);
    assert_non_null(m->seq);
    for (int d = 0; d < 3; d++) m->W[d] = 1;
    m->nseq = 1;
    m->seq[0].action = gpm_strdup("cycle");
    m->seq[0].nframes = N;
    for (int t = 0; t < N; t++) {
        double p = 2 * PI * t / PERIOD;
        GPM_AT(&m->X, t, 0) = cos(p);
        GPM_AT(&m->X, t, 1) = sin(p);
        GPM_AT(&m->Y, t, 0) = 2 * cos(p);
        GPM_AT(&m->Y, t, 1) = 2 * sin(p);
        GPM_AT(&m->Y, t, 2) = cos(2 * p);
    }
    m->theta[0] = 1, m->theta[1] = 1, m->theta[2] = 1e4;
    m->thetad[0] = 0.01, m->thetad[1] = 1, m->thetad[2] = 1, m->thetad[3] = 1e4;
    m->lambda = 1;
    assert_int_equal(gpm_model_check(m), 0);
    return m;
}

/* Track T frames of the cycle's own poses (from phase offset 0.3 of a frame, so no test pose is a
 * training pose) with noise sd; shuffled: the frames in a random order. RMS error returned. */
static double track_cycle(gpm_track_lik_t lik, int shuffled, unsigned long seed, double *err_copy, double diffusion)
{
    const int T = 48;
    const double sd = 0.1;
    gpm_model_t *m = cycle_model();
    gpm_track_opts_t o;
    gpm_track_opts_init(&o);
    o.likelihood = lik;
    o.noise_mm = sd; /* a matrix model's units */
    o.missing = 0;
    o.lik_sigma = sd;
    o.v = 0.5;
    o.particles = 128;
    o.diffusion = diffusion; /* 0: f_D's own noise, the paper's filter */
    gpm_tracker_t *t = NULL;
    assert_int_equal(gpm_tracker_init(m, &o, &t), 0);
    assert_int_equal(gpm_tracker_points(t), 3);
    gpm_mat_t rows = GPM_MAT_INIT, truth = GPM_MAT_INIT, obs = GPM_MAT_INIT;
    assert_int_equal(gpm_mat_init(&rows, T, 3), 0);
    int order[64];
    for (int f = 0; f < T; f++) order[f] = f;
    gpm_rng_t rng;
    gpm_rng_seed(&rng, gpm_track_seed(seed, "cycle"));
    if (shuffled)
        for (int f = T - 1; f > 0; f--) {
            int j = (int)(gpm_rng_uniform(&rng) * (f + 1));
            int tmp = order[f];
            order[f] = order[j];
            order[j] = tmp;
        }
    for (int f = 0; f < T; f++) {
        double p = 2 * PI * (order[f] + 0.3) / PERIOD;
        GPM_AT(&rows, f, 0) = 2 * cos(p);
        GPM_AT(&rows, f, 1) = 2 * sin(p);
        GPM_AT(&rows, f, 2) = cos(2 * p);
    }
    assert_int_equal(gpm_track_truth_rows(t, &rows, &truth), 0);
    unsigned char *mask = NULL;
    assert_int_equal(gpm_track_observe(t, &truth, &rng, &obs, &mask), 0);
    /* the observations are the truth plus noise of the stated size */
    double on = 0;
    for (int f = 0; f < T; f++)
        for (int k = 0; k < 3; k++) on += pow(GPM_AT(&obs, f, k) - GPM_AT(&truth, f, k), 2);
    on = sqrt(on / (3 * T));
    assert_true(on > 0.7 * sd && on < 1.3 * sd);
    gpm_track_result_t res;
    assert_int_equal(gpm_track_run(t, &obs, mask, &truth, &rng, &res), 0);
    assert_int_equal(res.nframes, T);
    double se = 0;
    for (int f = 0; f < T; f++) {
        se += res.err[f] * res.err[f];
        if (err_copy) err_copy[f] = res.err[f];
        assert_true(res.ess[f] >= 1 - 1e-9 && res.ess[f] <= o.particles + 1e-9);
    }
    gpm_track_result_destroy(&res);
    free(mask);
    gpm_mat_destroy(&rows);
    gpm_mat_destroy(&truth);
    gpm_mat_destroy(&obs);
    gpm_tracker_destroy(t);
    gpm_model_destroy(&m);
    return sqrt(se / T);
}

static void test_cycle_tracks(void **st)
{
    (void)st;
    for (int lik = 0; lik < 2; lik++) {
        double e = track_cycle((gpm_track_lik_t)lik, 0, 1, NULL, 0);
        double s = track_cycle((gpm_track_lik_t)lik, 1, 1, NULL, 0);
        double sd = track_cycle((gpm_track_lik_t)lik, 1, 1, NULL, 4);
        printf("    cycle, %s likelihood: RMS error %.4f in order, %.4f shuffled (noise 0.1 per dim); "
               "shuffled with --diffusion 4: %.4f\n", lik ? "direct" : "regress", e, s, sd);
        /* in order: below the observation noise itself, the prior filters it */
        assert_true(e < 0.1);
        /* shuffled: the dynamics cannot follow, the error is much larger */
        assert_true(s > 2 * e);
        /* extra process noise loosens the prior: the particles reach the shuffled phases */
        assert_true(sd < 0.75 * s);
    }
}

/* Two cycles of PERIOD frames in one model: A round the unit circle at the origin, B round one
 * 4 units (about 10 latent spacings) away, with poses 6 units apart. */
static gpm_model_t *two_cycle_model(void)
{
    gpm_model_t *m = gpm_model_init();
    int n1 = PERIOD * CYCLES, N = 2 * n1;
    assert_int_equal(gpm_mat_init(&m->X, N, 2), 0);
    assert_int_equal(gpm_mat_init(&m->Y, N, 3), 0);
    m->D = 3;
    m->W = calloc(3, sizeof(double));
    m->seq = calloc(2, sizeof *m->seq);
    assert_non_null(m->W);
    assert_non_null(m->seq);
    for (int d = 0; d < 3; d++) m->W[d] = 1;
    m->nseq = 2;
    for (int s = 0; s < 2; s++) {
        m->seq[s].action = gpm_strdup(s ? "b" : "a");
        m->seq[s].start = s * n1;
        m->seq[s].nframes = n1;
        for (int t = 0; t < n1; t++) {
            double p = 2 * PI * t / PERIOD;
            GPM_AT(&m->X, s * n1 + t, 0) = cos(p) + 4 * s;
            GPM_AT(&m->X, s * n1 + t, 1) = sin(p);
            GPM_AT(&m->Y, s * n1 + t, 0) = 2 * cos(p) + 6 * s;
            GPM_AT(&m->Y, s * n1 + t, 1) = 2 * sin(p);
            GPM_AT(&m->Y, s * n1 + t, 2) = cos(2 * p);
        }
    }
    m->theta[0] = 1, m->theta[1] = 1, m->theta[2] = 1e4;
    m->thetad[0] = 0.01, m->thetad[1] = 1, m->thetad[2] = 1, m->thetad[3] = 1e4;
    m->lambda = 1;
    assert_int_equal(gpm_model_check(m), 0);
    return m;
}

/* Track 48 frames, the first 24 on cycle A and (jump) the last 24 on cycle B from the same phase,
 * else all 48 on A, with noise 0.1 per dim; diffusion < 0: auto over lo..hi spacings. RMS error over
 * the frames from the 24th on (the jump and after); *diff_end: the proposal's RMS diffusion at the
 * last frame. */
static gpm_track_estimate_t two_estimate = GPM_TRACK_EST_LATENT; /* the estimate track_two asks for */
static int two_particles = 128;

static double track_two_range(int jump, double diffusion, double lo, double hi, double *diff_end)
{
    const int T = 48;
    gpm_model_t *m = two_cycle_model();
    gpm_track_opts_t o;
    gpm_track_opts_init(&o);
    o.noise_mm = 0.1;
    o.missing = 0;
    o.lik_sigma = 0.1;
    o.v = 0.5;
    o.particles = two_particles;
    o.estimate = two_estimate;
    o.diffusion_auto = diffusion < 0;
    o.diffusion = diffusion < 0 ? 0 : diffusion;
    o.diffusion_lo = lo;
    o.diffusion_hi = hi;
    gpm_tracker_t *t = NULL;
    assert_int_equal(gpm_tracker_init(m, &o, &t), 0);
    gpm_mat_t rows = GPM_MAT_INIT, truth = GPM_MAT_INIT, obs = GPM_MAT_INIT;
    assert_int_equal(gpm_mat_init(&rows, T, 3), 0);
    for (int f = 0; f < T; f++) {
        double p = 2 * PI * (f + 0.3) / PERIOD;
        GPM_AT(&rows, f, 0) = 2 * cos(p) + (jump && f >= T / 2 ? 6 : 0);
        GPM_AT(&rows, f, 1) = 2 * sin(p);
        GPM_AT(&rows, f, 2) = cos(2 * p);
    }
    gpm_rng_t rng;
    gpm_rng_seed(&rng, gpm_track_seed(3, "two"));
    assert_int_equal(gpm_track_truth_rows(t, &rows, &truth), 0);
    unsigned char *mask = NULL;
    assert_int_equal(gpm_track_observe(t, &truth, &rng, &obs, &mask), 0);
    gpm_track_result_t res;
    assert_int_equal(gpm_track_run(t, &obs, mask, &truth, &rng, &res), 0);
    double se = 0;
    for (int f = T / 2 - 1; f < T; f++) se += res.err[f] * res.err[f];
    if (diff_end) *diff_end = res.diff[T - 1];
    gpm_track_result_destroy(&res);
    free(mask);
    gpm_mat_destroy(&rows);
    gpm_mat_destroy(&truth);
    gpm_mat_destroy(&obs);
    gpm_tracker_destroy(t);
    gpm_model_destroy(&m);
    return sqrt(se / (T - T / 2 + 1));
}

static double track_two(int jump, double diffusion, double *diff_end)
{
    return track_two_range(jump, diffusion, 1, 4, diff_end);
}

/* --diffusion auto --diffusion-range K,K is one level: the fixed filter at K, draw for draw (it
 * once added no diffusion at all, the filter of --diffusion 0). */
static void test_auto_one_level(void **st)
{
    (void)st;
    double d_auto = 0, d_fixed = 0;
    double e_auto = track_two_range(1, -1, 2, 2, &d_auto), e_fixed = track_two(1, 2, &d_fixed), e_none = track_two(1, 0, NULL);
    printf("    two cycles, jump A -> B: --diffusion auto --diffusion-range 2,2 %.4f, --diffusion 2 %.4f, 0 %.4f\n",
           e_auto, e_fixed, e_none);
    assert_true(e_auto == e_fixed);
    assert_true(d_auto == 2 && d_fixed == 2);
    assert_true(e_auto != e_none);
}

/* --estimate pose: the weighted mean of the particles' f_O poses. Right after the jump between the
 * two cycles the particles are split between them, and f_O of their latent mean (a point between
 * the cycles, far from both) is no pose of either: the pose mean is closer, and nowhere worse.
 * With one particle both estimates are f_O of that particle, to the bit. */
static void test_estimate_pose(void **st)
{
    (void)st;
    double e[2][2][3];
    const double dif[3] = {1, 4, -1};
    for (int est = 0; est < 2; est++)
        for (int jump = 0; jump < 2; jump++)
            for (int k = 0; k < 3; k++) {
                two_estimate = est ? GPM_TRACK_EST_POSE : GPM_TRACK_EST_LATENT;
                e[est][jump][k] = track_two(jump, dif[k], NULL);
            }
    for (int jump = 0; jump < 2; jump++)
        for (int k = 0; k < 3; k++) {
            printf("    two cycles, %s, diffusion %g: --estimate latent %.4f, pose %.4f\n", jump ? "jump" : "smooth",
                   dif[k], e[0][jump][k], e[1][jump][k]);
            assert_true(e[1][jump][k] <= 1.02 * e[0][jump][k]);
        }
    assert_true(e[1][1][1] < 0.7 * e[0][1][1]);
    /* the default, auto, is the pose estimate with the direct likelihood (track_two's), to the bit;
     * with the regress likelihood it is the latent one (test_cycle_tracks fails with pose: 0.12) */
    two_estimate = GPM_TRACK_EST_AUTO;
    assert_true(track_two(1, 4, NULL) == e[1][1][1]);
    two_particles = 1;
    two_estimate = GPM_TRACK_EST_POSE;
    double one_pose = track_two(1, 4, NULL);
    two_estimate = GPM_TRACK_EST_LATENT;
    double one_latent = track_two(1, 4, NULL);
    two_particles = 128;
    assert_true(one_pose == one_latent);
}

static void test_auto_diffusion(void **st)
{
    (void)st;
    double dj_a, ds_a;
    double jump_a = track_two(1, -1, &dj_a), jump_1 = track_two(1, 1, NULL), jump_4 = track_two(1, 4, NULL);
    double smooth_a = track_two(0, -1, &ds_a), smooth_1 = track_two(0, 1, NULL), smooth_4 = track_two(0, 4, NULL);
    printf("    two cycles, RMS error from the 24th frame on: jump A -> B: auto %.4f, --diffusion 1 %.4f, 4 %.4f; "
           "smooth A: auto %.4f, 1 %.4f, 4 %.4f; auto's diffusion at the end %.2f (smooth) %.2f (jump)\n",
           jump_a, jump_1, jump_4, smooth_a, smooth_1, smooth_4, ds_a, dj_a);
    /* a jump of 10 spacings: the small fixed diffusion takes frames to get there, auto's wide
     * level catches it */
    assert_true(jump_a < 0.7 * jump_1);
    /* a smooth cycle: auto leans on the prior, no worse than the small fixed diffusion and
     * better than the wide one */
    assert_true(smooth_a < 1.15 * smooth_1);
    assert_true(smooth_a < smooth_4);
}

static void test_cycle_seeded(void **st)
{
    (void)st;
    double a[64], b[64], c[64];
    track_cycle(GPM_TRACK_DIRECT, 0, 5, a, 4);
    track_cycle(GPM_TRACK_DIRECT, 0, 5, b, 4);
    track_cycle(GPM_TRACK_DIRECT, 0, 6, c, 4);
    assert_memory_equal(a, b, 48 * sizeof(double));
    assert_true(memcmp(a, c, 48 * sizeof(double)) != 0);
}

/* ---- a skeleton model: joints, the camera, 3d and 2d tracking of its own clip --------------- */

static void test_pose_positions(void **st)
{
    (void)st;
    gpm_clip_t *clip = fx_synth(GPM_SYNTH_WALK, 1.0, 3);
    gpm_layout_t L;
    gpm_mat_t R = GPM_MAT_INIT;
    assert_int_equal(gpm_layout_build((const gpm_clip_t *const *)&clip, 1, 1e-6, &L), 0);
    assert_int_equal(gpm_feature_encode(&L, clip, &R, NULL), 0);
    gpm_feature_ws_t ws;
    assert_int_equal(gpm_feature_ws_init(&ws, &L, clip->skel), 0);
    int nj = clip->skel->njoints;
    double *pos = malloc((size_t)nj * 3 * sizeof *pos), *ref = malloc((size_t)nj * 3 * sizeof *ref);
    double *row = malloc((size_t)R.cols * sizeof *row);
    gpm_seq_start_t at0 = {{0, 0, 0}, 0};
    for (int f = 0; f < R.rows; f += 7) {
        gpm_clip_t *one = NULL;
        assert_int_equal(gpm_feature_decode(&L, clip->skel, &R, f, 1, &at0, &one), 0);
        gpm_skeleton_fk(one->skel, one->data, ref, NULL);
        for (int d = 0; d < R.cols; d++) row[d] = GPM_AT(&R, f, d);
        gpm_feature_pose_positions(&L, clip->skel, row, 0, &ws, pos);
        for (int k = 0; k < 3 * nj; k++) assert_true(fabs(pos[k] - ref[k]) < 1e-9);
        gpm_clip_destroy(one);
    }
    free(pos);
    free(ref);
    free(row);
    gpm_feature_ws_destroy(&ws);
    gpm_mat_destroy(&R);
    gpm_layout_destroy(&L);
    gpm_clip_destroy(clip);
}

static void test_camera(void **st)
{
    (void)st;
    gpm_clip_t *clip = fx_synth(GPM_SYNTH_WALK, 1.0, 3);
    const char *act[1] = {"walk"};
    gpm_model_t *m = fx_model_from_clips(&clip, 1, act);
    gpm_track_opts_t o;
    gpm_track_opts_init(&o);
    o.features = GPM_TRACK_2D;
    o.pixel_noise = 0;
    o.cam_azimuth = 0;
    gpm_tracker_t *t = NULL;
    assert_int_equal(gpm_tracker_init(m, &o, &t), 0);
    int P = gpm_tracker_points(t), up = m->skel->up, fw = (up + 1) % 3, lat = (up + 2) % 3;
    double um = m->skel->unit_m;
    assert_int_equal(gpm_tracker_obs_dim(t), 2);
    gpm_mat_t truth = GPM_MAT_INIT, obs = GPM_MAT_INIT;
    assert_int_equal(gpm_mat_init(&truth, 1, 3 * P), 0);
    /* joint 0 at the look-at point, 1 a metre above it, 2 a metre to the figure's lateral side */
    GPM_AT(&truth, 0, 3 * 0 + up) = 1.0 / um;
    GPM_AT(&truth, 0, 3 * 1 + up) = 2.0 / um;
    GPM_AT(&truth, 0, 3 * 2 + up) = 1.0 / um;
    GPM_AT(&truth, 0, 3 * 2 + lat) = 1.0 / um;
    (void)fw;
    unsigned char *mask = NULL;
    gpm_rng_t rng;
    gpm_rng_seed(&rng, gpm_track_seed(1, NULL));
    assert_int_equal(gpm_track_observe(t, &truth, &rng, &obs, &mask), 0);
    assert_true(fabs(GPM_AT(&obs, 0, 0)) < 1e-9 && fabs(GPM_AT(&obs, 0, 1)) < 1e-9);
    /* a metre up at 4 m: focal / 4 pixels up the image (image y points down) */
    assert_true(fabs(GPM_AT(&obs, 0, 2)) < 1e-9 && fabs(GPM_AT(&obs, 0, 3) + 250.0) < 1e-6);
    assert_true(fabs(fabs(GPM_AT(&obs, 0, 4)) - 250.0) < 1e-6 && fabs(GPM_AT(&obs, 0, 5)) < 1e-9);
    for (int j = 0; j < P; j++) assert_int_equal(mask[j], 1);
    free(mask);
    gpm_mat_destroy(&truth);
    gpm_mat_destroy(&obs);
    gpm_tracker_destroy(t);
    gpm_model_destroy(&m);
    gpm_clip_destroy(clip);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return (x > y) - (x < y);
}

/* The fixture's walk model (its latent points one turn of a circle) tracks its own clip, in mm. */
static double track_walk(gpm_track_features_t feat, int shuffled)
{
    gpm_clip_t *clip = fx_synth(GPM_SYNTH_WALK, 2.0, 3);
    const char *act[1] = {"walk"};
    gpm_model_t *m = fx_model_from_clips(&clip, 1, act);
    m->theta[2] = m->thetad[3] = 1e4;
    /* half a turn, not the fixture's whole one: the clip holds about two gait cycles, and a closed
     * circle would put the same pose at opposite points, whose mean is no pose at all */
    for (int r = 0; r < m->X.rows; r++) {
        GPM_AT(&m->X, r, 0) = cos(PI * r / m->X.rows);
        GPM_AT(&m->X, r, 1) = sin(PI * r / m->X.rows);
    }
    m->theta[0] = m->thetad[1] = 20; /* two gait cycles along an arc of length pi */
    gpm_track_opts_t o;
    gpm_track_opts_init(&o);
    o.features = feat;
    o.likelihood = GPM_TRACK_DIRECT;
    o.particles = 64;
    o.diffusion = 0;
    o.lik_sigma = 10; /* the observation noise is 20 mm a coordinate, the residual's mean ~35 mm */
    gpm_tracker_t *t = NULL;
    assert_int_equal(gpm_tracker_init(m, &o, &t), 0);
    gpm_mat_t truth = GPM_MAT_INIT, obs = GPM_MAT_INIT;
    assert_int_equal(gpm_track_truth_clip(t, clip, &truth), 0);
    assert_int_equal(truth.rows, clip->nframes);
    gpm_rng_t rng;
    gpm_rng_seed(&rng, gpm_track_seed(2, "walk"));
    if (shuffled) /* reverse the frames: each pose is still a training pose, the motion is not */
        for (int f = 0; f < truth.rows / 2; f++)
            for (int k = 0; k < truth.cols; k++) {
                double v = GPM_AT(&truth, f, k);
                GPM_AT(&truth, f, k) = GPM_AT(&truth, truth.rows - 1 - f, k);
                GPM_AT(&truth, truth.rows - 1 - f, k) = v;
            }
    unsigned char *mask = NULL;
    assert_int_equal(gpm_track_observe(t, &truth, &rng, &obs, &mask), 0);
    gpm_track_result_t res;
    assert_int_equal(gpm_track_run(t, &obs, mask, &truth, &rng, &res), 0);
    /* the median: the clip's two gait cycles share their poses, so the filter may lock on to the
     * other cycle's point of the arc and lose a few frames where that one ends */
    double *e = malloc((size_t)res.nframes * sizeof *e);
    int n = res.nframes;
    memcpy(e, res.err, (size_t)n * sizeof *e);
    qsort(e, (size_t)n, sizeof *e, cmp_double);
    double med = e[n / 2];
    free(e);
    gpm_track_result_destroy(&res);
    free(mask);
    gpm_mat_destroy(&truth);
    gpm_mat_destroy(&obs);
    gpm_tracker_destroy(t);
    gpm_model_destroy(&m);
    gpm_clip_destroy(clip);
    return med;
}

static void test_walk_tracks(void **st)
{
    (void)st;
    double e3 = track_walk(GPM_TRACK_3D, 0), e2 = track_walk(GPM_TRACK_2D, 0);
    double r3 = track_walk(GPM_TRACK_3D, 1);
    printf("    synth walk, direct likelihood: median error %.1f mm (3d), %.1f mm (2d); reversed %.1f mm (3d)\n", e3, e2, r3);
    assert_true(e3 < 10.0); /* under the observation noise, 20 mm a coordinate */
    assert_true(e2 < 15.0);
    assert_true(r3 > 2 * e3);
}

/* ---- annotations, transitions, disjointness ------------------------------------------------- */

static const char ann_text[] =
    "subject\ttrial\tphase\tfirst_frame\tlast_frame\n"
    "# a comment\n"
    "16\t16_09\tidle\t1\t188\n"
    "16\t16_09\tjump_takeoff\t189\t303\n"
    "16\t16_09\tjump_flight\t304\t352\n"
    "16\t16_09\tjump_landing\t353\t387\n"
    "16\t16_09\tstep\t388\t496\n";

static void test_annotations(void **st)
{
    (void)st;
    gpm_annotations_t *a = NULL;
    assert_int_equal(gpm_annotations_parse("a.tsv", ann_text, strlen(ann_text), &a), 0);
    assert_int_equal(a->n, 5);
    assert_string_equal(a->ph[1].phase, "jump_takeoff");
    assert_int_equal(a->ph[1].first, 189);
    gpm_annotations_destroy(a);
    const char *bad[][2] = {
        {"trial\tsubject\tphase\tfirst_frame\tlast_frame\n", "a.tsv:1: expected the header column 'subject'"},
        {"subject\ttrial\tphase\tfirst_frame\tlast_frame\n16\t16_09\tidle\t1\n", "a.tsv:2: expected 5 columns"},
        {"subject\ttrial\tphase\tfirst_frame\tlast_frame\n16\t16_09\tidle\t0\t4\n", "a.tsv:2: expected first_frame as a frame number"},
        {"subject\ttrial\tphase\tfirst_frame\tlast_frame\n16\t16_09\tidle\t5\t4\n", "a.tsv:2: expected last_frame >= first_frame"},
        {"subject\ttrial\tphase\tfirst_frame\tlast_frame\n16\t16_09\tidle\t1\t9\n16\t16_09\tjump\t9\t20\n",
         "a.tsv:3: expected trial 16_09's phases in frame order"},
        {"# nothing\n", "a.tsv:2: expected the header line"},
    };
    for (size_t i = 0; i < sizeof bad / sizeof bad[0]; i++) {
        a = NULL;
        assert_int_equal(gpm_annotations_parse("a.tsv", bad[i][0], strlen(bad[i][0]), &a), GPM_EDATA);
        assert_null(a);
        if (!strstr(gpm_last_error(), bad[i][1])) fail_msg("message '%s' lacks '%s'", gpm_last_error(), bad[i][1]);
    }
    char tn[64];
    assert_int_equal(gpm_annotations_trial_of("../mocap/cmu/16/16_06.amc.gz", tn, sizeof tn), 0);
    assert_string_equal(tn, "16_06");
}

/* A tracker whose model knows the actions idle and jump (the cycle model, relabelled). */
static void test_changes(void **st)
{
    (void)st;
    gpm_model_t *m = cycle_model();
    /* two sequences: idle then jump */
    gpm_model_seq_t *s = realloc(m->seq, 2 * sizeof *s);
    assert_non_null(s);
    m->seq = s;
    m->nseq = 2;
    m->seq[0].nframes = 32;
    free(m->seq[0].action);
    m->seq[0].action = gpm_strdup("idle");
    m->seq[0].source = gpm_strdup("cmu/16/16_01.amc");
    m->seq[0].first = 1, m->seq[0].last = 51;
    m->seq[1] = (gpm_model_seq_t){gpm_strdup("jump"), gpm_strdup("cmu/16/16_01.amc"), 52, 227, 32, 32, {{0, 0, 0}, 0}, 0};
    assert_int_equal(gpm_model_check(m), 0);
    gpm_track_opts_t o;
    gpm_track_opts_init(&o);
    gpm_tracker_t *t = NULL;
    assert_int_equal(gpm_tracker_init(m, &o, &t), 0);
    assert_int_equal(gpm_tracker_phase_action(t, "jump_takeoff"), 1);
    assert_int_equal(gpm_tracker_phase_action(t, "idle"), 0);
    assert_int_equal(gpm_tracker_phase_action(t, "step"), -1);
    assert_int_equal(gpm_tracker_phase_action(t, "walk_backward"), -1);

    gpm_annotations_t *a = NULL;
    assert_int_equal(gpm_annotations_parse("a.tsv", ann_text, strlen(ann_text), &a), 0);
    gpm_track_change_t *c = NULL;
    int n = 0;
    /* the whole trial at 120 Hz: 4 changes, 1 counts (idle -> jump); take-off -> flight is inside the
     * jump, landing -> step goes to an action the model does not know */
    assert_int_equal(gpm_track_changes(t, a, "16_09", 1, 0, 120, &c, &n), 0);
    assert_int_equal(n, 4);
    assert_int_equal(c[0].frame, 189);
    assert_true(fabs(c[0].time - 188 / 120.0) < 1e-12);
    assert_int_equal(c[0].from, 0);
    assert_int_equal(c[0].to, 1);
    assert_int_equal(c[1].from, 1);
    assert_int_equal(c[1].to, 1);
    assert_int_equal(c[3].to, -1);
    double t0 = c[0].time;
    assert_true(gpm_track_near_change(c, n, 0.5, t0 + 0.5));
    assert_true(gpm_track_near_change(c, n, 0.5, t0 - 0.49));
    assert_false(gpm_track_near_change(c, n, 0.5, t0 + 0.51));
    assert_false(gpm_track_near_change(c, n, 0.5, c[3].time)); /* not a counted change */
    gpm_track_frame_t fr[130];
    gpm_track_frames(t, a, "16_09", 1, 120, 1 / 30.0, 124, c, n, 0.5, fr);
    assert_int_equal(fr[0].src, 1);
    assert_int_equal(fr[47].src, 189);
    assert_string_equal(fr[47].phase, "jump_takeoff");
    assert_int_equal(fr[47].act, 1);
    assert_int_equal(fr[46].act, 0);
    assert_int_equal(fr[123].act, -1);
    int near = 0;
    for (int f = 0; f < 124; f++) near += fr[f].near;
    assert_int_equal(near, 31); /* 15 frames either side at 30 Hz, and the change itself */
    free(c);
    /* a clip from frame 300: only the changes after it */
    assert_int_equal(gpm_track_changes(t, a, "16_09", 300, 380, 120, &c, &n), 0);
    assert_int_equal(n, 2);
    assert_int_equal(c[0].frame, 304);
    free(c);
    assert_int_equal(gpm_track_changes(t, a, "16_77", 1, 0, 120, &c, &n), GPM_EDATA);

    /* test frames must not be training frames */
    assert_int_equal(gpm_track_check_disjoint(m, "x/16_01.amc", 228, 322), 0);
    assert_int_equal(gpm_track_check_disjoint(m, "x/16_02.amc", 1, 0), 0);
    assert_int_equal(gpm_track_check_disjoint(m, "y/16_01.amc", 200, 300), GPM_EUSAGE);
    assert_non_null(strstr(gpm_last_error(), "test frames 200-227"));
    assert_int_equal(gpm_track_check_disjoint(m, "16_01.amc.gz", 1, 0), GPM_EUSAGE);
    gpm_annotations_destroy(a);
    gpm_tracker_destroy(t);
    gpm_model_destroy(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_normalise),     cmocka_unit_test(test_systematic),   cmocka_unit_test(test_rng),
        cmocka_unit_test(test_cycle_tracks),  cmocka_unit_test(test_cycle_seeded), cmocka_unit_test(test_pose_positions),
        cmocka_unit_test(test_camera),        cmocka_unit_test(test_walk_tracks),  cmocka_unit_test(test_annotations),
        cmocka_unit_test(test_changes),       cmocka_unit_test(test_mixture),      cmocka_unit_test(test_auto_diffusion),
        cmocka_unit_test(test_auto_one_level), cmocka_unit_test(test_nearest),
        cmocka_unit_test(test_estimate_pose),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
