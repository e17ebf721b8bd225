/* test_gpdm_sparse.c: the GPDM objective with sparse GPs (gpdm.h approx, src/sgp.h): with the
 * inducing inputs at every training input (M = N for f_O, N - S for f_D) DTC and FITC give the
 * dense objective to 1e-8 and its gradient; with fewer inducing points the whole gradient (latent
 * points, hyperparameters, both inducing sets) matches finite differences; the balanced weight and
 * several sequences are covered. */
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

void openblas_set_num_threads(int num_threads);

/* Smooth synthetic poses in nseq sequences, the whitened-PCA start, theta2 != 1 so every kernel
 * parameter matters. */
static void problem(gpm_gpdm_t *m, int N, int D, int q, int nseq, int approx, int nind)
{
    gpm_mat_t Y;
    assert_int_equal(gpm_mat_init(&Y, N, D), 0);
    for (int i = 0; i < N; i++)
        for (int d = 0; d < D; d++) GPM_AT(&Y, i, d) = sin(0.21 * i * (1 + d % 3) + 0.7 * d) + 0.05 * d + 0.01 * ((i * 7 + d) % 3);
    int starts[16];
    for (int s = 0; s < nseq; s++) starts[s] = s * (N / nseq);
    assert_int_equal(gpm_gpdm_init_approx(m, &Y, nseq, starts, q, approx, nind), 0);
    assert_int_equal(gpm_gpdm_init_pca(m), 0);
    assert_int_equal(gpm_gpdm_init_inducing(m), 0);
    m->theta[0] = 0.7;
    m->theta[2] = 40.0;
    m->thetad[0] = 0.3;
    m->thetad[1] = 0.8;
    m->thetad[2] = 0.5;
    m->thetad[3] = 30.0;
    gpm_mat_destroy(&Y);
}

static void test_equals_dense(void **state)
{
    (void)state;
    const int N = 36, D = 5, q = 3;
    /* jit 0: the formulas exactly (1e-8); jit 1: the fixed default jitter, which moves them by
     * about the jitter over the noise */
    for (int jit = 0; jit <= 1; jit++)
    for (int nseq = 1; nseq <= 3; nseq += 2)
        for (int approx = GPM_APPROX_DTC; approx <= GPM_APPROX_VFE; approx++) {
            gpm_sgp_set_jitter(jit ? GPM_SGP_JITTER : 0.0);
            gpm_gpdm_t d, s;
            problem(&d, N, D, q, nseq, GPM_APPROX_DENSE, 0);
            problem(&s, N, D, q, nseq, approx, N);
            assert_int_equal(s.nindd, N - nseq);
            d.lambda = s.lambda = nseq == 3 ? (double)D / q : 1.0;
            int npd = gpm_gpdm_nparams(&d), nps = gpm_gpdm_nparams(&s);
            assert_int_equal(nps, npd + (N + N - nseq) * q);
            double *gd = malloc((size_t)npd * sizeof *gd), *gs = malloc((size_t)nps * sizeof *gs), fd, fs;
            assert_int_equal(gpm_gpdm_objective(&d, &fd, gd), 0);
            assert_int_equal(gpm_gpdm_objective(&s, &fs, gs), 0);
            double e = 0.0, n2 = 0.0;
            /* at U = X, dL/dx_i splits between x_i and u_i: their sum is the dense gradient */
            for (int c = 0; c < q; c++)
                for (int i = 0; i < N; i++) {
                    gs[c * N + i] += gs[npd + c * N + i];
                }
            /* Ud holds every dynamics input: add its gradient to the rows it copies */
            int M = N - nseq;
            for (int c = 0; c < q; c++)
                for (int t = 0, r = 0; t < M; t++, r++) {
                    for (int k = 1; k < nseq; k++)
                        if (r == k * (N / nseq) - 1) r++;
                    gs[c * N + r] += gs[npd + N * q + c * M + t];
                }
            for (int i = 0; i < npd; i++) {
                e += (gs[i] - gd[i]) * (gs[i] - gd[i]);
                n2 += gd[i] * gd[i];
            }
            printf("[ INFO     ] %s, %d sequence(s), M = N, jitter %g: objective %.15g vs dense %.15g (rel %.1e), gradient rel %.1e\n",
                   gpm_approx_name(approx), nseq, jit ? GPM_SGP_JITTER : 0.0, fs, fd, fabs(fs - fd) / fabs(fd), sqrt(e / n2));
            assert_true(fabs(fs - fd) <= (jit ? 1e-4 : 1e-8) * fabs(fd));
            assert_true(sqrt(e / n2) <= (jit ? 1e-3 : 1e-6));
            free(gd);
            free(gs);
            gpm_gpdm_destroy(&d);
            gpm_gpdm_destroy(&s);
        }
    gpm_sgp_set_jitter(GPM_SGP_JITTER);
}

static void test_fd(void **state)
{
    (void)state;
    for (int approx = GPM_APPROX_DTC; approx <= GPM_APPROX_VFE; approx++) {
        gpm_gpdm_t m;
        problem(&m, 40, 4, 3, 2, approx, 9);
        int np = gpm_gpdm_nparams(&m), fixed = m.N * m.q + 1;
        double *p = malloc((size_t)np * sizeof *p), *g = malloc((size_t)np * sizeof *g), f, fp, fm;
        double e = 0.0, n2 = 0.0, h = 1e-6;
        assert_int_equal(gpm_gpdm_objective(&m, &f, g), 0);
        gpm_gpdm_get_params(&m, p);
        for (int i = 0; i < np; i++) {
            double gn = 0.0;
            if (i != fixed) {
                double p0 = p[i];
                p[i] = p0 + h;
                assert_int_equal(gpm_gpdm_set_params(&m, p), 0);
                assert_int_equal(gpm_gpdm_objective(&m, &fp, NULL), 0);
                p[i] = p0 - h;
                assert_int_equal(gpm_gpdm_set_params(&m, p), 0);
                assert_int_equal(gpm_gpdm_objective(&m, &fm, NULL), 0);
                p[i] = p0;
                gn = (fp - fm) / (2.0 * h);
            }
            e += (gn - g[i]) * (gn - g[i]);
            n2 += g[i] * g[i];
        }
        assert_int_equal(gpm_gpdm_set_params(&m, p), 0);
        printf("[ INFO     ] %s, M = 9: finite-difference gradient rel %.1e over %d parameters\n", gpm_approx_name(approx),
               sqrt(e / n2), np);
        assert_true(sqrt(e / n2) <= 1e-6);
        free(p);
        free(g);
        gpm_gpdm_destroy(&m);
    }
}

/* The sparse fit lowers its own objective, and a sparse problem refuses bad sizes. */
static void test_fit_and_errors(void **state)
{
    (void)state;
    gpm_gpdm_t m;
    problem(&m, 60, 4, 3, 1, GPM_APPROX_FITC, 12);
    gpm_gpdm_opts_t o;
    gpm_gpdm_opts_init(&o);
    o.iters = 30;
    o.verbosity = 0;
    gpm_gpdm_fit_t r;
    assert_int_equal(gpm_gpdm_fit(&m, &o, &r), 0);
    assert_true(r.f_end < r.f_start);
    gpm_gpdm_destroy(&m);
    gpm_mat_t Y;
    assert_int_equal(gpm_mat_init(&Y, 10, 2), 0);
    for (int i = 0; i < 20; i++) Y.data[i] = sin(i);
    assert_int_equal(gpm_gpdm_init_approx(&m, &Y, 1, NULL, 2, GPM_APPROX_DTC, 11), GPM_EUSAGE);
    gpm_gpdm_destroy(&m);
    assert_int_equal(gpm_gpdm_init_approx(&m, &Y, 1, NULL, 2, 7, 5), GPM_EUSAGE);
    gpm_gpdm_destroy(&m);
    gpm_mat_destroy(&Y);
}

int main(void)
{
    openblas_set_num_threads(1);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_equals_dense),
        cmocka_unit_test(test_fd),
        cmocka_unit_test(test_fit_and_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
