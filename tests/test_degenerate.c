/* test_degenerate: degenerate data through every stage (constant columns, duplicated frames, a
 * single frame, huge values). For each case the test pins what each stage does: the single frame
 * is refused by fit with a message naming the clip; every other case passes every stage with the
 * section its definition promises (check_stage) and no NaN anywhere (the model writer refuses
 * non-finite numbers, so a successful write proves it). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <float.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gpdm.h"
#include "graph_stage.h"
#include "pipeline.h"
#include "strbuf.h"
#include "synth.h"
#include "fixture.h"

static void assert_finite_mat(const gpm_mat_t *M, const char *what)
{
    if (!gpm_mat_all_finite(M)) fail_msg("%s holds a non-finite value", what);
}

/* What each stage must do on these two-clip, two-action sets (walk = sequence 0, jog = 1): it
 * succeeds (jitter, not an error, for the singular kernels), raises the stage, and fills its
 * section with what its definition promises; the model writer, which refuses non-finite
 * numbers, accepts every stage's model. */
static void check_stage(const gpm_model_t *m, const gpm_pipeline_opts_t *o, gpm_stage_t want)
{
    assert_int_equal(m->stage, want);
    gpm_str_t s = GPM_STR_INIT;
    assert_int_equal(gpm_model_write(m, &s), 0);
    gpm_str_free(&s);
    const int N = m->X.rows;
    switch (want) {
    case GPM_STAGE_ENDPOINTS: {
        /* at least one, at most max_per_pair, per ordered pair; duplicated frames make runs of
         * tied minima, which the thinning must collapse to one per min_separation window */
        int per[2] = {0, 0};
        for (int e = 0; e < m->nendpoints; e++) {
            const gpm_model_endpoint_t *E = &m->endpoints[e];
            assert_int_not_equal(E->a, E->b);
            assert_true(isfinite(E->cost) && E->cost >= 0);
            per[E->a]++;
            for (int f = 0; f < e; f++) {
                const gpm_model_endpoint_t *F = &m->endpoints[f];
                if (F->a == E->a)
                    assert_false(abs(F->i - E->i) < o->endpoints.min_separation &&
                                 abs(F->j - E->j) < o->endpoints.min_separation);
            }
        }
        for (int k = 0; k < 2; k++) {
            assert_true(per[k] >= 1);
            assert_true(per[k] <= o->endpoints.max_per_pair);
        }
        break;
    }
    case GPM_STAGE_CONSTRAINED:
        /* each constraint pulls a walk row towards a jog row */
        assert_true(m->nconstraints >= 1);
        for (int c = 0; c < m->nconstraints; c++) {
            int r0 = m->constraints[c].r0, r1 = m->constraints[c].r1;
            assert_true(r0 >= 0 && r0 < N && r1 >= 0 && r1 < N);
            assert_int_not_equal(r0 < m->seq[1].start, r1 < m->seq[1].start);
        }
        assert_finite_mat(&m->X, "constrained X");
        break;
    case GPM_STAGE_INTERPOLATED:
        assert_true(m->ncandidates >= 1 && m->ncandidates <= o->max_candidates);
        for (int c = 0; c < m->ncandidates; c++) {
            assert_true(m->candidates[c].length >= 1);
            assert_finite_mat(&m->candidates[c].poses, "candidate poses");
        }
        break;
    case GPM_STAGE_PROJECTED:
        for (int c = 0; c < m->ncandidates; c++) {
            assert_int_equal(m->candidates[c].latent.rows, m->candidates[c].length);
            assert_finite_mat(&m->candidates[c].latent, "candidate latent points");
        }
        break;
    case GPM_STAGE_GRAPH:
        assert_true(m->npaths >= 2 && m->npaths <= GPM_GRAPH_KEEP_PER_ENDPOINT * m->nendpoints);
        for (int p = 0; p < m->npaths; p++) assert_true(isfinite(m->paths[p].cost) && m->paths[p].nnodes >= 2);
        break;
    case GPM_STAGE_PRUNED:
        /* N^p = 1 path per ordered action pair: walk -> jog and jog -> walk, best rank */
        assert_int_equal(m->npaths, 2);
        for (int p = 0; p < 2; p++) {
            assert_int_equal(m->paths[p].from, p);
            assert_int_equal(m->paths[p].to, 1 - p);
            assert_int_equal(m->paths[p].rank, 0);
        }
        assert_true(m->ncandidates >= 1 && m->ncandidates <= 2);
        break;
    case GPM_STAGE_REFIT: {
        /* refit.X = [X; each kept path's candidate points once]: the path nodes past nbase */
        int extra = 0;
        for (int p = 0; p < m->npaths; p++)
            for (int k = 0; k < m->paths[p].nnodes; k++) extra += m->paths[p].nodes[k] >= N;
        assert_int_equal(m->refit.nbase, N);
        assert_int_equal(m->refit.X.rows, N + extra);
        assert_finite_mat(&m->refit.X, "refit X");
        break;
    }
    default: fail_msg("no check for stage %d", (int)want);
    }
}

/* The dimensions the feature layout keeps for these two clips. */
static int layout_dims(const gpm_clip_t *a, const gpm_clip_t *b)
{
    const gpm_clip_t *c[2] = {a, b};
    gpm_layout_t L;
    memset(&L, 0, sizeof L);
    assert_int_equal(gpm_layout_build(c, 2, 1e-6, &L), 0);
    int n = L.ndims;
    gpm_layout_destroy(&L);
    return n;
}

/* Fit, then every stage in turn, each of which must succeed and do what check_stage says. */
static gpm_model_t *fit_and_run(gpm_clip_t **clips, int n, const char *what)
{
    const char *actions[2] = {"walk", "jog"};
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.iters = 20;
    o.constrain_iters = 10;
    o.S = 8;
    o.max_candidates = 40;
    gpm_model_t *m = NULL;
    gpm_error_clear();
    if (gpm_stage_fit_clips((const gpm_clip_t *const *)clips, actions, n, &o, &m) < 0)
        fail_msg("%s: fit: %s", what, gpm_last_error());
    assert_int_equal(m->stage, GPM_STAGE_FIT);
    assert_int_equal(m->nseq, 2);
    assert_true(isfinite(m->fit.objective_end) && m->fit.objective_end < m->fit.objective_start);
    assert_finite_mat(&m->X, "fitted X");
    int (*stages[])(gpm_model_t *, const gpm_pipeline_opts_t *) = {
        gpm_stage_endpoints, gpm_stage_constrain, gpm_stage_interpolate, gpm_stage_project,
        gpm_stage_graph, gpm_stage_prune, gpm_stage_refit};
    for (size_t k = 0; k < sizeof stages / sizeof stages[0]; k++) {
        gpm_error_clear();
        if (stages[k](m, &o) < 0) fail_msg("%s: stage %s: %s", what, gpm_model_stage_name((int)k + 1), gpm_last_error());
        check_stage(m, &o, (gpm_stage_t)(k + 1));
    }
    return m;
}

static void test_duplicated_frames(void **state)
{
    (void)state;
    gpm_clip_t *a = fx_synth(GPM_SYNTH_WALK, 2, 1), *b = fx_synth(GPM_SYNTH_JOG, 2, 2);
    /* every frame twice: coincident latent points, singular kernels without jitter */
    gpm_clip_t *c[2];
    for (int k = 0; k < 2; k++) {
        gpm_clip_t *src = k ? b : a;
        c[k] = gpm_clip_init(gpm_skeleton_dup(src->skel), 2 * src->nframes, src->frame_time);
        assert_non_null(c[k]);
        size_t nc = (size_t)src->skel->nchan;
        for (int f = 0; f < 2 * src->nframes; f++)
            memcpy(c[k]->data + (size_t)f * nc, src->data + (size_t)(f / 2) * nc, nc * sizeof(double));
    }
    gpm_model_t *m = fit_and_run(c, 2, "duplicated frames");
    assert_int_equal(m->X.rows, 2 * (a->nframes + b->nframes));
    assert_int_equal(m->D, layout_dims(a, b)); /* duplicates add rows, not dimensions */
    gpm_model_destroy(&m);
    gpm_clip_destroy(c[0]);
    gpm_clip_destroy(c[1]);
    gpm_clip_destroy(a);
    gpm_clip_destroy(b);
}

static void test_huge_values(void **state)
{
    (void)state;
    gpm_clip_t *c[2] = {fx_synth(GPM_SYNTH_WALK, 2, 1), fx_synth(GPM_SYNTH_JOG, 2, 2)};
    const int D1 = layout_dims(c[0], c[1]);
    for (int k = 0; k < 2; k++) {
        /* lengths in units a million times too small: positions around 1e8 */
        gpm_skeleton_t *s = c[k]->skel;
        for (int j = 0; j < s->njoints; j++)
            for (int d = 0; d < 3; d++) s->joints[j].offset[d] *= 1e6;
        for (int f = 0; f < c[k]->nframes; f++)
            for (int ch = 0; ch < 3; ch++) c[k]->data[(size_t)f * (size_t)s->nchan + (size_t)ch] *= 1e6;
    }
    gpm_model_t *m = fit_and_run(c, 2, "huge values");
    /* the unit does not change which dimensions vary, and W takes up the scale */
    assert_int_equal(m->D, D1);
    gpm_model_destroy(&m);
    gpm_clip_destroy(c[0]);
    gpm_clip_destroy(c[1]);
}

static void test_constant_clip(void **state)
{
    (void)state;
    /* both clips hold one pose for every frame: every feature column is constant */
    gpm_clip_t *c[2];
    for (int k = 0; k < 2; k++) {
        gpm_clip_t *src = fx_synth(k ? GPM_SYNTH_JOG : GPM_SYNTH_WALK, 1, 1);
        size_t nc = (size_t)src->skel->nchan;
        for (int f = 1; f < src->nframes; f++) memcpy(src->data + (size_t)f * nc, src->data, nc * sizeof(double));
        c[k] = src;
    }
    gpm_model_t *m = fit_and_run(c, 2, "constant clips");
    /* only the dimensions where the two poses differ vary over the training set */
    assert_true(m->D >= 1 && m->D < m->layout.nfull);
    assert_int_equal(m->D, layout_dims(c[0], c[1]));
    /* Equal to a few ulps, not exactly: frame 0's rotations are encoded as gpm_mat_to_expmap gives
     * them, later frames through gpm_expmap_near, which rebuilds the nearest representative as
     * |v| (v / |v|) and so can land an ulp away from v (the synth legs through legik did) */
    for (int q = 0; q < 2; q++)
        for (int t = 1; t < m->seq[q].nframes; t++)
            for (int d = 0; d < m->D; d++) {
                double y0 = GPM_AT(&m->Y, m->seq[q].start, d), y = GPM_AT(&m->Y, m->seq[q].start + t, d);
                assert_true(fabs(y - y0) <= 4 * DBL_EPSILON * fabs(y0));
            }
    gpm_model_destroy(&m);
    gpm_clip_destroy(c[0]);
    gpm_clip_destroy(c[1]);
}

static void test_single_frame(void **state)
{
    (void)state;
    gpm_clip_t *a = fx_synth(GPM_SYNTH_WALK, 1, 1);
    gpm_clip_t *one = gpm_clip_init(gpm_skeleton_dup(a->skel), 1, a->frame_time);
    memcpy(one->data, a->data, (size_t)a->skel->nchan * sizeof(double));
    one->source = gpm_strdup("one.bvh");
    gpm_clip_t *c[2] = {a, one};
    const char *actions[2] = {"walk", "jog"};
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    gpm_model_t *m = NULL;
    assert_int_equal(gpm_stage_fit_clips((const gpm_clip_t *const *)c, actions, 2, &o, &m), GPM_EDATA);
    assert_null(m);
    assert_non_null(strstr(gpm_last_error(), "one.bvh"));
    assert_non_null(strstr(gpm_last_error(), "at least 2"));
    gpm_clip_destroy(a);
    gpm_clip_destroy(one);
}

static void test_matrix_constant_columns(void **state)
{
    (void)state;
    /* a plain-matrix GPDM with constant and duplicated columns */
    gpm_mat_t Y = GPM_MAT_INIT;
    assert_int_equal(gpm_mat_init(&Y, 40, 5), 0);
    for (int i = 0; i < 40; i++) {
        GPM_AT(&Y, i, 0) = sin(0.3 * i);
        GPM_AT(&Y, i, 1) = cos(0.3 * i);
        GPM_AT(&Y, i, 2) = 7.0;             /* constant */
        GPM_AT(&Y, i, 3) = GPM_AT(&Y, i, 0); /* duplicated */
        GPM_AT(&Y, i, 4) = 0.0;
    }
    gpm_gpdm_t g;
    gpm_gpdm_opts_t go;
    gpm_gpdm_opts_init(&go);
    go.iters = 30;
    go.verbosity = 0;
    assert_int_equal(gpm_gpdm_init(&g, &Y, 1, NULL, 3), 0);
    /* the constant and duplicated columns carry no information: the fit must still converge
     * downhill to finite latent points, not stop */
    if (gpm_gpdm_init_start(&g, &go) < 0) fail_msg("init: %s", gpm_last_error());
    gpm_gpdm_fit_t res;
    if (gpm_gpdm_fit(&g, &go, &res) < 0) fail_msg("fit: %s", gpm_last_error());
    assert_true(isfinite(res.f_end) && res.f_end < res.f_start);
    assert_true(gpm_mat_all_finite(&g.X));
    gpm_gpdm_destroy(&g);
    gpm_mat_destroy(&Y);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_duplicated_frames),     cmocka_unit_test(test_huge_values),
        cmocka_unit_test(test_constant_clip),         cmocka_unit_test(test_single_frame),
        cmocka_unit_test(test_matrix_constant_columns),
    };
    gpm_log_set_level(GPM_LOG_ERROR);
    return cmocka_run_group_tests(tests, NULL, NULL);
}
