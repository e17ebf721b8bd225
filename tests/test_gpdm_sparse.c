/* test_gpdm_sparse.c: the GPDM objective with sparse GPs (gpdm.h approx, src/sgp.h): with the
 * inducing inputs at every training input (M = N for f_O, N - S for f_D) DTC and FITC give the
 * dense objective to 1e-8 and its gradient; with fewer inducing points the whole gradient (latent
 * points, hyperparameters, both inducing sets) matches finite differences; the balanced weight and
 * several sequences are covered; the held-out check's errors are the approximation's own, the
 * dense ones at M = N. */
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
/* The held-out check's errors (gpm_gpdm_holdout_errors, what the fit's stop scores): a sparse
 * problem's are its own approximation's leave-one-out errors, so with M = N (no jitter) they are
 * the dense ones, pooled and per sequence; the per-sequence means equal the brute-force ones from
 * the exact GP's residuals; the score is ln of the pooled two; and with fewer inducing points the
 * sparse errors are not the dense ones (the check does score the approximation). */
static void test_holdout_errors(void **state)
{
    (void)state;
    const int N = 36, D = 5, q = 3;
    gpm_sgp_set_jitter(0.0);
    for (int nseq = 1; nseq <= 3; nseq += 2) {
        gpm_gpdm_t d;
        problem(&d, N, D, q, nseq, GPM_APPROX_DENSE, 0);
        double ed[4], sc;
        assert_int_equal(gpm_gpdm_holdout_errors(&d, ed), 0);
        assert_int_equal(gpm_gpdm_holdout_score(&d, &sc), 0);
        assert_true(sc == log(ed[0]) + log(ed[1]));
        /* brute force per sequence, from the exact GP's leave-one-out residuals */
        gpm_kernel_t ko = {GPM_KERNEL_RBF, {d.theta[0], d.theta[1], d.theta[2], 0}};
        gpm_kernel_t kd = {GPM_KERNEL_LIN_RBF, {d.thetad[0], d.thetad[1], d.thetad[2], d.thetad[3]}};
        int M = N - nseq;
        gpm_mat_t Xin, Xout;
        assert_int_equal(gpm_mat_init(&Xin, M, q), 0);
        assert_int_equal(gpm_mat_init(&Xout, M, q), 0);
        int *pseq = malloc((size_t)M * sizeof *pseq), *rseq = malloc((size_t)N * sizeof *rseq);
        for (int s = 0, t = 0; s < nseq; s++) {
            int a = d.seq_start[s], b = s + 1 < nseq ? d.seq_start[s + 1] : N;
            for (int i = a; i < b; i++) rseq[i] = s;
            for (int i = a; i < b - 1; i++, t++) {
                pseq[t] = s;
                for (int c = 0; c < q; c++) {
                    GPM_AT(&Xin, t, c) = GPM_AT(&d.X, i, c);
                    GPM_AT(&Xout, t, c) = GPM_AT(&d.X, i + 1, c);
                }
            }
        }
        double ro[64], rd[64], nr[3] = {0}, dr[3] = {0}, ns[3] = {0}, ds[3] = {0}, br = 0, bs = 0;
        assert_int_equal(gpm_gp_residuals_sq(&ko, d.theta[2], &d.X, &d.Y, NULL, ro), 0);
        assert_int_equal(gpm_gp_residuals_sq(&kd, d.thetad[3], &Xin, &Xout, NULL, rd), 0);
        for (int i = 0; i < N; i++) {
            nr[rseq[i]] += ro[i];
            for (int c = 0; c < D; c++) dr[rseq[i]] += GPM_AT(&d.Y, i, c) * GPM_AT(&d.Y, i, c);
        }
        for (int t = 0; t < M; t++) {
            ns[pseq[t]] += rd[t];
            for (int c = 0; c < q; c++) ds[pseq[t]] += (GPM_AT(&Xout, t, c) - GPM_AT(&Xin, t, c)) * (GPM_AT(&Xout, t, c) - GPM_AT(&Xin, t, c));
        }
        for (int s = 0; s < nseq; s++) {
            br += nr[s] / dr[s] / nseq;
            bs += ns[s] / ds[s] / nseq;
        }
        assert_true(fabs(ed[2] - br) <= 1e-12 * br && fabs(ed[3] - bs) <= 1e-12 * bs);
        if (nseq > 1) assert_true(fabs(ed[2] - ed[0]) > 1e-6 * ed[0]); /* the mean over sequences is not the pooled ratio */
        for (int approx = GPM_APPROX_DTC; approx <= GPM_APPROX_VFE; approx++) {
            for (int nind = N; nind >= N / 3; nind -= N - N / 3) {
                gpm_gpdm_t s;
                problem(&s, N, D, q, nseq, approx, nind);
                double es[4], worst = 0;
                assert_int_equal(gpm_gpdm_holdout_errors(&s, es), 0);
                for (int k = 0; k < 4; k++) worst = fmax(worst, fabs(es[k] - ed[k]) / ed[k]);
                printf("[ INFO     ] %s, %d sequence(s), M = %d: held-out errors %.6g %.6g (per sequence %.6g %.6g), dense's %.6g %.6g "
                       "(%.6g %.6g): worst rel %.1e\n", gpm_approx_name(approx), nseq, nind, es[0], es[1], es[2], es[3], ed[0], ed[1], ed[2],
                       ed[3], worst);
                if (nind == N) assert_true(worst <= 1e-8);
                else assert_true(worst > 1e-6);
                gpm_gpdm_destroy(&s);
            }
        }
        free(pseq);
        free(rseq);
        gpm_mat_destroy(&Xin);
        gpm_mat_destroy(&Xout);
        gpm_gpdm_destroy(&d);
    }
    gpm_sgp_set_jitter(GPM_SGP_JITTER);
}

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
        cmocka_unit_test(test_holdout_errors),
        cmocka_unit_test(test_fit_and_errors),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
