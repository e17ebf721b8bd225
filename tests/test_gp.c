/* test_gp.c: covariance functions (values, gradients by finite differences, jittered Cholesky)
 * and GP regression (mean and variance against a direct dense solve, the inverse map). */
#include <stdarg.h>
#include <stddef.h>
#include <stdint.h>
#include <setjmp.h>
#include <cmocka.h>

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "gp.h"
#include "kernel.h"

/* Deterministic points: a 3-D curve with a little irregularity. */
static void points(gpm_mat_t *X, int n, int q, double phase)
{
    assert_int_equal(gpm_mat_init(X, n, q), 0);
    for (int i = 0; i < n; i++)
        for (int c = 0; c < q; c++) GPM_AT(X, i, c) = sin(0.37 * i + 1.3 * c + phase) + 0.01 * ((i * 7 + c * 3) % 5);
}

/* sum_ij G_ij K_ij for a fixed symmetric G: its gradient is what gpm_kernel_grad returns. */
static double contract(const gpm_kernel_t *k, const gpm_mat_t *X, const double *G, double *K)
{
    int n = X->rows;
    gpm_kernel_fill(k, X->data, X->ld, n, X->cols, 0.0, K, n, 0);
    double s = 0.0;
    for (int j = 0; j < n; j++)
        for (int i = j; i < n; i++) s += (i == j ? 1.0 : 2.0) * G[j * n + i] * K[j * n + i];
    return s;
}

static void check_kernel_grad(int type, int n, int q)
{
    gpm_kernel_t k = {type, {0.8, 1.7, 0.6, 9.0}};
    gpm_mat_t X;
    points(&X, n, q, 0.2);
    double *G = malloc((size_t)n * n * sizeof *G), *GK = malloc((size_t)n * n * sizeof *GK);
    double *K = malloc((size_t)n * n * sizeof *K), *s = malloc((size_t)n * sizeof *s);
    double *dX = calloc((size_t)n * q, sizeof *dX), dlt[4];
    assert_non_null(G);
    assert_non_null(GK);
    assert_non_null(K);
    assert_non_null(s);
    assert_non_null(dX);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < n; i++) G[j * n + i] = cos(0.3 * (i + j)) + (i == j ? 0.5 : 0.0);
    gpm_kernel_fill(&k, X.data, X.ld, n, q, 0.0, GK, n, 1);
    /* the upper triangle holds the noise-free RBF part */
    double var = type == GPM_KERNEL_RBF ? k.theta[1] : k.theta[2], w = type == GPM_KERNEL_RBF ? k.theta[0] : k.theta[1];
    double r2 = 0.0;
    for (int c = 0; c < q; c++) r2 += pow(GPM_AT(&X, 2, c) - GPM_AT(&X, 0, c), 2);
    assert_true(fabs(GK[2 * n + 0] - var * exp(-0.5 * w * r2)) < 1e-14);
    for (int j = 0; j < n; j++)
        for (int i = j; i < n; i++) GK[j * n + i] = G[j * n + i];
    gpm_kernel_grad(&k, X.data, X.ld, n, q, GK, n, s, dX, n, dlt);
    double h = 1e-6, e = 0.0, nrm = 0.0;
    for (int c = 0; c < q; c++)
        for (int i = 0; i < n; i++) {
            double x0 = GPM_AT(&X, i, c);
            GPM_AT(&X, i, c) = x0 + h;
            double fp = contract(&k, &X, G, K);
            GPM_AT(&X, i, c) = x0 - h;
            double fm = contract(&k, &X, G, K);
            GPM_AT(&X, i, c) = x0;
            double num = (fp - fm) / (2 * h), an = dX[c * n + i];
            e += (num - an) * (num - an);
            nrm += an * an;
        }
    int np = gpm_kernel_nparams(type);
    for (int t = 0; t < np; t++) {
        double t0 = k.theta[t];
        k.theta[t] = t0 * exp(h);
        double fp = contract(&k, &X, G, K);
        k.theta[t] = t0 * exp(-h);
        double fm = contract(&k, &X, G, K);
        k.theta[t] = t0;
        double num = (fp - fm) / (2 * h);
        e += (num - dlt[t]) * (num - dlt[t]);
        nrm += dlt[t] * dlt[t];
    }
    double rel = sqrt(e / nrm);
    printf("kernel type %d, n=%d q=%d: finite-difference gradient rel. error %.3g\n", type, n, q, rel);
    assert_true(rel < 1e-7);
    free(G);
    free(GK);
    free(K);
    free(s);
    free(dX);
    gpm_mat_destroy(&X);
}

static void test_kernel_grad(void **state)
{
    (void)state;
    check_kernel_grad(GPM_KERNEL_RBF, 9, 3);
    check_kernel_grad(GPM_KERNEL_LIN_RBF, 9, 3);
    check_kernel_grad(GPM_KERNEL_RBF, 150, 2);     /* crosses the 64-row tiles */
    check_kernel_grad(GPM_KERNEL_LIN_RBF, 150, 4);
}

static void test_kernel_values(void **state)
{
    (void)state;
    gpm_kernel_t k = {GPM_KERNEL_LIN_RBF, {0.9, 1.0, 0.1, exp(1.0)}};
    gpm_mat_t X;
    points(&X, 5, 3, 0.0);
    double K[25], C[25];
    gpm_kernel_fill(&k, X.data, X.ld, 5, 3, 0.0, K, 5, 0);
    gpm_kernel_cross(&k, X.data, X.ld, 5, X.data, X.ld, 5, 3, C, 5);
    for (int j = 0; j < 5; j++)
        for (int i = j; i < 5; i++) {
            double dot = 0.0, r2 = 0.0;
            for (int c = 0; c < 3; c++) {
                dot += GPM_AT(&X, i, c) * GPM_AT(&X, j, c);
                r2 += pow(GPM_AT(&X, i, c) - GPM_AT(&X, j, c), 2);
            }
            double want = 0.9 * dot + 0.1 * exp(-0.5 * r2) + (i == j ? exp(-1.0) : 0.0);
            assert_true(fabs(K[j * 5 + i] - want) < 1e-15);
            assert_true(fabs(C[j * 5 + i] - (want - (i == j ? exp(-1.0) : 0.0))) < 1e-15);
        }
    assert_true(fabs(gpm_kernel_diag(&k, X.data, X.ld, 3) - (C[0])) < 1e-15);
    gpm_kernel_t bad = {GPM_KERNEL_RBF, {1.0, 0.0, 1.0, 0.0}};
    assert_int_equal(gpm_kernel_check(&bad), GPM_EUSAGE);
    bad.type = 7;
    assert_int_equal(gpm_kernel_check(&bad), GPM_EUSAGE);
    assert_int_equal(gpm_kernel_nparams(GPM_KERNEL_RBF), 3);
    assert_int_equal(gpm_kernel_nparams(GPM_KERNEL_LIN_RBF), 4);
    gpm_mat_destroy(&X);
}

static void test_kernel_chol_jitter(void **state)
{
    (void)state;
    /* Identical points and negligible noise: K = 11' is singular, the jitter retry rescues it. */
    gpm_kernel_t k = {GPM_KERNEL_RBF, {1.0, 1.0, 1e300, 0.0}};
    gpm_mat_t X;
    assert_int_equal(gpm_mat_init(&X, 6, 2), 0);
    double K[36], logdet = NAN, jit = -1.0;
    assert_int_equal(gpm_kernel_chol(&k, X.data, X.ld, 6, 2, K, 6, 0, &logdet, &jit), 0);
    printf("singular kernel rescued with jitter %.3g, ln|K| = %.6g\n", jit, logdet);
    assert_true(jit > 0.0);
    assert_true(isfinite(logdet));
    /* a well-conditioned kernel needs none */
    k.theta[2] = 10.0;
    assert_int_equal(gpm_kernel_chol(&k, X.data, X.ld, 6, 2, K, 6, 0, &logdet, &jit), 0);
    assert_true(jit == 0.0);
    /* ln|11' + I/10| = ln(1 + 6*10) - 6 ln 10 */
    assert_true(fabs(logdet - (log(61.0) - 6.0 * log(10.0))) < 1e-12);
    /* non-finite entries: a clear numerical error */
    GPM_AT(&X, 0, 0) = 1e200;
    gpm_kernel_t kl = {GPM_KERNEL_LIN_RBF, {1.0, 1.0, 1.0, 10.0}};
    assert_int_equal(gpm_kernel_chol(&kl, X.data, X.ld, 6, 2, K, 6, 0, &logdet, &jit), GPM_ENUM);
    assert_non_null(strstr(gpm_last_error(), "not finite"));
    gpm_mat_destroy(&X);
}

/* Direct dense Gauss-Jordan solve, independent of LAPACK. */
static void solve(double *A, double *b, int n, int nrhs)
{
    for (int c = 0; c < n; c++) {
        int p = c;
        for (int r = c + 1; r < n; r++)
            if (fabs(A[c * n + r]) > fabs(A[c * n + p])) p = r;
        for (int j = 0; j < n; j++) {
            double t = A[j * n + c];
            A[j * n + c] = A[j * n + p];
            A[j * n + p] = t;
        }
        for (int j = 0; j < nrhs; j++) {
            double t = b[j * n + c];
            b[j * n + c] = b[j * n + p];
            b[j * n + p] = t;
        }
        for (int r = 0; r < n; r++) {
            if (r == c) continue;
            double f = A[c * n + r] / A[c * n + c];
            for (int j = 0; j < n; j++) A[j * n + r] -= f * A[j * n + c];
            for (int j = 0; j < nrhs; j++) b[j * n + r] -= f * b[j * n + c];
        }
    }
    for (int r = 0; r < n; r++)
        for (int j = 0; j < nrhs; j++) b[j * n + r] /= A[r * n + r];
}

static void test_gp_predict(void **state)
{
    (void)state;
    const int n = 25, q = 2, d = 3, m = 7;
    gpm_kernel_t k = {GPM_KERNEL_LIN_RBF, {0.3, 2.0, 1.5, 100.0}};
    gpm_mat_t X, T, Xs, mean;
    points(&X, n, q, 0.0);
    points(&Xs, m, q, 0.9);
    assert_int_equal(gpm_mat_init(&T, n, d), 0);
    for (int i = 0; i < n; i++)
        for (int j = 0; j < d; j++) GPM_AT(&T, i, j) = sin(GPM_AT(&X, i, 0) * (j + 1)) + GPM_AT(&X, i, 1);
    gpm_gp_t *gp;
    assert_int_equal(gpm_gp_init(&gp, &k, &X, &T), 0);
    int nn, qq, dd;
    gpm_gp_dims(gp, &nn, &qq, &dd);
    assert_int_equal(nn, n);
    assert_int_equal(qq, q);
    assert_int_equal(dd, d);
    double var[7];
    assert_int_equal(gpm_gp_predict(gp, &Xs, &mean, var), 0);
    /* direct: K^-1 [T, k*] by Gauss-Jordan on the full matrix */
    double *K = malloc(sizeof(double) * n * n), *R = malloc(sizeof(double) * n * (d + m)), *Ks = malloc(sizeof(double) * n * m);
    assert_non_null(K);
    assert_non_null(R);
    assert_non_null(Ks);
    gpm_kernel_fill(&k, X.data, X.ld, n, q, 0.0, K, n, 0);
    for (int j = 0; j < n; j++)
        for (int i = 0; i < j; i++) K[j * n + i] = K[i * n + j];
    gpm_kernel_cross(&k, X.data, X.ld, n, Xs.data, Xs.ld, m, q, Ks, n);
    for (int j = 0; j < d; j++)
        for (int i = 0; i < n; i++) R[j * n + i] = GPM_AT(&T, i, j);
    memcpy(R + n * d, Ks, sizeof(double) * n * m);
    solve(K, R, n, d + m);
    double worst_m = 0.0, worst_v = 0.0;
    for (int s = 0; s < m; s++) {
        for (int j = 0; j < d; j++) {
            double mu = 0.0;
            for (int i = 0; i < n; i++) mu += Ks[s * n + i] * R[j * n + i];
            worst_m = fmax(worst_m, fabs(mu - GPM_AT(&mean, s, j)));
        }
        double v = gpm_kernel_diag(&k, Xs.data + s, Xs.ld, q);
        for (int i = 0; i < n; i++) v -= Ks[s * n + i] * R[(d + s) * n + i];
        worst_v = fmax(worst_v, fabs(v - var[s]));
        /* single-point path agrees exactly enough */
        double mu1[3], v1, work[25];
        assert_int_equal(gpm_gp_predict1(gp, Xs.data + s, Xs.ld, mu1, &v1, work), 0);
        for (int j = 0; j < d; j++) assert_true(fabs(mu1[j] - GPM_AT(&mean, s, j)) < 1e-12);
        assert_true(fabs(v1 - var[s]) < 1e-12);
    }
    printf("GP prediction vs direct solve: mean %.3g, variance %.3g max abs difference\n", worst_m, worst_v);
    assert_true(worst_m < 1e-9);
    assert_true(worst_v < 1e-9);
    /* far from the data the variance returns to the prior, the RBF part of the mean vanishes */
    gpm_mat_t far;
    assert_int_equal(gpm_mat_init(&far, 1, q), 0);
    GPM_AT(&far, 0, 0) = 50.0;
    gpm_mat_t fm;
    double fv;
    gpm_kernel_t kr = {GPM_KERNEL_RBF, {2.0, 1.5, 100.0, 0.0}};
    gpm_gp_t *gr;
    assert_int_equal(gpm_gp_init(&gr, &kr, &X, &T), 0);
    assert_int_equal(gpm_gp_predict(gr, &far, &fm, &fv), 0);
    assert_true(fabs(fv - 1.5) < 1e-12);
    assert_true(fabs(GPM_AT(&fm, 0, 0)) < 1e-12);
    /* wrong input width */
    gpm_mat_t bad;
    assert_int_equal(gpm_mat_init(&bad, 2, 5), 0);
    gpm_mat_destroy(&fm);
    assert_int_equal(gpm_gp_predict(gp, &bad, &fm, NULL), GPM_EUSAGE);
    gpm_mat_destroy(&bad);
    gpm_mat_destroy(&fm);
    gpm_mat_destroy(&far);
    gpm_gp_destroy(gr);
    gpm_gp_destroy(gp);
    gpm_gp_destroy(NULL);
    free(K);
    free(R);
    free(Ks);
    gpm_mat_destroy(&X);
    gpm_mat_destroy(&T);
    gpm_mat_destroy(&Xs);
    gpm_mat_destroy(&mean);
}

static int cmp_double(const void *a, const void *b)
{
    double x = *(const double *)a, y = *(const double *)b;
    return x < y ? -1 : x > y;
}

static void test_inverse_map(void **state)
{
    (void)state;
    /* poses: a 12-D smooth function of a 2-D latent curve */
    const int n = 60, q = 2, D = 12;
    gpm_mat_t X, Y;
    points(&X, n, q, 0.4);
    assert_int_equal(gpm_mat_init(&Y, n, D), 0);
    for (int i = 0; i < n; i++)
        for (int d = 0; d < D; d++) GPM_AT(&Y, i, d) = 10.0 * sin(GPM_AT(&X, i, d % q) * (1 + d / q) + d);
    double med;
    assert_int_equal(gpm_gp_median_sqdist(&Y, &med), 0);
    double *all = malloc(sizeof(double) * n * (n - 1) / 2);
    assert_non_null(all);
    int c = 0;
    for (int j = 0; j < n; j++)
        for (int i = j + 1; i < n; i++) {
            double s = 0.0;
            for (int d = 0; d < D; d++) s += pow(GPM_AT(&Y, i, d) - GPM_AT(&Y, j, d), 2);
            all[c++] = s;
        }
    qsort(all, (size_t)c, sizeof *all, cmp_double);
    assert_true(med == all[c / 2]);
    gpm_gp_t *inv;
    assert_int_equal(gpm_gp_init_inverse(&inv, &Y, &X, 0.0), 0);
    gpm_mat_t P;
    assert_int_equal(gpm_gp_predict(inv, &Y, &P, NULL), 0);
    double worst = 0.0, spread = 0.0;
    for (int i = 0; i < n; i++)
        for (int k = 0; k < q; k++) {
            worst = fmax(worst, fabs(GPM_AT(&P, i, k) - GPM_AT(&X, i, k)));
            spread = fmax(spread, fabs(GPM_AT(&X, i, k)));
        }
    printf("inverse map at the training poses: max latent error %.3g (latent range %.3g), gamma = 1/%.4g\n",
           worst, spread, med);
    assert_true(worst < 0.05 * spread);
    gpm_gp_destroy(inv);
    /* all poses equal: no width can be set from the data */
    gpm_mat_t Z;
    assert_int_equal(gpm_mat_init(&Z, 4, 3), 0);
    gpm_mat_t XZ;
    assert_int_equal(gpm_mat_init(&XZ, 4, 2), 0);
    assert_int_equal(gpm_gp_init_inverse(&inv, &Z, &XZ, 0.0), GPM_EDATA);
    assert_null(inv);
    gpm_mat_destroy(&Z);
    gpm_mat_destroy(&XZ);
    gpm_mat_destroy(&P);
    free(all);
    gpm_mat_destroy(&X);
    gpm_mat_destroy(&Y);
}

int main(void)
{
    const struct CMUnitTest tests[] = {
        cmocka_unit_test(test_kernel_values),
        cmocka_unit_test(test_kernel_grad),
        cmocka_unit_test(test_kernel_chol_jitter),
        cmocka_unit_test(test_gp_predict),
        cmocka_unit_test(test_inverse_map),
    };
    return cmocka_run_group_tests(tests, NULL, NULL);
}
