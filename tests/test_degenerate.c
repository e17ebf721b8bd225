/* test_degenerate: degenerate data through every stage (constant columns, duplicated frames, a
 * single frame, huge values): each stage gives a clear error or a valid result, never a NaN in an
 * output (the model writer refuses non-finite numbers, so a successful write proves it). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gpdm.h"
#include "pipeline.h"
#include "strbuf.h"
#include "synth.h"
#include "fixture.h"

/* Each stage in turn; stops at the first clear error. Returns how many stages succeeded. */
static int run_stages(gpm_model_t *m, const gpm_pipeline_opts_t *o)
{
    int (*stages[])(gpm_model_t *, const gpm_pipeline_opts_t *) = {
        gpm_stage_endpoints, gpm_stage_constrain, gpm_stage_interpolate, gpm_stage_project,
        gpm_stage_graph, gpm_stage_prune, gpm_stage_refit};
    int done = 0;
    for (size_t k = 0; k < sizeof stages / sizeof stages[0]; k++) {
        gpm_error_clear();
        int rc = stages[k](m, o);
        if (rc < 0) {
            assert_true(strlen(gpm_last_error()) > 0); /* a clear message, not silence */
            printf("    stage %zu stopped: %s\n", k + 2, gpm_last_error());
            return done;
        }
        gpm_str_t s = GPM_STR_INIT;
        assert_int_equal(gpm_model_write(m, &s), 0); /* finite everywhere */
        gpm_str_free(&s);
        done++;
    }
    return done;
}

static void fit_and_run(gpm_clip_t **clips, int n, const char *what)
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
    int rc = gpm_stage_fit_clips((const gpm_clip_t *const *)clips, actions, n, &o, &m);
    if (rc < 0) {
        assert_true(strlen(gpm_last_error()) > 0);
        printf("    %s: fit stopped: %s\n", what, gpm_last_error());
        return;
    }
    gpm_str_t s = GPM_STR_INIT;
    assert_int_equal(gpm_model_write(m, &s), 0);
    gpm_str_free(&s);
    int done = run_stages(m, &o);
    printf("    %s: fit and %d further stages gave valid models\n", what, done);
    gpm_model_destroy(&m);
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
    fit_and_run(c, 2, "duplicated frames");
    gpm_clip_destroy(c[0]);
    gpm_clip_destroy(c[1]);
    gpm_clip_destroy(a);
    gpm_clip_destroy(b);
}

static void test_huge_values(void **state)
{
    (void)state;
    gpm_clip_t *c[2] = {fx_synth(GPM_SYNTH_WALK, 2, 1), fx_synth(GPM_SYNTH_JOG, 2, 2)};
    for (int k = 0; k < 2; k++) {
        /* lengths in units a million times too small: positions around 1e8 */
        gpm_skeleton_t *s = c[k]->skel;
        for (int j = 0; j < s->njoints; j++)
            for (int d = 0; d < 3; d++) s->joints[j].offset[d] *= 1e6;
        for (int f = 0; f < c[k]->nframes; f++)
            for (int ch = 0; ch < 3; ch++) c[k]->data[(size_t)f * (size_t)s->nchan + (size_t)ch] *= 1e6;
    }
    fit_and_run(c, 2, "huge values");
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
    fit_and_run(c, 2, "constant clips");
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
    int rc = gpm_gpdm_init_start(&g, &go);
    if (rc == 0) {
        gpm_gpdm_fit_t res;
        rc = gpm_gpdm_fit(&g, &go, &res);
        if (rc == 0) {
            assert_true(isfinite(res.f_end));
            assert_true(gpm_mat_all_finite(&g.X));
        }
    }
    if (rc < 0) {
        assert_true(strlen(gpm_last_error()) > 0);
        printf("    constant columns: %s\n", gpm_last_error());
    }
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
