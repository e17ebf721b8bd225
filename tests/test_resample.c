/* test_resample: integer decimation is exact; slerp resampling passes through the original frames
 * where the new times meet them and changes the frame count as the rates say. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "resample.h"
#include "synth.h"
#include "fixture.h"

static double worst_pos(const gpm_clip_t *a, int fa, const gpm_clip_t *b, int fb)
{
    int nj = a->skel->njoints;
    double *p = malloc(sizeof(double) * 3 * (size_t)nj), *q = malloc(sizeof(double) * 3 * (size_t)nj), w = 0;
    gpm_skeleton_fk(a->skel, a->data + (size_t)fa * (size_t)a->skel->nchan, p, NULL);
    gpm_skeleton_fk(b->skel, b->data + (size_t)fb * (size_t)b->skel->nchan, q, NULL);
    for (int k = 0; k < 3 * nj; k++) w = fmax(w, fabs(p[k] - q[k]));
    free(p);
    free(q);
    return w;
}

static void test_decimate_and_slerp(void **state)
{
    (void)state;
    gpm_clip_t *c = fx_synth(GPM_SYNTH_JOG, 2, 3); /* 30 fps, 60 frames */
    double h = gpm_skeleton_height(c->skel);
    gpm_clip_t *d = NULL, *up = NULL, *back = NULL, *odd = NULL;

    assert_int_equal(gpm_clip_decimation(c, 15), 2);
    assert_int_equal(gpm_clip_decimation(c, 20), 0);
    assert_int_equal(gpm_clip_resample(c, 15, &d), 0);
    assert_int_equal(d->nframes, 30);
    for (int f = 0; f < d->nframes; f++)
        assert_memory_equal(d->data + (size_t)f * (size_t)c->skel->nchan, c->data + (size_t)2 * f * (size_t)c->skel->nchan,
                            sizeof(double) * (size_t)c->skel->nchan);

    /* 30 -> 45 fps (slerp) -> 15 fps: frames at common times are the original poses */
    assert_int_equal(gpm_clip_resample(c, 45, &up), 0);
    assert_int_equal(up->nframes, (int)floor(59 / 30.0 * 45 + 1e-9) + 1);
    for (int f = 0; f < up->nframes; f += 3) assert_true(worst_pos(up, f, c, f / 3 * 2) < 1e-9 * h);
    /* in between: no wrap or flip, so no step of the 45 fps clip exceeds the largest 30 fps step */
    double step30 = 0;
    for (int f = 1; f < c->nframes; f++) step30 = fmax(step30, worst_pos(c, f, c, f - 1));
    for (int f = 1; f < up->nframes; f++) assert_true(worst_pos(up, f, up, f - 1) <= step30);
    assert_int_equal(gpm_clip_resample(up, 15, &back), 0);
    for (int f = 0; f < back->nframes; f++) assert_true(worst_pos(back, f, c, 2 * f) < 1e-9 * h);

    assert_int_equal(gpm_clip_resample(c, 1000, &odd), GPM_EUSAGE); /* above 10x the source */
    assert_null(odd);
    gpm_clip_destroy(c);
    gpm_clip_destroy(d);
    gpm_clip_destroy(up);
    gpm_clip_destroy(back);
}

int main(void)
{
    const struct CMUnitTest tests[] = {cmocka_unit_test(test_decimate_and_slerp)};
    return cmocka_run_group_tests(tests, NULL, NULL);
}
