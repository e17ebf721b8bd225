/* test_simulate: a two-action fit from real CMU data (09_06 run + 09_12 walk) simulates a motion that
 * stays near the training poses and is not constant; its constrained refit brings the end-point
 * pairs closer. */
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
#include "pipeline.h"
#include "simulate.h"
#include "fixture.h"
#include "strbuf.h"

/* mean distance of each simulated pose to its nearest training pose, over the training spread;
 * and the spread of the simulated poses, over the training spread */
static void closeness(const gpm_mat_t *Y, const gpm_mat_t *S, double *near, double *moving, double *nn_train)
{
    int D = Y->cols;
    double *mean = calloc((size_t)D, sizeof(double)), *smean = calloc((size_t)D, sizeof(double));
    for (int d = 0; d < D; d++) {
        for (int i = 0; i < Y->rows; i++) mean[d] += GPM_AT(Y, i, d) / Y->rows;
        for (int t = 0; t < S->rows; t++) smean[d] += GPM_AT(S, t, d) / S->rows;
    }
    double spread = 0, sspread = 0, dsum = 0;
    for (int i = 0; i < Y->rows; i++)
        for (int d = 0; d < D; d++) spread += (GPM_AT(Y, i, d) - mean[d]) * (GPM_AT(Y, i, d) - mean[d]) / Y->rows;
    for (int t = 0; t < S->rows; t++) {
        double best = INFINITY;
        for (int i = 0; i < Y->rows; i++) {
            double e = 0;
            for (int d = 0; d < D; d++) e += (GPM_AT(S, t, d) - GPM_AT(Y, i, d)) * (GPM_AT(S, t, d) - GPM_AT(Y, i, d));
            if (e < best) best = e;
        }
        dsum += sqrt(best) / S->rows;
        for (int d = 0; d < D; d++) sspread += (GPM_AT(S, t, d) - smean[d]) * (GPM_AT(S, t, d) - smean[d]) / S->rows;
    }
    double nsum = 0;
    for (int i = 0; i < Y->rows; i++) {
        double best = INFINITY;
        for (int j = 0; j < Y->rows; j++) {
            if (j == i) continue;
            double e = 0;
            for (int d = 0; d < D; d++) e += (GPM_AT(Y, i, d) - GPM_AT(Y, j, d)) * (GPM_AT(Y, i, d) - GPM_AT(Y, j, d));
            if (e < best) best = e;
        }
        nsum += sqrt(best) / Y->rows;
    }
    *nn_train = nsum / sqrt(spread);
    *near = dsum / sqrt(spread);
    *moving = sqrt(sspread / spread);
    free(mean);
    free(smean);
}

static void test_real_run_walk(void **state)
{
    (void)state;
    const char *dir = getenv("MOCAP_DIR");
    char run[4096], walk[4096], probe[4096];
    if (!dir) dir = "../shared/mocap";
    snprintf(run, sizeof run, "%s/cmu/09/09_06.amc", dir);
    snprintf(walk, sizeof walk, "%s/cmu/09/09_12.amc:1-400", dir);
    snprintf(probe, sizeof probe, "%s/cmu/09/09.asf", dir);
    FILE *f = fopen(probe, "r");
    if (!f) {
        printf("SKIPPED: MOCAP_DIR=%s not found: the real-data simulate test did not run\n", dir);
        skip();
    }
    fclose(f);
    gpm_fit_clip_t clips[2] = {{"run", run}, {"walk", walk}};
    gpm_mocap_opts_t mo;
    gpm_mocap_opts_init(&mo);
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.iters = 150;
    /* the end points the README's constrained-refit figures were measured on (before the
     * --min-action margins, which move them on this 09_06 run of 1.2 s) */
    o.min_action_s = 0;
    /* the reference objective: README's T-GPDM table rows for it come from this test */
    o.objective = GPM_GPDM_OBJ_REFERENCE;
    o.holdout_every = 0; /* #3's checks are of the 150-iteration fit, without the held-out stop */
    gpm_model_t *m = NULL;
    assert_int_equal(gpm_stage_fit(clips, 2, &mo, &o, &m), 0);

    gpm_simulate_opts_t so;
    gpm_simulate_opts_init(&so);
    so.steps = 90;
    for (int s = 0; s < 2; s++) {
        so.seq = s;
        gpm_mat_t X = GPM_MAT_INIT, P = GPM_MAT_INIT;
        gpm_clip_t *clip = NULL;
        assert_int_equal(gpm_simulate_run(m, &so, &X, &P, &clip), 0);
        assert_int_equal(clip->nframes, 90);
        double near, moving, nn;
        closeness(&m->Y, &P, &near, &moving, &nn);
        printf("    simulate from %s: nearest training pose %.3f of the pose spread away on average "
               "(training frames' own nearest neighbour: %.3f), the motion spans %.3f of the spread\n",
               m->seq[s].action, near, nn, moving);
        assert_true(near < 3 * nn); /* stays near the training poses */
        assert_true(moving > 0.15); /* and does not freeze */
        gpm_mat_destroy(&X);
        gpm_mat_destroy(&P);
        gpm_clip_destroy(clip);
    }

    /* the constrained refit on the same real model */
    assert_int_equal(gpm_stage_endpoints(m, &o), 0);
    int (*pairs)[2] = NULL, np = 0;
    assert_int_equal(gpm_constrain_pairs(m, &pairs, &np), 0);
    gpm_constrain_figures_t before, after, iso;
    {   /* the baseline: the same refit without constraints */
        gpm_model_t *b = fx_model_copy(m);
        free(b->endpoints);
        b->endpoints = NULL;
        b->nendpoints = 0;
        assert_int_equal(gpm_stage_constrain(b, &o), 0);
        assert_int_equal(gpm_constrain_figures(b, np, (const int (*)[2])pairs, &before), 0);
        gpm_model_destroy(&b);
    }
    {   /* the Isomap start with the pull that meets the criterion on this set (README) */
        gpm_model_t *c = fx_model_copy(m);
        gpm_pipeline_opts_t oi = o;
        oi.constrain_start = GPM_CSTART_ISOMAP;
        oi.constrain_weight = 1e5;
        assert_int_equal(gpm_stage_constrain(c, &oi), 0);
        assert_int_equal(gpm_constrain_figures(c, np, (const int (*)[2])pairs, &iso), 0);
        gpm_model_destroy(&c);
    }
    assert_int_equal(gpm_stage_constrain(m, &o), 0);
    assert_int_equal(gpm_constrain_figures(m, np, (const int (*)[2])pairs, &after), 0);
    const gpm_constrain_figures_t *fig[2] = {&after, &iso};
    const char *name[2] = {"default (fit start, weight 1e3)", "isomap start, weight 1e5"};
    for (int v = 0; v < 2; v++) {
        const gpm_constrain_figures_t *fv = fig[v];
        printf("    constrain, %s, %d pairs: max pair distance %.4g -> %.4g, median NN spacing %.4g -> %.4g\n", name[v],
               np, before.pair_max, fv->pair_max, before.nn_median, fv->nn_median);
        for (int a = 0; a < fv->nactions; a++)
            printf("      %s: reconstruction x%.3f (held out x%.3f), one-step x%.3f (held out x%.3f)\n", fv->labels[a],
                   fv->recon[a] / before.recon[a], fv->recon_loo[a] / before.recon_loo[a], fv->onestep[a] / before.onestep[a],
                   fv->onestep_loo[a] / before.onestep_loo[a]);
    }
    /* default: pairs at least 2x closer; every error, in-sample and held out, within +20% of
     * the unconstrained refit's */
    assert_true(after.pair_max < before.pair_max / 2);
    for (int a = 0; a < after.nactions; a++) {
        assert_true(after.recon[a] <= 1.2 * before.recon[a]);
        assert_true(after.onestep[a] <= 1.2 * before.onestep[a]);
        assert_true(after.recon_loo[a] <= 1.2 * before.recon_loo[a]);
        assert_true(after.onestep_loo[a] <= 1.2 * before.onestep_loo[a]);
    }
    /* isomap start, weight 1e5: the criterion with the model's own errors (pairs closer
     * than the median NN spacing, reconstruction and one-step errors within +20%); the held-out
     * reconstruction grows (README: why it must) but stays within 4x */
    assert_true(iso.pair_max < iso.nn_median);
    for (int a = 0; a < iso.nactions; a++) {
        assert_true(iso.recon[a] <= 1.2 * before.recon[a]);
        assert_true(iso.onestep[a] <= 1.2 * before.onestep[a]);
        assert_true(iso.recon_loo[a] <= 4 * before.recon_loo[a]);
    }
    free(pairs);
    gpm_model_destroy(&m);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_real_run_walk)};
    gpm_log_set_level(GPM_LOG_WARN);
    return cmocka_run_group_tests(tests, NULL, NULL);
}
