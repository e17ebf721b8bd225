/* test_constrain: the topologically-constrained refit brings the end-point pairs together while
 * each action's reconstruction error stays small and its one-step prediction error grows by a
 * bounded factor (the bounds and the measured figures: test_constrain_criterion). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "constrain.h"
#include "particles.h"
#include "gp.h"
#include "kernel.h"
#include "pipeline.h"
#include "prior.h"
#include "synth.h"
#include "fixture.h"

/* End points from eq. (1) on the fitted model, without the endpoints stage. */
static void add_endpoints(gpm_model_t *m)
{
    gpm_prior_t *p = NULL;
    assert_int_equal(gpm_prior_init(m, GPM_PRIOR_FIT, &p), 0);
    gpm_mat_t V = GPM_MAT_INIT;
    assert_int_equal(gpm_gp_predict(gpm_prior_gp_step(p), &m->X, &V, NULL), 0);
    for (int i = 0; i < V.rows; i++)
        for (int k = 0; k < V.cols; k++) GPM_AT(&V, i, k) -= GPM_AT(&m->X, i, k);
    int action[1024], begin[8];
    begin[m->nseq] = m->X.rows;
    for (int s = 0; s < m->nseq; s++) {
        begin[s] = m->seq[s].start;
        for (int t = 0; t < m->seq[s].nframes; t++) action[m->seq[s].start + t] = s;
    }
    gpm_endpoints_opts_t eo;
    gpm_endpoints_opts_init(&eo);
    eo.max_per_pair = 2;
    gpm_endpoint_t *ep = NULL;
    size_t n = 0;
    assert_int_equal(gpm_endpoints_find(&m->X, &V, action, begin, m->nseq, &eo, &ep, &n), 0);
    assert_true(n > 0);
    m->endpoints = calloc(n, sizeof *m->endpoints);
    for (size_t e = 0; e < n; e++) {
        int a = action[ep[e].frame_i], b = action[ep[e].frame_j];
        m->endpoints[e] = (gpm_model_endpoint_t){a, ep[e].frame_i - m->seq[a].start, b, ep[e].frame_j - m->seq[b].start, ep[e].cost};
    }
    m->nendpoints = (int)n;
    m->stage = GPM_STAGE_ENDPOINTS;
    free(ep);
    gpm_mat_destroy(&V);
    gpm_prior_destroy(p);
}

/* The criterion's arithmetic on a model whose distances are known: poses 0, 1, 2, 3, 4, 10 (median
 * pose NN spacing 1, the pair (4, 5) 6 spacings apart) and latent points twice as spread, the
 * pair's partner at a chosen distance. */
static void test_criterion_code(void **state)
{
    (void)state;
    gpm_model_t *m = gpm_model_init();
    assert_non_null(m);
    assert_int_equal(gpm_mat_init(&m->Y, 6, 1), 0);
    assert_int_equal(gpm_mat_init(&m->X, 6, 1), 0);
    for (int i = 0; i < 5; i++) {
        GPM_AT(&m->Y, i, 0) = i;
        GPM_AT(&m->X, i, 0) = 2 * i;
    }
    GPM_AT(&m->Y, 5, 0) = 10;
    const int pairs[1][2] = {{4, 5}};
    gpm_constrain_figures_t before, after;
    memset(&before, 0, sizeof before);
    before.nactions = after.nactions = 2;
    before.recon[0] = before.recon[1] = before.onestep[0] = before.onestep[1] = 1.0;
    before.recon_loo[0] = before.recon_loo[1] = before.onestep_loo[0] = before.onestep_loo[1] = 2.0;
    after = before;
    after.recon_loo[1] = 5.0; /* held out: reported, not judged */
    gpm_constrain_criterion_t c;
    /* the partner one latent spacing away: (2 / 2) / (6 / 1) = 1/6 <= 1/3 */
    GPM_AT(&m->X, 5, 0) = 10;
    assert_int_equal(gpm_constrain_criterion(m, 1, pairs, &before, &after, &c), 0);
    assert_true(fabs(c.pair_ratio_max - 1.0 / 6) < 1e-12);
    assert_true(c.recon_growth_max == 1.0 && c.onestep_growth_max == 1.0);
    assert_true(c.recon_loo_growth_max == 2.5 && c.onestep_loo_growth_max == 1.0);
    assert_true(c.met);
    /* three spacings away: (6 / 2) / 6 = 1/2 > 1/3 */
    GPM_AT(&m->X, 5, 0) = 14;
    assert_int_equal(gpm_constrain_criterion(m, 1, pairs, &before, &after, &c), 0);
    assert_true(fabs(c.pair_ratio_max - 0.5) < 1e-12);
    assert_false(c.met);
    /* close enough again, but one action's one-step error grows by 25% (20% is the bound); the
     * worst action decides */
    GPM_AT(&m->X, 5, 0) = 10;
    after.onestep[1] = 1.25;
    after.recon[0] = 1.2;
    assert_int_equal(gpm_constrain_criterion(m, 1, pairs, &before, &after, &c), 0);
    assert_true(fabs(c.onestep_growth_max - 1.25) < 1e-12 && fabs(c.recon_growth_max - 1.2) < 1e-12);
    assert_false(c.met);
    after.onestep[1] = 1.2;
    assert_int_equal(gpm_constrain_criterion(m, 1, pairs, &before, &after, &c), 0);
    assert_true(c.met);
    /* a pair of identical poses must meet at one latent point */
    GPM_AT(&m->Y, 5, 0) = 4;
    assert_int_equal(gpm_constrain_criterion(m, 1, pairs, &before, &after, &c), 0);
    assert_true(isinf(c.pair_ratio_max) && !c.met);
    after.nactions = 1;
    assert_int_equal(gpm_constrain_criterion(m, 1, pairs, &before, &after, &c), GPM_EUSAGE);
    gpm_model_destroy(&m);
}

/* Loops (end points from a sequence back into itself) add no constraint pair. */
static void test_constrain_pairs_skip_loops(void **state)
{
    (void)state;
    gpm_clip_t *clips[2] = {fx_synth(GPM_SYNTH_WALK, 2, 1), fx_synth(GPM_SYNTH_JOG, 2, 2)};
    const char *actions[2] = {"walk", "jog"};
    gpm_model_t *m = fx_model_from_clips(clips, 2, actions);
    m->endpoints = calloc(3, sizeof *m->endpoints);
    m->endpoints[0] = (gpm_model_endpoint_t){0, 10, 1, 20, 1};
    m->endpoints[1] = (gpm_model_endpoint_t){0, 50, 0, 5, 1};
    m->endpoints[2] = (gpm_model_endpoint_t){1, 40, 1, 2, 1};
    m->nendpoints = 3;
    int (*pairs)[2] = NULL, np = 0;
    assert_int_equal(gpm_constrain_pairs(m, &pairs, &np), 0);
    assert_int_equal(np, 1);
    assert_int_equal(pairs[0][0], 10);
    assert_int_equal(pairs[0][1], m->seq[1].start + 20);
    free(pairs);
    gpm_model_destroy(&m);
    gpm_clip_destroy(clips[0]);
    gpm_clip_destroy(clips[1]);
}

static void test_constrain_criterion(void **state)
{
    (void)state;
    gpm_clip_t *clips[2] = {fx_synth(GPM_SYNTH_WALK, 3, 1), fx_synth(GPM_SYNTH_JOG, 3, 2)};
    const char *actions[2] = {"walk", "jog"};
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.iters = 100;
    /* the synth clips need a stronger pull than the default (tuned on CMU 09, see test_simulate) */
    o.constrain_weight = 1e4;
    gpm_model_t *m = NULL;
    assert_int_equal(gpm_stage_fit_clips((const gpm_clip_t *const *)clips, actions, 2, &o, &m), 0);
    add_endpoints(m);
    int (*pairs)[2] = NULL, np = 0;
    assert_int_equal(gpm_constrain_pairs(m, &pairs, &np), 0);
    gpm_constrain_figures_t before, after;
    assert_int_equal(gpm_constrain_figures(m, np, (const int (*)[2])pairs, &before), 0);
    /* the baseline: the same refit without constraints */
    {
        gpm_model_t *b = fx_model_copy(m);
        free(b->endpoints);
        b->endpoints = NULL;
        b->nendpoints = 0;
        assert_int_equal(gpm_stage_constrain(b, &o), 0);
        assert_int_equal(gpm_constrain_figures(b, np, (const int (*)[2])pairs, &before), 0);
        gpm_model_destroy(&b);
    }
    assert_int_equal(gpm_stage_constrain(m, &o), 0);
    assert_int_equal(m->stage, GPM_STAGE_CONSTRAINED);
    assert_int_equal(m->nconstraints, np);
    assert_int_equal(gpm_constrain_figures(m, np, (const int (*)[2])pairs, &after), 0);
    printf("    pairs %d: max distance %.4g -> %.4g (median NN spacing %.4g -> %.4g)\n", np, before.pair_max,
           after.pair_max, before.nn_median, after.nn_median);
    for (int a = 0; a < after.nactions; a++)
        printf("    %s: reconstruction %.4g -> %.4g (held out %.4g -> %.4g), one-step %.4g -> %.4g (held out %.4g -> "
               "%.4g)\n", after.labels[a], before.recon[a], after.recon[a], before.recon_loo[a], after.recon_loo[a],
               before.onestep[a], after.onestep[a], before.onestep_loo[a], after.onestep_loo[a]);
    /* What the prior achieves on the synth set with the default (fixed-hyperparameter) objective
     * (README: the constrained refit): the pairs come at least 5x closer (measured 6.7x) and every
     * error, in sample and held out, stays within +20% of the unconstrained refit's (measured:
     * reconstruction x0.37-0.88, one-step x0.46 walk, x1.10-1.12 jog). The held hyperparameters
     * keep the latent scale, so the pull cannot shrink the space or collapse the dynamics' noise
     * precision as it did with the reference objective (one-step x2.4-2.8 there). */
    assert_int_equal(after.nactions, 2);
    printf("    pairs %.2fx closer; one-step x%.2f / x%.2f (walk, held out), x%.2f / x%.2f (jog)\n",
           before.pair_max / after.pair_max, after.onestep[0] / before.onestep[0], after.onestep_loo[0] / before.onestep_loo[0],
           after.onestep[1] / before.onestep[1], after.onestep_loo[1] / before.onestep_loo[1]);
    assert_true(after.pair_max < before.pair_max / 5);
    for (int a = 0; a < after.nactions; a++) {
        assert_true(after.recon[a] <= 1.2 * before.recon[a]);
        assert_true(after.recon_loo[a] <= 1.2 * before.recon_loo[a]);
        assert_true(after.onestep[a] <= 1.2 * before.onestep[a]);
        assert_true(after.onestep_loo[a] <= 1.2 * before.onestep_loo[a]);
    }
    free(pairs);
    gpm_model_destroy(&m);
    gpm_clip_destroy(clips[0]);
    gpm_clip_destroy(clips[1]);
}

/* The figures against a direct computation: GPs built with gpm_gp on the model's X and
 * hyperparameters, predicting every training row (in-sample) and every row from a GP without it
 * (held out, the brute-force leave-one-out the closed form replaces). */
static void test_figures_direct(void **state)
{
    (void)state;
    gpm_clip_t *clips[2] = {fx_synth(GPM_SYNTH_WALK, 1.2, 1), fx_synth(GPM_SYNTH_JOG, 1.2, 2)};
    const char *actions[2] = {"walk", "jog"};
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.iters = 40;
    gpm_model_t *m = NULL;
    assert_int_equal(gpm_stage_fit_clips((const gpm_clip_t *const *)clips, actions, 2, &o, &m), 0);
    const int pair[1][2] = {{3, m->seq[1].start + 5}};
    gpm_constrain_figures_t f;
    assert_int_equal(gpm_constrain_figures(m, 1, pair, &f), 0);
    assert_int_equal(f.nactions, 2);
    assert_string_equal(f.labels[0], "walk");
    assert_string_equal(f.labels[1], "jog");

    int N = m->X.rows, D = m->Y.cols, q = m->X.cols;
    double mean[512];
    assert_true(D <= 512);
    gpm_model_pose_mean(&m->Y, mean);
    gpm_mat_t Yc = GPM_MAT_INIT;
    assert_int_equal(gpm_mat_dup(&Yc, &m->Y), 0);
    for (int c = 0; c < D; c++)
        for (int i = 0; i < N; i++) GPM_AT(&Yc, i, c) -= mean[c];
    gpm_kernel_t ko = {GPM_KERNEL_RBF, {m->theta[0], m->theta[1], m->theta[2], 0}};
    double fit[2] = {0}, loo[2] = {0}, var[2] = {0};
    gpm_gp_t *gp = NULL;
    gpm_mat_t P = GPM_MAT_INIT;
    assert_int_equal(gpm_gp_init(&gp, &ko, &m->X, &Yc), 0);
    assert_int_equal(gpm_gp_predict(gp, &m->X, &P, NULL), 0);
    gpm_gp_destroy(gp);
    for (int i = 0; i < N; i++) {
        int a = i >= m->seq[1].start;
        for (int c = 0; c < D; c++) {
            double e = GPM_AT(&P, i, c) - GPM_AT(&Yc, i, c);
            fit[a] += e * e;
            var[a] += GPM_AT(&Yc, i, c) * GPM_AT(&Yc, i, c);
        }
        /* held out: condition on every other row */
        gpm_mat_t Xo = GPM_MAT_INIT, To = GPM_MAT_INIT, P1 = GPM_MAT_INIT, x1 = GPM_MAT_INIT;
        assert_int_equal(gpm_mat_init(&Xo, N - 1, q), 0);
        assert_int_equal(gpm_mat_init(&To, N - 1, D), 0);
        assert_int_equal(gpm_mat_init(&x1, 1, q), 0);
        for (int r = 0, k = 0; r < N; r++) {
            if (r == i) continue;
            for (int c = 0; c < q; c++) GPM_AT(&Xo, k, c) = GPM_AT(&m->X, r, c);
            for (int c = 0; c < D; c++) GPM_AT(&To, k, c) = GPM_AT(&Yc, r, c);
            k++;
        }
        for (int c = 0; c < q; c++) GPM_AT(&x1, 0, c) = GPM_AT(&m->X, i, c);
        assert_int_equal(gpm_gp_init(&gp, &ko, &Xo, &To), 0);
        assert_int_equal(gpm_gp_predict(gp, &x1, &P1, NULL), 0);
        for (int c = 0; c < D; c++) {
            double e = GPM_AT(&P1, 0, c) - GPM_AT(&Yc, i, c);
            loo[a] += e * e;
        }
        gpm_gp_destroy(gp);
        gpm_mat_destroy(&Xo);
        gpm_mat_destroy(&To);
        gpm_mat_destroy(&P1);
        gpm_mat_destroy(&x1);
    }
    for (int a = 0; a < 2; a++) {
        printf("    %s: reconstruction %.6g (direct %.6g), held out %.6g (direct %.6g)\n", f.labels[a], f.recon[a],
               fit[a] / var[a], f.recon_loo[a], loo[a] / var[a]);
        assert_true(fabs(f.recon[a] - fit[a] / var[a]) <= 1e-6 * (fit[a] / var[a]) + 1e-12);
        assert_true(fabs(f.recon_loo[a] - loo[a] / var[a]) <= 1e-6 * (loo[a] / var[a]));
        assert_true(f.recon_loo[a] > f.recon[a]); /* held out is the harder test */
    }
    double d = 0;
    for (int c = 0; c < q; c++) d += (GPM_AT(&m->X, pair[0][0], c) - GPM_AT(&m->X, pair[0][1], c)) * (GPM_AT(&m->X, pair[0][0], c) - GPM_AT(&m->X, pair[0][1], c));
    assert_true(fabs(f.pair_max - sqrt(d)) < 1e-12 * (1 + sqrt(d)));
    gpm_mat_destroy(&P);
    gpm_mat_destroy(&Yc);
    gpm_model_destroy(&m);
    gpm_clip_destroy(clips[0]);
    gpm_clip_destroy(clips[1]);
}

/* A model of three actions for (c)'s arithmetic: walk rows 0-9, jump 10-19, run 20-29. */
static gpm_model_t *three_actions(void)
{
    gpm_model_t *m = gpm_model_init();
    assert_non_null(m);
    const char *names[3] = {"walk", "jump", "run"};
    m->nseq = 3;
    m->seq = calloc(3, sizeof *m->seq);
    assert_non_null(m->seq);
    for (int s = 0; s < 3; s++) {
        m->seq[s].action = strdup(names[s]);
        m->seq[s].start = 10 * s;
        m->seq[s].nframes = 10;
        m->seq[s].first = 1;
        m->seq[s].last = 10;
    }
    assert_int_equal(gpm_mat_init(&m->X, 30, 3), 0);
    assert_int_equal(gpm_mat_init(&m->Y, 30, 2), 0);
    return m;
}

static void set_reach(gpm_particles_result_t *r, double wj, double jw, double wr, double rw)
{
    memset(r, 0, sizeof *r);
    r->nactions = 3;
    r->reached[0][1] = wj;
    r->reached[1][0] = jw;
    r->reached[0][2] = wr;
    r->reached[2][0] = rw;
}

/* (c) on constructed particle results: one figure per joined pair of actions, the mean of its two
 * directions, strictly higher than the fit's; pairs of actions no constraint joins do not count. */
static void test_reach_code(void **state)
{
    (void)state;
    gpm_model_t *m = three_actions();
    const int walk_jump[2][2] = {{3, 15}, {12, 17}}; /* the second joins jump to itself: not a pair of actions */
    gpm_particles_result_t before, after;
    gpm_constrain_reach_t r;
    /* cmu16's figures (README): walk -> jump 0% -> 1.9%, jump -> walk 94.5% -> 0%: not met, though
     * one direction rose; run's figures change but no pair joins run */
    set_reach(&before, 0.0, 0.945, 0.0, 0.0);
    set_reach(&after, 0.019, 0.0, 0.9, 0.9);
    assert_int_equal(gpm_constrain_reach(m, 2, walk_jump, &before, &after, &r), 0);
    assert_int_equal(r.napairs, 1);
    assert_int_equal(r.a[0], 0);
    assert_int_equal(r.b[0], 1);
    assert_true(r.before_ab[0] == 0.0 && r.before_ba[0] == 0.945 && r.after_ab[0] == 0.019 && r.after_ba[0] == 0.0);
    assert_true(fabs(r.margin - (0.0095 - 0.4725)) < 1e-12);
    assert_false(r.met);
    /* cmu09's: 0% / 0% -> 0% / 43.8%: met, by half of 43.8% */
    set_reach(&before, 0.0, 0.0, 0.5, 0.0);
    set_reach(&after, 0.0, 0.438, 0.0, 0.0);
    assert_int_equal(gpm_constrain_reach(m, 2, walk_jump, &before, &after, &r), 0);
    assert_true(fabs(r.margin - 0.219) < 1e-12);
    assert_true(r.met);
    /* equal is not higher, 0% against 0% included */
    set_reach(&after, 0.0, 0.0, 0.0, 0.0);
    set_reach(&before, 0.0, 0.0, 0.0, 0.0);
    assert_int_equal(gpm_constrain_reach(m, 2, walk_jump, &before, &after, &r), 0);
    assert_true(r.margin == 0.0);
    assert_false(r.met);
    /* a loss in one direction paid by a larger gain in the other: the pair's share rose */
    set_reach(&before, 0.2, 0.1, 0.0, 0.0);
    set_reach(&after, 0.0, 0.4, 0.0, 0.0);
    assert_int_equal(gpm_constrain_reach(m, 2, walk_jump, &before, &after, &r), 0);
    assert_true(r.met);
    /* walk-jump and walk-run joined: both must rise */
    const int both[2][2] = {{3, 15}, {4, 25}};
    set_reach(&before, 0.0, 0.0, 0.3, 0.3);
    set_reach(&after, 0.5, 0.5, 0.3, 0.2);
    assert_int_equal(gpm_constrain_reach(m, 2, both, &before, &after, &r), 0);
    assert_int_equal(r.napairs, 2);
    assert_int_equal(r.b[1], 2);
    assert_true(fabs(r.margin + 0.05) < 1e-12);
    assert_false(r.met);
    after.reached[2][0] = 0.31;
    assert_int_equal(gpm_constrain_reach(m, 2, both, &before, &after, &r), 0);
    assert_true(r.met);
    /* no pair of actions joined: nothing to be higher */
    const int loop[1][2] = {{1, 5}};
    assert_int_equal(gpm_constrain_reach(m, 1, loop, &before, &after, &r), 0);
    assert_int_equal(r.napairs, 0);
    assert_false(r.met);
    after.nactions = 2;
    assert_int_equal(gpm_constrain_reach(m, 2, both, &before, &after, &r), GPM_EUSAGE);
    gpm_model_destroy(&m);
}

/* A short synth walk + jog fit with its end points, for the search's tests. */
static gpm_model_t *synth_endpoints(gpm_pipeline_opts_t *o, gpm_clip_t **clips)
{
    const char *actions[2] = {"walk", "jog"};
    clips[0] = fx_synth(GPM_SYNTH_WALK, 2, 1);
    clips[1] = fx_synth(GPM_SYNTH_JOG, 2, 2);
    gpm_pipeline_opts_init(o);
    o->iters = 60;
    o->constrain_iters = 60;
    gpm_model_t *m = NULL;
    assert_int_equal(gpm_stage_fit_clips((const gpm_clip_t *const *)clips, actions, 2, o, &m), 0);
    add_endpoints(m);
    return m;
}

/* The search where (c)'s answer is known: with fewer steps than the hold no particle can reach
 * anything, so no weight raises reachability above the fit's 0%. The search must measure (c)
 * where (a) and (b) hold, say not met, and keep the default weight's refit, byte for byte. */
static void test_auto_reach_unreachable(void **state)
{
    (void)state;
    gpm_clip_t *clips[2];
    gpm_pipeline_opts_t o;
    gpm_model_t *m = synth_endpoints(&o, clips), *d = fx_model_copy(m);
    gpm_particles_opts_t po;
    gpm_particles_opts_init(&po);
    po.n = 16;
    po.steps = po.hold - 1;
    const double ladder[] = {3e3, 1e4, 1e5};
    gpm_constrain_search_t sr;
    assert_int_equal(gpm_stage_constrain_auto(m, &o, ladder, 3, &po, &sr), 0);
    assert_int_equal(sr.ntries, 3);
    assert_int_equal(sr.chosen, -1);
    assert_true(sr.weight == GPM_CONSTRAIN_WEIGHT_DEFAULT);
    int measured = 0;
    for (int k = 0; k < sr.ntries; k++) {
        const gpm_constrain_try_t *t = &sr.tries[k];
        assert_true(t->weight == ladder[k]);
        assert_int_equal(t->reach_measured, t->crit.met);
        assert_false(t->met);
        if (!t->reach_measured) continue;
        measured++;
        assert_int_equal(t->reach.napairs, 1);
        assert_true(t->reach.before_ab[0] == 0 && t->reach.before_ba[0] == 0 && t->reach.after_ab[0] == 0 &&
                    t->reach.after_ba[0] == 0);
    }
    assert_true(measured > 0); /* the synth pairs meet (a) and (b) at 1e4 (test_constrain_criterion) */
    o.constrain_weight = GPM_CONSTRAIN_WEIGHT_DEFAULT;
    assert_int_equal(gpm_stage_constrain(d, &o), 0);
    assert_int_equal(m->stage, GPM_STAGE_CONSTRAINED);
    assert_memory_equal(m->X.data, d->X.data, sizeof(double) * (size_t)m->X.rows * (size_t)m->X.cols);
    assert_true(m->constraints[0].weight == GPM_CONSTRAIN_WEIGHT_DEFAULT);
    gpm_model_destroy(&m);
    gpm_model_destroy(&d);
    gpm_clip_destroy(clips[0]);
    gpm_clip_destroy(clips[1]);
}

/* The search's (c) is the reachability experiment itself: the figures it judged are what
 * gpm_particles_run gives on the fit and on the model it kept, and it kept the first weight that
 * meets all three. (Seeded, today 1000 misses (c) and 10000 meets it, by one walk particle of 32,
 * so both branches run; the assertions hold whatever the outcome.) */
static void test_auto_reach_consistent(void **state)
{
    (void)state;
    gpm_clip_t *clips[2];
    gpm_pipeline_opts_t o;
    gpm_model_t *m = synth_endpoints(&o, clips), *fit = fx_model_copy(m);
    gpm_particles_opts_t po;
    gpm_particles_opts_init(&po);
    po.n = 32;
    const double ladder[] = {1e3, 1e4, 1e5};
    gpm_constrain_search_t sr;
    assert_int_equal(gpm_stage_constrain_auto(m, &o, ladder, 3, &po, &sr), 0);
    gpm_particles_result_t before, after;
    assert_int_equal(gpm_particles_run(fit, &po, &before), 0);
    assert_int_equal(gpm_particles_run(m, &po, &after), 0);
    printf("    the fit: walk -> jog %.1f%%, jog -> walk %.1f%%; the kept model (weight %g, %s): %.1f%%, %.1f%%\n",
           100 * before.reached[0][1], 100 * before.reached[1][0], sr.weight, sr.chosen >= 0 ? "met" : "not met",
           100 * after.reached[0][1], 100 * after.reached[1][0]);
    for (int k = 0; k < sr.ntries; k++) {
        const gpm_constrain_try_t *t = &sr.tries[k];
        assert_int_equal(t->reach_measured, t->crit.met);
        assert_int_equal(t->met, t->crit.met && t->reach.met);
        assert_int_equal(t->met, k == sr.chosen); /* the search stops at the first */
        if (t->reach_measured) {
            assert_true(t->reach.before_ab[0] == before.reached[0][1] && t->reach.before_ba[0] == before.reached[1][0]);
            assert_int_equal(t->reach.met, t->reach.margin > 0);
        }
    }
    if (sr.chosen >= 0) {
        const gpm_constrain_try_t *t = &sr.tries[sr.chosen];
        assert_int_equal(sr.ntries, sr.chosen + 1);
        assert_true(sr.weight == ladder[sr.chosen]);
        assert_true(t->reach.after_ab[0] == after.reached[0][1] && t->reach.after_ba[0] == after.reached[1][0]);
        assert_true(after.reached[0][1] + after.reached[1][0] > before.reached[0][1] + before.reached[1][0]);
    } else {
        assert_int_equal(sr.ntries, 3);
        assert_true(sr.weight == GPM_CONSTRAIN_WEIGHT_DEFAULT);
    }
    gpm_model_destroy(&m);
    gpm_model_destroy(&fit);
    gpm_clip_destroy(clips[0]);
    gpm_clip_destroy(clips[1]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_figures_direct),
        cmocka_unit_test(test_criterion_code),
        cmocka_unit_test(test_constrain_pairs_skip_loops),
        cmocka_unit_test(test_constrain_criterion),
        cmocka_unit_test(test_reach_code),
        cmocka_unit_test(test_auto_reach_unreachable),
        cmocka_unit_test(test_auto_reach_consistent),
    };
    gpm_log_set_level(GPM_LOG_WARN);
    return cmocka_run_group_tests(tests, NULL, NULL);
}
