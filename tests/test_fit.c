/* test_fit: the fit stage on the project's own synth clips. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "pipeline.h"
#include "strbuf.h"
#include "synth.h"
#include "fixture.h"

static void test_fit_synth(void **state)
{
    (void)state;
    gpm_clip_t *clips[2] = {fx_synth(GPM_SYNTH_WALK, 3, 1), fx_synth(GPM_SYNTH_JOG, 3, 2)};
    const char *actions[2] = {"walk", "jog"};
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.iters = 30;
    gpm_model_t *m = NULL;
    assert_int_equal(gpm_stage_fit_clips((const gpm_clip_t *const *)clips, actions, 2, &o, &m), 0);
    assert_int_equal(m->stage, GPM_STAGE_FIT);
    assert_int_equal(m->nseq, 2);
    assert_string_equal(m->seq[1].action, "jog");
    assert_int_equal(m->seq[1].start, clips[0]->nframes);
    assert_int_equal(m->X.rows, clips[0]->nframes + clips[1]->nframes);
    assert_int_equal(m->X.cols, 3);
    assert_true(gpm_mat_all_finite(&m->X));
    assert_true(m->fit.objective_end < m->fit.objective_start);

    /* Y holds the uncentred features: decoding a sequence's rows gives back its clip. */
    for (int s = 0; s < 2; s++) {
        gpm_clip_t *d = NULL;
        assert_int_equal(gpm_feature_decode(&m->layout, m->skel, &m->Y, m->seq[s].start, m->seq[s].nframes,
                                            &m->seq[s].origin, &d), 0);
        int nj = m->skel->njoints;
        double *p = malloc(sizeof(double) * 3 * (size_t)nj), *q = malloc(sizeof(double) * 3 * (size_t)nj);
        double h = gpm_skeleton_height(m->skel), worst = 0;
        for (int f = 0; f < d->nframes; f++) {
            gpm_skeleton_fk(m->skel, clips[s]->data + (size_t)f * (size_t)m->skel->nchan, p, NULL);
            gpm_skeleton_fk(m->skel, d->data + (size_t)f * (size_t)m->skel->nchan, q, NULL);
            for (int k = 0; k < 3 * nj; k++) worst = fmax(worst, fabs(p[k] - q[k]));
        }
        assert_true(worst < 1e-6 * h);
        free(p);
        free(q);
        gpm_clip_destroy(d);
    }

    /* write, load, write: byte-identical */
    gpm_str_t a = GPM_STR_INIT, b = GPM_STR_INIT;
    gpm_model_t *m2 = NULL;
    assert_int_equal(gpm_model_write(m, &a), 0);
    assert_int_equal(gpm_model_parse("fit.xml", a.s, a.l, &m2), 0);
    assert_int_equal(gpm_model_write(m2, &b), 0);
    assert_int_equal(a.l, b.l);
    assert_memory_equal(a.s, b.s, a.l);
    gpm_str_free(&a);
    gpm_str_free(&b);
    gpm_model_destroy(&m2);
    gpm_model_destroy(&m);
    gpm_clip_destroy(clips[0]);
    gpm_clip_destroy(clips[1]);
}

static void test_fit_deterministic(void **state)
{
    (void)state;
    gpm_clip_t *clips[2] = {fx_synth(GPM_SYNTH_WALK, 2, 1), fx_synth(GPM_SYNTH_JOG, 2, 2)};
    const char *actions[2] = {"walk", "jog"};
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.iters = 10;
    gpm_str_t s[2] = {GPM_STR_INIT, GPM_STR_INIT};
    for (int r = 0; r < 2; r++) {
        gpm_model_t *m = NULL;
        assert_int_equal(gpm_stage_fit_clips((const gpm_clip_t *const *)clips, actions, 2, &o, &m), 0);
        assert_int_equal(gpm_model_write(m, &s[r]), 0);
        gpm_model_destroy(&m);
    }
    assert_int_equal(s[0].l, s[1].l);
    assert_memory_equal(s[0].s, s[1].s, s[0].l);
    gpm_str_free(&s[0]);
    gpm_str_free(&s[1]);
    gpm_clip_destroy(clips[0]);
    gpm_clip_destroy(clips[1]);
}

static void test_fit_skeleton_mismatch(void **state)
{
    (void)state;
    gpm_clip_t *clips[2] = {fx_synth(GPM_SYNTH_WALK, 1, 1), fx_synth(GPM_SYNTH_JOG, 1, 2)};
    const char *actions[2] = {"walk", "jog"};
    free(clips[1]->skel->joints[3].name);
    clips[1]->skel->joints[3].name = gpm_strdup("LeftKnee");
    gpm_pipeline_opts_t o;
    gpm_pipeline_opts_init(&o);
    o.iters = 0;
    gpm_model_t *m = NULL;
    assert_int_equal(gpm_stage_fit_clips((const gpm_clip_t *const *)clips, actions, 2, &o, &m), GPM_EDATA);
    assert_null(m);
    assert_non_null(strstr(gpm_last_error(), "jog.bvh"));
    assert_non_null(strstr(gpm_last_error(), "LeftKnee"));
    gpm_clip_destroy(clips[0]);
    gpm_clip_destroy(clips[1]);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_fit_synth),
        cmocka_unit_test(test_fit_deterministic),
        cmocka_unit_test(test_fit_skeleton_mismatch),
    };
    gpm_log_set_level(GPM_LOG_WARN);
    return cmocka_run_group_tests(tests, NULL, NULL);
}
