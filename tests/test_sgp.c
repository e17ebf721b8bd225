/* test_sgp.c: the DTC and FITC terms of src/sgp.h: with the inducing inputs at the training inputs
 * they equal the exact GP term (to 1e-8 relative); with fewer inducing points they equal the same
 * formulas evaluated directly with n x n matrices; their gradients with respect to the inputs, the
 * inducing inputs and the log hyperparameters match central finite differences; the posterior
 * (beta, C) gives the dense predictive mean and variance when U = X; the residuals (in sample and
 * leave-one-out) equal brute-force ones on the explicit approximate covariance. */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <cblas.h>
#include <lapacke.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gp.h"
#include "sgp.h"

static void points(double *X, int n, int q, double phase)
{
    for (int i = 0; i < n; i++)
        for (int c = 0; c < q; c++) X[c * n + i] = sin(0.37 * i + 1.3 * c + phase) + 0.01 * ((i * 7 + c * 3) % 5);
}

/* F = c ln|K| + 1/2 sum_d s_d^2 t_d' K^-1 t_d with K given in full (n x n, destroyed). */
static double dense_F(double *K, int n, const double *T, int d, double c, const double *scale)
{
    assert_int_equal(LAPACKE_dpotrf(LAPACK_COL_MAJOR, 'L', n, K, n), 0);
    double ld = 0.0;
    for (int i = 0; i < n; i++) ld += 2.0 * log(K[i * n + i]);
    double *a = malloc((size_t)n * (size_t)d * sizeof *a);
    memcpy(a, T, (size_t)n * (size_t)d * sizeof *a);
    assert_int_equal(LAPACKE_dpotrs(LAPACK_COL_MAJOR, 'L', n, d, K, n, a, n), 0);
    double quad = 0.0;
    for (int e = 0; e < d; e++) quad += scale[e] * scale[e] * cblas_ddot(n, T + e * n, 1, a + e * n, 1);
    free(a);
    return c * ld + 0.5 * quad;
}

/* The approximation written out: K = K_fu K_uu^-1 K_uf + Lambda. */
static void explicit_K(const gpm_kernel_t *k, int approx, const double *X, int n, const double *U, int m, int q, double *K)
{
    double *Kuu = malloc((size_t)m * m * sizeof *Kuu), *Kuf = malloc((size_t)m * n * sizeof *Kuf);
    double *S = malloc((size_t)m * n * sizeof *S);
    gpm_kernel_cross(k, U, m, m, U, m, m, q, Kuu, m);
    gpm_kernel_cross(k, U, m, m, X, n, n, q, Kuf, m);
    memcpy(S, Kuf, (size_t)m * n * sizeof *S);
    assert_int_equal(LAPACKE_dposv(LAPACK_COL_MAJOR, 'L', m, n, Kuu, m, S, m), 0);
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, n, n, m, 1.0, Kuf, m, S, m, 0.0, K, n);
    double s2 = 1.0 / k->theta[k->type == GPM_KERNEL_LIN_RBF ? 3 : 2];
    for (int i = 0; i < n; i++) {
        double l = s2;
        if (approx == GPM_APPROX_FITC) l += gpm_kernel_diag(k, X + i, n, q) - K[i * n + i];
        K[i * n + i] += l;
    }
    free(Kuu);
    free(Kuf);
    free(S);
}

static double sparse_F(gpm_sgp_t *s, const gpm_kernel_t *k, int approx, const double *X, int n, const double *U, int m,
                       const double *T, int d, double c, const double *scale)
{
    double ld;
    assert_int_equal(gpm_sgp_factor(s, k, approx, X, n, U, m, T, n, &ld), 0);
    const double *a = gpm_sgp_alpha(s);
    double quad = 0.0;
    for (int e = 0; e < d; e++) quad += scale[e] * scale[e] * cblas_ddot(n, T + e * n, 1, a + e * n, 1);
    return c * ld + 0.5 * quad;
}

static const gpm_kernel_t kobs = {GPM_KERNEL_RBF, {0.8, 1.3, 30.0, 0.0}};
static const gpm_kernel_t kdyn = {GPM_KERNEL_LIN_RBF, {0.7, 0.9, 0.4, 25.0}};

/* Inputs, inducing inputs and targets of the tests with fewer inducing points. */
static void inputs(double *X, int n, double *U, int m, int q, double *T, int d)
{
    points(X, n, q, 0.3);
    points(U, m, q, 1.9);
    for (int i = 0; i < n * d; i++) T[i] = sin(0.13 * i) + 0.05 * (i % 4);
}

/* M = N inducing points at the training inputs: the exact GP term. */
static void test_equals_dense_at_m_eq_n(void **state)
{
    (void)state;
    const int n = 30, q = 3, d = 4;
    double X[30 * 3], T[30 * 4], scale[4] = {1.0, 0.5, 2.0, 1.5}, c = 0.5 * d;
    double *K = malloc((size_t)n * n * sizeof *K);
    points(X, n, q, 0.1);
    for (int i = 0; i < n * d; i++) T[i] = cos(0.21 * i) + 0.1 * (i % 3);
    for (int t = 0; t < 2; t++) {
        const gpm_kernel_t *k = t ? &kdyn : &kobs;
        gpm_kernel_fill(k, X, n, n, q, 0.0, K, n, 0);
        for (int j = 0; j < n; j++)
            for (int i = 0; i < j; i++) K[j * n + i] = K[i * n + j];
        double fd = dense_F(K, n, T, d, c, scale);
        for (int approx = GPM_APPROX_DTC; approx <= GPM_APPROX_VFE; approx++) {
            gpm_sgp_t *s;
            assert_int_equal(gpm_sgp_init(&s, n, n, q, d), 0);
            double fs = sparse_F(s, k, approx, X, n, X, n, T, d, c, scale);
            printf("[ INFO     ] %s kernel %d, M = N: sparse %.15g dense %.15g (rel %.2e)\n", gpm_approx_name(approx), k->type, fs, fd,
                   fabs(fs - fd) / fabs(fd));
            assert_true(fabs(fs - fd) <= 1e-8 * fabs(fd));
            gpm_sgp_destroy(s);
        }
    }
    free(K);
}

/* Fewer inducing points: the same formulas with n x n matrices. */
static void test_equals_explicit(void **state)
{
    (void)state;
    const int n = 40, m = 9, q = 3, d = 3;
    double X[40 * 3], U[9 * 3], T[40 * 3], scale[3] = {1.0, 0.7, 1.2};
    double *K = malloc((size_t)n * n * sizeof *K);
    inputs(X, n, U, m, q, T, d);
    for (int t = 0; t < 2; t++) {
        const gpm_kernel_t *k = t ? &kdyn : &kobs;
        for (int approx = GPM_APPROX_DTC; approx <= GPM_APPROX_VFE; approx++) {
            gpm_sgp_t *s;
            assert_int_equal(gpm_sgp_init(&s, n, m, q, d), 0);
            double fs = sparse_F(s, k, approx, X, n, U, m, T, d, 1.5, scale);
            explicit_K(k, approx, X, n, U, m, q, K);
            /* VFE: c tr(K_ff - Q) / sigma^2 on top of DTC's term (K's diagonal is q_ii + sigma^2) */
            double prec = k->theta[k->type == GPM_KERNEL_LIN_RBF ? 3 : 2], tr = 0.0;
            for (int i = 0; i < n && approx == GPM_APPROX_VFE; i++) tr += gpm_kernel_diag(k, X + i, n, q) + 1.0 / prec - K[i * n + i];
            double fe = dense_F(K, n, T, d, 1.5, scale) + 1.5 * tr * prec;
            assert_true(fabs(fs - fe) <= 1e-9 * (1.0 + fabs(fe)));
            gpm_sgp_destroy(s);
        }
    }
    free(K);
}

static void check_grad(const gpm_kernel_t *k0, int approx)
{
    const int n = 25, m = 7, q = 2, d = 3;
    double X[25 * 2], U[7 * 2], T[25 * 3], scale[3] = {1.0, 0.6, 1.4}, c = 1.5;
    double dX[25 * 2] = {0}, dU[7 * 2] = {0}, dlt[4];
    points(X, n, q, 0.5);
    points(U, m, q, 2.2);
    for (int i = 0; i < n * d; i++) T[i] = cos(0.29 * i) + 0.02 * (i % 5);
    gpm_sgp_t *s;
    assert_int_equal(gpm_sgp_init(&s, n, m, q, d), 0);
    gpm_kernel_t k = *k0;
    gpm_sgp_set_jitter(1e-3); /* the jitter follows mean diag(K_uu): its gradient must too (large, to show) */
    sparse_F(s, &k, approx, X, n, U, m, T, d, c, scale);
    assert_int_equal(gpm_sgp_grad(s, c, scale, dX, n, dU, m, dlt), 0);
    const double h = 1e-6;
    double maxerr = 0.0, maxg = 0.0;
    /* each input and inducing coordinate */
    for (int w = 0; w < 2; w++) {
        double *v = w ? U : X, *g = w ? dU : dX;
        int len = (w ? m : n) * q;
        for (int i = 0; i < len; i++) {
            double v0 = v[i];
            v[i] = v0 + h;
            double fp = sparse_F(s, &k, approx, X, n, U, m, T, d, c, scale);
            v[i] = v0 - h;
            double fm = sparse_F(s, &k, approx, X, n, U, m, T, d, c, scale);
            v[i] = v0;
            double fdv = (fp - fm) / (2 * h);
            if (fabs(fdv - g[i]) > maxerr) maxerr = fabs(fdv - g[i]);
            if (fabs(g[i]) > maxg) maxg = fabs(g[i]);
        }
    }
    int np = gpm_kernel_nparams(k.type);
    for (int p = 0; p < np; p++) {
        double t0 = k.theta[p];
        k.theta[p] = t0 * exp(h);
        double fp = sparse_F(s, &k, approx, X, n, U, m, T, d, c, scale);
        k.theta[p] = t0 * exp(-h);
        double fm = sparse_F(s, &k, approx, X, n, U, m, T, d, c, scale);
        k.theta[p] = t0;
        double fdv = (fp - fm) / (2 * h);
        if (fabs(fdv - dlt[p]) > maxerr) maxerr = fabs(fdv - dlt[p]);
        if (fabs(dlt[p]) > maxg) maxg = fabs(dlt[p]);
    }
    printf("[ INFO     ] %s kernel %d: max |analytic - finite difference| %.2e of max |grad| %.2e\n", gpm_approx_name(approx),
           k.type, maxerr, maxg);
    assert_true(maxerr <= 1e-6 * (1.0 + maxg));
    gpm_sgp_set_jitter(0.0);
    gpm_sgp_destroy(s);
}

static void test_grad_fd(void **state)
{
    (void)state;
    check_grad(&kobs, GPM_APPROX_DTC);
    check_grad(&kobs, GPM_APPROX_FITC);
    check_grad(&kdyn, GPM_APPROX_DTC);
    check_grad(&kdyn, GPM_APPROX_FITC);
    check_grad(&kobs, GPM_APPROX_VFE);
    check_grad(&kdyn, GPM_APPROX_VFE);
}

/* U = X: the posterior's mean and variance are the dense GP's. */
static void test_posterior_dense(void **state)
{
    (void)state;
    const int n = 20, q = 3, d = 2;
    gpm_mat_t Xm, Tm, mean = GPM_MAT_INIT, xs;
    assert_int_equal(gpm_mat_init(&Xm, n, q), 0);
    assert_int_equal(gpm_mat_init(&Tm, n, d), 0);
    assert_int_equal(gpm_mat_init(&xs, 3, q), 0);
    points(Xm.data, n, q, 0.4);
    points(xs.data, 3, q, 0.77);
    for (int i = 0; i < n * d; i++) Tm.data[i] = sin(0.4 * i);
    gpm_gp_t *gp;
    assert_int_equal(gpm_gp_init(&gp, &kobs, &Xm, &Tm), 0);
    double var[3];
    assert_int_equal(gpm_gp_predict(gp, &xs, &mean, var), 0);
    gpm_sgp_t *s;
    assert_int_equal(gpm_sgp_init(&s, n, n, q, d), 0);
    double ld, beta[20 * 2], C[20 * 20], kx[20];
    assert_int_equal(gpm_sgp_factor(s, &kobs, GPM_APPROX_FITC, Xm.data, n, Xm.data, n, Tm.data, n, &ld), 0);
    assert_int_equal(gpm_sgp_posterior(s, beta, C), 0);
    for (int t = 0; t < 3; t++) {
        gpm_kernel_cross(&kobs, Xm.data, n, n, xs.data + t, 3, 1, q, kx, n);
        for (int e = 0; e < d; e++) assert_true(fabs(cblas_ddot(n, kx, 1, beta + e * n, 1) - GPM_AT(&mean, t, e)) < 1e-8);
        double Ck[20];
        cblas_dgemv(CblasColMajor, CblasNoTrans, n, n, 1.0, C, n, kx, 1, 0.0, Ck, 1);
        double v = gpm_kernel_diag(&kobs, xs.data + t, 3, q) - cblas_ddot(n, kx, 1, Ck, 1);
        assert_true(fabs(v - var[t]) < 1e-8);
    }
    gpm_sgp_destroy(s);
    gpm_gp_destroy(gp);
    gpm_mat_destroy(&Xm);
    gpm_mat_destroy(&Tm);
    gpm_mat_destroy(&xs);
    gpm_mat_destroy(&mean);
}

/* gpm_sgp_residuals against brute force on the explicit K = Q + Lambda: held out, each row
 * predicted from the other n - 1 by conditioning the (n - 1) x (n - 1) joint, and in sample, the
 * posterior mean (gpm_sgp_posterior's beta) at the training inputs. */
static void test_residuals(void **state)
{
    (void)state;
    const int n = 25, m = 7, q = 3, d = 2;
    double X[25 * 3], U[7 * 3], T[25 * 2], fit[25], loo[25], beta[7 * 2], C[7 * 7];
    double *K = malloc((size_t)n * n * sizeof *K), *S = malloc((size_t)n * n * sizeof *S), kfu[7];
    inputs(X, n, U, m, q, T, d);
    for (int t = 0; t < 2; t++) {
        const gpm_kernel_t *k = t ? &kdyn : &kobs;
        for (int approx = GPM_APPROX_DTC; approx <= GPM_APPROX_VFE; approx++) {
            gpm_sgp_t *s;
            double ld, e_loo = 0.0, e_fit = 0.0;
            assert_int_equal(gpm_sgp_init(&s, n, m, q, d), 0);
            assert_int_equal(gpm_sgp_factor(s, k, approx, X, n, U, m, T, n, &ld), 0);
            assert_int_equal(gpm_sgp_residuals(s, fit, loo), 0);
            assert_int_equal(gpm_sgp_posterior(s, beta, C), 0);
            explicit_K(k, approx, X, n, U, m, q, K);
            for (int i = 0; i < n; i++) {
                /* the joint without row i, and its cross-covariance with row i */
                int r = 0;
                double kx[25], rhs[25 * 2];
                for (int a = 0; a < n; a++) {
                    if (a == i) continue;
                    int c2 = 0;
                    for (int b = 0; b < n; b++)
                        if (b != i) S[c2++ * (n - 1) + r] = K[b * n + a];
                    kx[r] = K[i * n + a];
                    for (int e = 0; e < d; e++) rhs[e * (n - 1) + r] = T[e * n + a];
                    r++;
                }
                assert_int_equal(LAPACKE_dposv(LAPACK_COL_MAJOR, 'L', n - 1, d, S, n - 1, rhs, n - 1), 0);
                double r2 = 0.0, f2 = 0.0;
                gpm_kernel_cross(k, U, m, m, X + i, n, 1, q, kfu, m);
                for (int e = 0; e < d; e++) {
                    double mu = cblas_ddot(n - 1, kx, 1, rhs + e * (n - 1), 1) - T[e * n + i];
                    double mf = cblas_ddot(m, kfu, 1, beta + e * m, 1) - T[e * n + i];
                    r2 += mu * mu;
                    f2 += mf * mf;
                }
                e_loo = fmax(e_loo, fabs(loo[i] - r2) / (r2 + 1e-300));
                e_fit = fmax(e_fit, fabs(fit[i] - f2) / (f2 + 1e-300));
            }
            printf("[ INFO     ] %s kernel %d: residuals vs brute force, held out %.1e, in sample %.1e (relative, worst row)\n",
                   gpm_approx_name(approx), k->type, e_loo, e_fit);
            assert_true(e_loo <= 1e-7);
            assert_true(e_fit <= 1e-7);
            gpm_sgp_destroy(s);
        }
    }
    free(K);
    free(S);
}

int main(void)
{
    /* the formulas exactly: the tests compare with n x n matrices that carry no jitter (the
     * default jitter's effect is test_gpdm_sparse's) */
    gpm_sgp_set_jitter(0.0);
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_equals_dense_at_m_eq_n),
        cmocka_unit_test(test_equals_explicit),
        cmocka_unit_test(test_grad_fd),
        cmocka_unit_test(test_posterior_dense),
        cmocka_unit_test(test_residuals),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
