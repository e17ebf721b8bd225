/* sgp.c: DTC and FITC likelihood terms and their gradients (sgp.h), by the matrix inversion lemma. */
#include "sgp.h"

#include <cblas.h>
#include <lapacke.h>
#include <math.h>
#include <stdlib.h>
#include <string.h>

struct gpm_sgp {
    int n, m, q, d;
    /* the last factor */
    gpm_kernel_t k;
    int approx;
    double jit_rel; /* the jitter K_uu got, over mean diag(K_uu) */
    const double *X, *U, *T;
    int ldx, ldu, ldt;
    double *V;     /* m x n: L_uu^-1 K_uf */
    double *Kuf;   /* m x n: K_uf itself, kept for the gradient pass (no second round of exp()) */
    double *Luu;   /* m x m: Cholesky factor of K_uu (+ jitter) */
    double *LB;    /* m x m: Cholesky factor of B = I + V Lambda^-1 V' */
    /* Their inverses: the m x n triangular products are dtrmm calls with these, which OpenBLAS
     * runs about 4x faster than dtrsm with the factors (m = 256, n = 8000, one thread). */
    double *Luinv, *LBinv;
    double *lam;   /* n: Lambda */
    double *alpha; /* n x d: K^-1 T */
    double *Cm;    /* m x d: B^-1 V Lambda^-1 T */
    /* gradient scratch */
    double *E;     /* m x n: L_B^-1 V, then L_uu^-T B^-1 V */
    double *P;     /* m x n: K_uu^-1 K_uf = L_uu^-T V */
    double *H;     /* m x n: (G P')' = P G (minus P diag(g) for FITC), laid out like V and P */
    double *At;    /* n x d: alpha S */
    double *Pa;    /* m x d: P alpha S */
    double *Guu;   /* m x m */
    double *g;     /* n: diag(G) */
};

static const char *const approx_names[] = {"dense", "dtc", "fitc", "vfe", "auto"};

const char *gpm_approx_name(int approx)
{
    return approx >= 0 && approx <= GPM_APPROX_AUTO ? approx_names[approx] : NULL;
}

int gpm_approx_parse(const char *name)
{
    for (int i = 0; i <= GPM_APPROX_AUTO; i++)
        if (strcmp(name, approx_names[i]) == 0) return i;
    return -1;
}

size_t gpm_sgp_bytes(int n, int m, int q, int d)
{
    double N = n, M = m, D = d;
    (void)q;
    return (size_t)(8.0 * (5.0 * N * M + 5.0 * M * M + 2.0 * N * D + 2.0 * M * D + 2.0 * N));
}

void gpm_sgp_destroy(gpm_sgp_t *s)
{
    if (!s) return;
    free(s->V);
    free(s->Kuf);
    free(s->Luu);
    free(s->LB);
    free(s->Luinv);
    free(s->LBinv);
    free(s->lam);
    free(s->alpha);
    free(s->Cm);
    free(s->E);
    free(s->P);
    free(s->H);
    free(s->At);
    free(s->Pa);
    free(s->Guu);
    free(s->g);
    free(s);
}

int gpm_sgp_init(gpm_sgp_t **out, int n, int m, int q, int d)
{
    *out = NULL;
    if (n < 1 || m < 1 || q < 1 || d < 1)
        return gpm_error(GPM_EUSAGE, "sparse GP: need n, m, q, d >= 1, found %d, %d, %d, %d", n, m, q, d);
    gpm_sgp_t *s = gpm_calloc(1, sizeof *s);
    if (!s) return GPM_ENOMEM;
    size_t N = (size_t)n, M = (size_t)m, D = (size_t)d;
    s->n = n;
    s->m = m;
    s->q = q;
    s->d = d;
    s->V = gpm_malloc(M * N, sizeof(double));
    s->Kuf = gpm_malloc(M * N, sizeof(double));
    s->Luu = gpm_malloc(M * M, sizeof(double));
    s->LB = gpm_malloc(M * M, sizeof(double));
    s->Luinv = gpm_malloc(M * M, sizeof(double));
    s->LBinv = gpm_malloc(M * M, sizeof(double));
    s->lam = gpm_malloc(N, sizeof(double));
    s->alpha = gpm_malloc(N * D, sizeof(double));
    s->Cm = gpm_malloc(M * D, sizeof(double));
    s->E = gpm_malloc(M * N, sizeof(double));
    s->P = gpm_malloc(M * N, sizeof(double));
    s->H = gpm_malloc(N * M, sizeof(double));
    s->At = gpm_malloc(N * D, sizeof(double));
    s->Pa = gpm_malloc(M * D, sizeof(double));
    s->Guu = gpm_malloc(M * M, sizeof(double));
    s->g = gpm_malloc(N, sizeof(double));
    if (!s->V || !s->Kuf || !s->Luu || !s->LB || !s->Luinv || !s->LBinv || !s->lam || !s->alpha || !s->Cm || !s->E || !s->P || !s->H || !s->At || !s->Pa ||
        !s->Guu || !s->g) {
        gpm_sgp_destroy(s);
        return GPM_ENOMEM;
    }
    *out = s;
    return 0;
}

const double *gpm_sgp_alpha(const gpm_sgp_t *s) { return s->alpha; }

static double noise_var(const gpm_kernel_t *k)
{
    return 1.0 / k->theta[k->type == GPM_KERNEL_LIN_RBF ? 3 : 2];
}

/* inv = the inverse of the lower triangular factor L (m x m), its upper half zero. */
static int tri_inverse(const double *L, int m, double *inv)
{
    memcpy(inv, L, (size_t)m * (size_t)m * sizeof(double));
    for (int j = 1; j < m; j++) memset(inv + (size_t)j * (size_t)m, 0, (size_t)j * sizeof(double));
    lapack_int info = LAPACKE_dtrtri_work(LAPACK_COL_MAJOR, 'L', 'N', m, inv, m);
    return info == 0 ? 0 : gpm_error(GPM_ENUM, "sparse GP: triangular inverse failed (info=%d)", (int)info);
}

static double jitter_rel = GPM_SGP_JITTER;

void gpm_sgp_set_jitter(double rel) { jitter_rel = rel >= 0.0 && isfinite(rel) ? rel : GPM_SGP_JITTER; }

/* K_uu's Cholesky factor with the fixed jitter (sgp.h), x10 per retry where even that fails. */
static int chol_uu(gpm_sgp_t *s)
{
    const int m = s->m;
    double *tmp = s->LB; /* free until B is formed */
    gpm_kernel_cross(&s->k, s->U, s->ldu, m, s->U, s->ldu, m, s->q, tmp, m);
    double md = 0.0;
    for (int a = 0; a < m; a++) md += tmp[(size_t)a * (size_t)m + (size_t)a];
    md /= m;
    double jit = jitter_rel * md;
    for (int tries = 0; tries <= 5; tries++) {
        memcpy(s->Luu, tmp, (size_t)m * (size_t)m * sizeof(double));
        for (int a = 0; a < m; a++) s->Luu[(size_t)a * (size_t)m + (size_t)a] += jit;
        if (LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'L', m, s->Luu, m) == 0) {
            if (tries > 0) gpm_log(GPM_LOG_DEBUG, "sparse GP: inducing kernel needed jitter %g", jit);
            s->jit_rel = md > 0.0 ? jit / md : 0.0;
            return 0;
        }
        jit = jit == 0.0 ? 1e-8 * md : jit * 10.0;
    }
    return gpm_error(GPM_ENUM, "sparse GP: inducing-point kernel not positive definite (jitter=%g)", jit / 10.0);
}

int gpm_sgp_factor(gpm_sgp_t *s, const gpm_kernel_t *k, int approx, const double *X, int ldx, const double *U,
                   int ldu, const double *T, int ldt, double *logdet)
{
    int rc = gpm_kernel_check(k);
    if (rc < 0) return rc;
    if (!GPM_APPROX_IS_SPARSE(approx))
        return gpm_error(GPM_EUSAGE, "sparse GP: approximation must be dtc, fitc or vfe, found %d", approx);
    const int n = s->n, m = s->m, q = s->q, d = s->d;
    s->k = *k;
    s->approx = approx;
    s->X = X;
    s->U = U;
    s->T = T;
    s->ldx = ldx;
    s->ldu = ldu;
    s->ldt = ldt;
    if ((rc = chol_uu(s)) < 0 || (rc = tri_inverse(s->Luu, m, s->Luinv)) < 0) return rc;
    gpm_kernel_cross(k, U, ldu, m, X, ldx, n, q, s->Kuf, m);
    memcpy(s->V, s->Kuf, (size_t)m * (size_t)n * sizeof(double));
    cblas_dtrmm(CblasColMajor, CblasLeft, CblasLower, CblasNoTrans, CblasNonUnit, m, n, 1.0, s->Luinv, m, s->V, m);
    double s2 = noise_var(k), ld = 0.0, tr = 0.0;
    for (int i = 0; i < n; i++) {
        double l = s2;
        if (approx != GPM_APPROX_DTC) {
            const double *vi = s->V + (size_t)i * (size_t)m;
            /* k_ii - q_ii >= 0 in exact arithmetic; rounding may leave it a hair below */
            double r = gpm_kernel_diag(k, X + i, ldx, q) - cblas_ddot(m, vi, 1, vi, 1);
            r = r > 0.0 ? r : 0.0;
            if (approx == GPM_APPROX_FITC) l += r;
            else tr += r;
        }
        s->lam[i] = l;
        ld += log(l);
    }
    ld += tr / s2;
    /* B = I + (V Lambda^-1/2)(V Lambda^-1/2)' */
    for (int i = 0; i < n; i++) {
        double sc = 1.0 / sqrt(s->lam[i]);
        const double *vi = s->V + (size_t)i * (size_t)m;
        double *ei = s->E + (size_t)i * (size_t)m;
        for (int a = 0; a < m; a++) ei[a] = vi[a] * sc;
    }
    cblas_dsyrk(CblasColMajor, CblasLower, CblasNoTrans, m, n, 1.0, s->E, m, 0.0, s->LB, m);
    for (int a = 0; a < m; a++) s->LB[(size_t)a * (size_t)m + (size_t)a] += 1.0;
    lapack_int info = LAPACKE_dpotrf_work(LAPACK_COL_MAJOR, 'L', m, s->LB, m);
    if (info != 0) return gpm_error(GPM_ENUM, "sparse GP: I + V Lambda^-1 V' not positive definite (info=%d)", (int)info);
    if ((rc = tri_inverse(s->LB, m, s->LBinv)) < 0) return rc;
    for (int a = 0; a < m; a++) ld += 2.0 * log(s->LB[(size_t)a * (size_t)m + (size_t)a]);
    /* alpha = Lambda^-1 (T - V' B^-1 V Lambda^-1 T) */
    for (int c = 0; c < d; c++)
        for (int i = 0; i < n; i++) s->alpha[(size_t)c * (size_t)n + (size_t)i] = T[(size_t)c * (size_t)ldt + (size_t)i] / s->lam[i];
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, m, d, n, 1.0, s->V, m, s->alpha, n, 0.0, s->Cm, m);
    info = LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'L', m, d, s->LB, m, s->Cm, m);
    if (info != 0) return gpm_error(GPM_ENUM, "sparse GP: dpotrs failed (info=%d)", (int)info);
    for (int c = 0; c < d; c++)
        for (int i = 0; i < n; i++) s->alpha[(size_t)c * (size_t)n + (size_t)i] = T[(size_t)c * (size_t)ldt + (size_t)i];
    cblas_dgemm(CblasColMajor, CblasTrans, CblasNoTrans, n, d, m, -1.0, s->V, m, s->Cm, m, 1.0, s->alpha, n);
    for (int c = 0; c < d; c++)
        for (int i = 0; i < n; i++) s->alpha[(size_t)c * (size_t)n + (size_t)i] /= s->lam[i];
    if (!isfinite(ld)) return gpm_error(GPM_ENUM, "sparse GP: log-determinant is not finite");
    *logdet = ld;
    return 0;
}

/* diag(K^-1)_i = 1/l_i - |L_B^-1 v_i|^2 / l_i^2, with E = L_B^-1 V left in s->E. */
static void diag_inverse(gpm_sgp_t *s, double *out)
{
    const int n = s->n, m = s->m;
    memcpy(s->E, s->V, (size_t)m * (size_t)n * sizeof(double));
    cblas_dtrmm(CblasColMajor, CblasLeft, CblasLower, CblasNoTrans, CblasNonUnit, m, n, 1.0, s->LBinv, m, s->E, m);
    for (int i = 0; i < n; i++) {
        const double *ei = s->E + (size_t)i * (size_t)m;
        double li = s->lam[i];
        out[i] = 1.0 / li - cblas_ddot(m, ei, 1, ei, 1) / (li * li);
    }
}

int gpm_sgp_grad(gpm_sgp_t *s, double c, const double *scale, double *dX, int lddx, double *dU, int lddu, double *dlt)
{
    const int n = s->n, m = s->m, q = s->q, d = s->d;
    const gpm_kernel_t *k = &s->k;
    int np = gpm_kernel_nparams(k->type);
    memset(dlt, 0, (size_t)np * sizeof *dlt);
    for (int e = 0; e < d; e++) {
        double sc = scale ? scale[e] : 1.0;
        for (int i = 0; i < n; i++) s->At[(size_t)e * (size_t)n + (size_t)i] = sc * s->alpha[(size_t)e * (size_t)n + (size_t)i];
    }
    /* g = diag(G) = c diag(K^-1) - 1/2 |alpha S|^2 row by row */
    diag_inverse(s, s->g);
    for (int i = 0; i < n; i++) {
        double a2 = 0.0;
        for (int e = 0; e < d; e++) {
            double a = s->At[(size_t)e * (size_t)n + (size_t)i];
            a2 += a * a;
        }
        s->g[i] = c * s->g[i] - 0.5 * a2;
    }
    /* E = L_uu^-T B^-1 V = (L_B^-1 L_uu^-1)' (L_B^-1 V) (so K^-1 P' = Lambda^-1 E'): the two
     * triangular factors multiplied first (m^3), then one m x n pass instead of two; P = L_uu^-T V */
    memcpy(s->Guu, s->Luinv, (size_t)m * (size_t)m * sizeof(double));
    cblas_dtrmm(CblasColMajor, CblasLeft, CblasLower, CblasNoTrans, CblasNonUnit, m, m, 1.0, s->LBinv, m, s->Guu, m);
    cblas_dtrmm(CblasColMajor, CblasLeft, CblasLower, CblasTrans, CblasNonUnit, m, n, 1.0, s->Guu, m, s->E, m);
    memcpy(s->P, s->V, (size_t)m * (size_t)n * sizeof(double));
    cblas_dtrmm(CblasColMajor, CblasLeft, CblasLower, CblasTrans, CblasNonUnit, m, n, 1.0, s->Luinv, m, s->P, m);
    /* H' = P G = c E Lambda^-1 - 1/2 (P alpha S)(alpha S)', minus P diag(g) for FITC (m x n, so
     * every pass runs along columns of E and P) */
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, m, d, n, 1.0, s->P, m, s->At, n, 0.0, s->Pa, m);
    /* FITC's Lambda_ii and VFE's trace term both carry k_ii - q_ii: weighted by dF/dLambda_ii = g_i
     * in FITC, by the constant c / sigma^2 in VFE */
    int fitc = s->approx == GPM_APPROX_FITC, vfe = s->approx == GPM_APPROX_VFE;
    double wv = c / noise_var(k);
    for (int i = 0; i < n; i++) {
        double *hi = s->H + (size_t)i * (size_t)m;
        const double *ei = s->E + (size_t)i * (size_t)m, *pi = s->P + (size_t)i * (size_t)m;
        double a = c / s->lam[i], b = fitc ? s->g[i] : vfe ? wv : 0.0;
        for (int j = 0; j < m; j++) hi[j] = a * ei[j] - b * pi[j];
    }
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasTrans, m, n, d, -0.5, s->Pa, m, s->At, n, 1.0, s->H, m);
    /* dF/dK_uu = -P H = -P (H')' (symmetric in exact arithmetic: symmetrised) */
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasTrans, m, m, n, -1.0, s->P, m, s->H, m, 0.0, s->Guu, m);
    for (int b = 0; b < m; b++)
        for (int a = b + 1; a < m; a++) {
            double v = 0.5 * (s->Guu[(size_t)b * (size_t)m + (size_t)a] + s->Guu[(size_t)a * (size_t)m + (size_t)b]);
            s->Guu[(size_t)b * (size_t)m + (size_t)a] = s->Guu[(size_t)a * (size_t)m + (size_t)b] = v;
        }
    /* the jitter is jit_rel mean(diag K_uu), so each k(u_a, u_a) also enters every diagonal entry */
    double tg = 0.0;
    for (int a = 0; a < m; a++) tg += s->Guu[(size_t)a * (size_t)m + (size_t)a];
    for (int a = 0; a < m; a++) s->Guu[(size_t)a * (size_t)m + (size_t)a] += s->jit_rel * tg / m;
    /* dF/dK_uf = 2 H' */
    cblas_dscal(n * m, 2.0, s->H, 1);
    gpm_kernel_cross_grad(k, s->U, s->ldu, m, s->X, s->ldx, n, q, s->H, m, s->Kuf, m, dU, lddu, dX, lddx, dlt);
    gpm_kernel_cross_grad(k, s->U, s->ldu, m, s->U, s->ldu, m, q, s->Guu, m, NULL, 0, dU, lddu, dU, lddu, dlt);
    double sg = 0.0;
    for (int i = 0; i < n; i++) sg += s->g[i];
    double sw = fitc ? sg : wv * n, trace = 0.0;
    if (fitc || vfe) {
        /* Lambda_ii (the trace) carries k(x_i, x_i): RBF variance, and for the dynamics kernel lin |x_i|^2 */
        if (k->type == GPM_KERNEL_LIN_RBF) {
            double sx = 0.0;
            for (int i = 0; i < n; i++) {
                double x2 = 0.0, wi = fitc ? s->g[i] : wv;
                for (int e = 0; e < q; e++) {
                    double x = s->X[(size_t)e * (size_t)s->ldx + (size_t)i];
                    x2 += x * x;
                    dX[(size_t)e * (size_t)lddx + (size_t)i] += 2.0 * k->theta[0] * wi * x;
                }
                sx += wi * x2;
            }
            dlt[0] += k->theta[0] * sx;
            dlt[2] += k->theta[2] * sw;
        } else {
            dlt[1] += k->theta[1] * sw;
        }
    }
    if (vfe) {
        /* tr(K_ff - Q) again (factor's loop): d (c tr / sigma^2) / d ln theta_noise = c tr / sigma^2 */
        for (int i = 0; i < n; i++) {
            const double *vi = s->V + (size_t)i * (size_t)m;
            double r = gpm_kernel_diag(k, s->X + i, s->ldx, q) - cblas_ddot(m, vi, 1, vi, 1);
            trace += r > 0.0 ? r : 0.0;
        }
    }
    dlt[np - 1] = -sg * noise_var(k) + wv * trace;
    return 0;
}

int gpm_sgp_residuals(gpm_sgp_t *s, double *fit, double *loo)
{
    const int n = s->n, d = s->d;
    if (loo) diag_inverse(s, s->g);
    for (int i = 0; i < n; i++) {
        double a2 = 0.0;
        for (int c = 0; c < d; c++) {
            double a = s->alpha[(size_t)c * (size_t)n + (size_t)i];
            a2 += a * a;
        }
        if (fit) fit[i] = s->lam[i] * s->lam[i] * a2;
        if (loo) loo[i] = a2 / (s->g[i] * s->g[i]);
    }
    return 0;
}

int gpm_sgp_residuals_sq(const gpm_kernel_t *k, int approx, const double *X, int ldx, int n, const double *U, int ldu, int m,
                         int q, const double *T, int ldt, int d, double *fit, double *loo)
{
    gpm_sgp_t *s = NULL;
    double logdet;
    int rc = gpm_sgp_init(&s, n, m, q, d);
    if (rc == 0 && (rc = gpm_sgp_factor(s, k, approx, X, ldx, U, ldu, T, ldt, &logdet)) == 0) rc = gpm_sgp_residuals(s, fit, loo);
    gpm_sgp_destroy(s);
    return rc;
}

int gpm_sgp_posterior(const gpm_sgp_t *s, double *beta, double *C)
{
    const int m = s->m, d = s->d;
    /* beta = L_uu^-T B^-1 V Lambda^-1 T */
    memcpy(beta, s->Cm, (size_t)m * (size_t)d * sizeof(double));
    cblas_dtrsm(CblasColMajor, CblasLeft, CblasLower, CblasTrans, CblasNonUnit, m, d, 1.0, s->Luu, m, beta, m);
    /* C = L_uu^-T (I - B^-1) L_uu^-1 */
    memset(C, 0, (size_t)m * (size_t)m * sizeof(double));
    for (int a = 0; a < m; a++) C[(size_t)a * (size_t)m + (size_t)a] = 1.0;
    lapack_int info = LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'L', m, m, s->LB, m, C, m);
    if (info != 0) return gpm_error(GPM_ENUM, "sparse GP: dpotrs failed (info=%d)", (int)info);
    for (int j = 0; j < m; j++)
        for (int a = 0; a < m; a++) C[(size_t)j * (size_t)m + (size_t)a] = (a == j) - C[(size_t)j * (size_t)m + (size_t)a];
    cblas_dtrsm(CblasColMajor, CblasLeft, CblasLower, CblasTrans, CblasNonUnit, m, m, 1.0, s->Luu, m, C, m);
    cblas_dtrsm(CblasColMajor, CblasRight, CblasLower, CblasNoTrans, CblasNonUnit, m, m, 1.0, s->Luu, m, C, m);
    return 0;
}
