/* gpdm.c: GPDM MAP objective and gradient, whitened-PCA start, liblbfgs fit, mean rollout.
 *
 * Cost of one objective+gradient evaluation: per kernel one Cholesky (dpotrf) and one inverse
 * from it (dpotri), then K_Y^-1 Y (dsymm), the gradient matrix dL/dK_Y = D/2 K^-1 - 1/2 A A'
 * with A = K^-1 Y W (one dsyrk into the inverse's own storage) and one pass over the pairs; the
 * same for K_X with q columns. Nothing is allocated per evaluation: the workspace is sized once. */
#include "gpdm.h"

#include "gp.h"
#include "rng.h"

#include <cblas.h>
#include <lapacke.h>
#include <lbfgs.h>
#include <math.h>
#include <stdint.h>
#include <stdlib.h>
#include <string.h>

#define LN_2PI 1.8378770664093454836

struct gpm_gpdm_ws {
    int M;       /* dynamics pairs, N - nseq */
    double *KY;  /* N x N: K_Y, its factor, inverse, then dL/dK_Y; RBF part in the upper half */
    double *A;   /* N x D: K_Y^-1 Y W */
    double *KX;  /* M x M: the same for K_X */
    double *Xin, *Xout, *B, *dXin; /* M x q each; B = K_X^-1 Xout */
    double *s;   /* max(N, M) scratch */
    gpm_sgp_t *so, *sd; /* sparse problems: f_O's and f_D's terms (instead of KY, A, KX, B) */
};

void gpm_gpdm_opts_init(gpm_gpdm_opts_t *o)
{
    o->q = 3;
    o->lambda = 1.0;
    o->balanced = 0;
    o->iters = 1000;
    o->tol = 1e-10;
    o->gtol = 1e-8;
    o->memory = 20;
    o->f_stop = -HUGE_VAL;
    o->seed = 1;
    o->init_noise = 0.0;
    o->verbosity = 1;
    o->restart_every = 0;
    o->checkpoint = NULL;
    o->checkpoint_ctx = NULL;
    o->resume = NULL;
    o->objective = GPM_GPDM_OBJ_FIXED;
    const double th[3] = GPM_GPDM_THETA_FIXED, td[4] = GPM_GPDM_THETAD_FIXED;
    memcpy(o->theta_fixed, th, sizeof th);
    memcpy(o->thetad_fixed, td, sizeof td);
    o->holdout_every = 0;
    o->holdout_patience = 3;
}

int gpm_gpdm_opts_check(const gpm_gpdm_opts_t *o)
{
    if (o->q < 1 || o->q > 64) return gpm_error(GPM_EUSAGE, "latent dimensions must be in [1, 64], found %d", o->q);
    if (!o->balanced && (!isfinite(o->lambda) || o->lambda < 0.0))
        return gpm_error(GPM_EUSAGE, "lambda must be finite and >= 0, found %g", o->lambda);
    if (o->iters < 0) return gpm_error(GPM_EUSAGE, "iterations must be >= 0, found %d", o->iters);
    if (!isfinite(o->tol) || o->tol < 0.0) return gpm_error(GPM_EUSAGE, "tolerance must be >= 0, found %g", o->tol);
    if (!isfinite(o->gtol) || o->gtol < 0.0)
        return gpm_error(GPM_EUSAGE, "gradient tolerance must be >= 0, found %g", o->gtol);
    if (o->memory < 1 || o->memory > 1000)
        return gpm_error(GPM_EUSAGE, "L-BFGS memory must be in [1, 1000], found %d", o->memory);
    if (isnan(o->f_stop)) return gpm_error(GPM_EUSAGE, "objective target must not be NaN");
    if (!isfinite(o->init_noise) || o->init_noise < 0.0)
        return gpm_error(GPM_EUSAGE, "init noise must be >= 0, found %g", o->init_noise);
    if (o->restart_every < 0) return gpm_error(GPM_EUSAGE, "restart interval must be >= 0, found %d", o->restart_every);
    if (o->holdout_every < 0) return gpm_error(GPM_EUSAGE, "held-out check interval must be >= 0, found %d", o->holdout_every);
    if (o->holdout_patience < 1)
        return gpm_error(GPM_EUSAGE, "held-out patience must be >= 1, found %d", o->holdout_patience);
    if (o->checkpoint && o->restart_every < 1)
        return gpm_error(GPM_EUSAGE, "checkpoints need a restart interval >= 1 (--checkpoint-every)");
    if (o->objective != GPM_GPDM_OBJ_REFERENCE && o->objective != GPM_GPDM_OBJ_FIXED)
        return gpm_error(GPM_EUSAGE, "unknown GPDM objective %d", (int)o->objective);
    for (int i = 0; i < 7; i++) {
        double v = i < 3 ? o->theta_fixed[i] : o->thetad_fixed[i - 3];
        if (!isfinite(v) || !(v > 0.0))
            return gpm_error(GPM_EUSAGE, "held %s hyperparameter %d must be > 0, found %g", i < 3 ? "observation" : "dynamics",
                             i < 3 ? i + 1 : i - 2, v);
    }
    return 0;
}

double gpm_gpdm_opts_lambda(const gpm_gpdm_opts_t *o, int D)
{
    return o->balanced ? (double)D / (double)o->q : o->lambda;
}

static void ws_free(struct gpm_gpdm_ws *w)
{
    if (!w) return;
    free(w->KY);
    free(w->A);
    free(w->KX);
    free(w->Xin);
    free(w->Xout);
    free(w->B);
    free(w->dXin);
    free(w->s);
    gpm_sgp_destroy(w->so);
    gpm_sgp_destroy(w->sd);
    free(w);
}

static int ws_alloc(gpm_gpdm_t *m)
{
    if (m->ws) return 0;
    struct gpm_gpdm_ws *w = gpm_calloc(1, sizeof *w);
    if (!w) return GPM_ENOMEM;
    size_t N = (size_t)m->N, D = (size_t)m->D, q = (size_t)m->q, M = (size_t)(m->N - m->nseq);
    w->M = (int)M;
    if (m->approx != GPM_APPROX_DENSE) {
        int rc;
        if ((rc = gpm_sgp_init(&w->so, m->N, m->nind, m->q, m->D)) < 0 ||
            (rc = gpm_sgp_init(&w->sd, (int)M, m->nindd, m->q, m->q)) < 0) {
            ws_free(w);
            return rc;
        }
    } else {
        w->KY = gpm_malloc(N * N, sizeof(double));
        w->A = gpm_malloc(N * D, sizeof(double));
        w->KX = gpm_malloc(M * M, sizeof(double));
        w->B = gpm_malloc(M * q, sizeof(double));
    }
    w->Xin = gpm_malloc(M * q, sizeof(double));
    w->Xout = gpm_malloc(M * q, sizeof(double));
    w->dXin = gpm_malloc(M * q, sizeof(double));
    w->s = gpm_malloc(N, sizeof(double));
    if ((m->approx == GPM_APPROX_DENSE && (!w->KY || !w->A || !w->KX || !w->B)) || !w->Xin || !w->Xout || !w->dXin || !w->s) {
        ws_free(w);
        return GPM_ENOMEM;
    }
    m->ws = w;
    return 0;
}

void gpm_gpdm_destroy(gpm_gpdm_t *m)
{
    if (!m) return;
    gpm_mat_destroy(&m->Y);
    gpm_mat_destroy(&m->X);
    free(m->mean);
    free(m->seq_start);
    free(m->W);
    gpm_mat_destroy(&m->U);
    gpm_mat_destroy(&m->Ud);
    ws_free(m->ws);
    memset(m, 0, sizeof *m);
}

static size_t max_fit_bytes = GPM_GPDM_MAX_BYTES_DEFAULT;

void gpm_gpdm_set_max_bytes(size_t bytes) { max_fit_bytes = bytes; }

size_t gpm_gpdm_bytes_needed(int N, int D, int q)
{
    /* the workspace (two N x N kernels, N x D, M x q blocks) plus the fit's copies of Y and X */
    double n = N, d = D, k = q;
    double b = 8.0 * (2.0 * n * n + 3.0 * n * d + 6.0 * n * k + 4.0 * n);
    return b > (double)SIZE_MAX ? SIZE_MAX : (size_t)b;
}

size_t gpm_gpdm_bytes_needed_approx(int N, int D, int q, int approx, int nind)
{
    if (approx == GPM_APPROX_DENSE) return gpm_gpdm_bytes_needed(N, D, q);
    double n = N, d = D, k = q;
    double b = (double)gpm_sgp_bytes(N, nind, q, D) + (double)gpm_sgp_bytes(N, nind, q, q) +
               8.0 * (3.0 * n * d + 6.0 * n * k + 4.0 * n + 4.0 * nind * k);
    return b > (double)SIZE_MAX ? SIZE_MAX : (size_t)b;
}

int gpm_gpdm_init(gpm_gpdm_t *m, const gpm_mat_t *Y, int nseq, const int *seq_start, int q)
{
    return gpm_gpdm_init_approx(m, Y, nseq, seq_start, q, GPM_APPROX_DENSE, 0);
}

int gpm_gpdm_init_approx(gpm_gpdm_t *m, const gpm_mat_t *Y, int nseq, const int *seq_start, int q, int approx, int nind)
{
    int rc;
    memset(m, 0, sizeof *m);
    int N = Y->rows, D = Y->cols;
    if (N < 2 || D < 1) return gpm_error(GPM_EUSAGE, "GPDM: need at least 2 rows and 1 column, found %d x %d", N, D);
    if (q < 1 || q > 64) return gpm_error(GPM_EUSAGE, "GPDM: latent dimensions must be in [1, 64], found %d", q);
    if (nseq < 1 || (nseq > 1 && !seq_start))
        return gpm_error(GPM_EUSAGE, "GPDM: need at least one sequence, found %d", nseq);
    if (seq_start && seq_start[0] != 0)
        return gpm_error(GPM_EUSAGE, "GPDM: the first sequence must start at row 0, found %d", seq_start[0]);
    for (int s = 0; s < nseq; s++) {
        int a = seq_start ? seq_start[s] : 0, b = s + 1 < nseq ? seq_start[s + 1] : N;
        if (b - a < 2)
            return gpm_error(GPM_EUSAGE, "GPDM: sequence %d (rows %d..%d) must have at least 2 rows", s + 1, a, b - 1);
    }
    if (!gpm_mat_all_finite(Y)) return gpm_error(GPM_EUSAGE, "GPDM: observations are not finite");
    if (approx != GPM_APPROX_DENSE && !GPM_APPROX_IS_SPARSE(approx))
        return gpm_error(GPM_EUSAGE, "GPDM: unknown approximation %d", approx);
    if (approx != GPM_APPROX_DENSE && (nind < 1 || nind > N))
        return gpm_error(GPM_EUSAGE, "GPDM: %d inducing points for %d frames; need 1..%d", nind, N, N);
    size_t need = gpm_gpdm_bytes_needed_approx(N, D, q, approx, nind);
    if (need > max_fit_bytes)
        return gpm_error(GPM_ENOMEM, "GPDM: a fit of %d frames x %d dims needs about %.1f MiB for its %s "
                         "matrices, more than the %.1f MiB cap (--max-memory GB; --approx fitc; or lower --fps, fewer frames)",
                         N, D, need / 1048576.0, approx == GPM_APPROX_DENSE ? "N x N" : "N x M", max_fit_bytes / 1048576.0);
    m->approx = approx;
    m->nind = approx == GPM_APPROX_DENSE ? 0 : nind;
    m->nindd = m->nind < N - nseq ? m->nind : N - nseq;
    if (m->nind && ((rc = gpm_mat_init(&m->U, m->nind, q)) < 0 || (rc = gpm_mat_init(&m->Ud, m->nindd, q)) < 0)) return rc;
    m->N = N;
    m->D = D;
    m->q = q;
    m->nseq = nseq;
    m->kappa2 = GPM_GPDM_KAPPA2;
    m->lambda = 1.0;
    m->hold = GPM_GPDM_HOLD_THETA2;
    m->theta[0] = 1.0;
    m->theta[1] = 1.0;
    m->theta[2] = exp(1.0);
    m->thetad[0] = 0.9;
    m->thetad[1] = 1.0;
    m->thetad[2] = 0.1;
    m->thetad[3] = exp(1.0);
    if ((rc = gpm_mat_init(&m->Y, N, D)) < 0 || (rc = gpm_mat_init(&m->X, N, q)) < 0) return rc;
    m->mean = gpm_calloc((size_t)D, sizeof *m->mean);
    m->W = gpm_calloc((size_t)D, sizeof *m->W);
    m->seq_start = gpm_calloc((size_t)nseq, sizeof *m->seq_start);
    if (!m->mean || !m->W || !m->seq_start) return GPM_ENOMEM;
    for (int s = 0; s < nseq; s++) m->seq_start[s] = seq_start ? seq_start[s] : 0;
    for (int d = 0; d < D; d++) {
        double mu = 0.0;
        for (int i = 0; i < N; i++) mu += GPM_AT(Y, i, d);
        mu /= N;
        m->mean[d] = mu;
        for (int i = 0; i < N; i++) GPM_AT(&m->Y, i, d) = GPM_AT(Y, i, d) - mu;
    }
    return ws_alloc(m);
}

int gpm_gpdm_init_pca(gpm_gpdm_t *m)
{
    int N = m->N, D = m->D, q = m->q, rc = 0;
    if (q > D) return gpm_error(GPM_EUSAGE, "PCA: %d latent dimensions from %d observed ones", q, D);
    double *C = gpm_malloc((size_t)D * (size_t)D, sizeof *C);
    double *ev = gpm_malloc((size_t)D, sizeof *ev);
    double *U = gpm_malloc((size_t)D * (size_t)q, sizeof *U);
    double *work = NULL;
    lapack_int *iwork = NULL;
    if (!C || !ev || !U) {
        rc = GPM_ENOMEM;
        goto done;
    }
    cblas_dsyrk(CblasColMajor, CblasLower, CblasTrans, D, N, 1.0 / (N - 1), m->Y.data, m->Y.ld, 0.0, C, D);
    double wq;
    lapack_int iwq, info;
    info = LAPACKE_dsyevd_work(LAPACK_COL_MAJOR, 'V', 'L', D, C, D, ev, &wq, -1, &iwq, -1);
    if (info != 0) {
        rc = gpm_error(GPM_ENUM, "PCA: dsyevd workspace query failed (info=%d)", (int)info);
        goto done;
    }
    lapack_int lw = (lapack_int)wq, liw = iwq;
    work = gpm_malloc((size_t)lw, sizeof *work);
    iwork = gpm_malloc((size_t)liw, sizeof *iwork);
    if (!work || !iwork) {
        rc = GPM_ENOMEM;
        goto done;
    }
    info = LAPACKE_dsyevd_work(LAPACK_COL_MAJOR, 'V', 'L', D, C, D, ev, work, lw, iwork, liw);
    if (info != 0) {
        rc = gpm_error(GPM_ENUM, "PCA: dsyevd failed (info=%d)", (int)info);
        goto done;
    }
    for (int k = 0; k < q; k++) {
        int col = D - 1 - k; /* eigenvalues ascend */
        double lam = ev[col];
        if (!(lam > 0.0)) {
            rc = gpm_error(GPM_ENUM, "PCA: eigenvalue %d is %g; the data span fewer than %d dimensions", k + 1, lam, q);
            goto done;
        }
        const double *u = C + (size_t)col * (size_t)D;
        int imax = 0;
        for (int i = 1; i < D; i++)
            if (fabs(u[i]) > fabs(u[imax])) imax = i;
        double sc = (u[imax] < 0.0 ? -1.0 : 1.0) / sqrt(lam);
        for (int i = 0; i < D; i++) U[(size_t)k * (size_t)D + (size_t)i] = sc * u[i];
    }
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, N, q, D, 1.0, m->Y.data, m->Y.ld, U, D, 0.0,
                m->X.data, m->X.ld);
done:
    free(C);
    free(ev);
    free(U);
    free(work);
    free(iwork);
    return rc;
}

int gpm_gpdm_init_start(gpm_gpdm_t *m, const gpm_gpdm_opts_t *o)
{
    int rc = gpm_gpdm_opts_check(o);
    if (rc < 0) return rc;
    if (o->q != m->q) return gpm_error(GPM_EUSAGE, "GPDM: settings ask for %d latent dimensions, the problem has %d", o->q, m->q);
    if ((rc = gpm_gpdm_init_pca(m)) < 0) return rc;
    if (o->init_noise > 0.0) {
        gpm_rng_t st;
        gpm_rng_seed(&st, (uint64_t)o->seed);
        for (int c = 0; c < m->q; c++)
            for (int i = 0; i < m->N; i++) GPM_AT(&m->X, i, c) += o->init_noise * gpm_rng_normal(&st);
    }
    return 0;
}

int gpm_gpdm_init_inducing(gpm_gpdm_t *m)
{
    if (m->approx == GPM_APPROX_DENSE) return 0;
    const int M = m->N - m->nseq;
    for (int j = 0; j < m->nind; j++) {
        int r = (int)(((double)j + 0.5) * m->N / m->nind);
        for (int c = 0; c < m->q; c++) GPM_AT(&m->U, j, c) = GPM_AT(&m->X, r, c);
    }
    for (int j = 0; j < m->nindd; j++) {
        int t = (int)(((double)j + 0.5) * M / m->nindd), rd = t;
        /* dynamics input t is row t + (sequences that ended before it) */
        for (int s = 1; s < m->nseq && m->seq_start[s] - s <= t; s++) rd++;
        for (int c = 0; c < m->q; c++) GPM_AT(&m->Ud, j, c) = GPM_AT(&m->X, rd, c);
    }
    return 0;
}

int gpm_gpdm_nparams(const gpm_gpdm_t *m) { return m->N * m->q + 7 + (m->nind + m->nindd) * m->q; }

void gpm_gpdm_get_params(const gpm_gpdm_t *m, double *p)
{
    int N = m->N, q = m->q;
    for (int c = 0; c < q; c++) memcpy(p + (size_t)c * (size_t)N, m->X.data + (size_t)c * (size_t)m->X.ld, (size_t)N * sizeof *p);
    for (int i = 0; i < 3; i++) p[N * q + i] = log(m->theta[i]);
    for (int i = 0; i < 4; i++) p[N * q + 3 + i] = log(m->thetad[i]);
    double *pu = p + (size_t)N * (size_t)q + 7;
    double *pud = pu + (size_t)m->nind * (size_t)q;
    for (int c = 0; c < q && m->nind; c++) {
        memcpy(pu + (size_t)c * (size_t)m->nind, m->U.data + (size_t)c * (size_t)m->U.ld, (size_t)m->nind * sizeof *p);
        memcpy(pud + (size_t)c * (size_t)m->nindd, m->Ud.data + (size_t)c * (size_t)m->Ud.ld, (size_t)m->nindd * sizeof *p);
    }
}

int gpm_gpdm_set_params(gpm_gpdm_t *m, const double *p)
{
    int N = m->N, q = m->q, np = gpm_gpdm_nparams(m);
    for (int i = 0; i < np; i++)
        if (!isfinite(p[i])) return gpm_error(GPM_ENUM, "GPDM: parameter %d is not finite", i + 1);
    for (int c = 0; c < q; c++) memcpy(m->X.data + (size_t)c * (size_t)m->X.ld, p + (size_t)c * (size_t)N, (size_t)N * sizeof *p);
    /* held entries keep their value: exp(ln v) can move v's last bit */
    for (int i = 0; i < 3; i++)
        if (!(m->hold & (1u << i))) m->theta[i] = exp(p[N * q + i]);
    for (int i = 0; i < 4; i++)
        if (!(m->hold & (1u << (3 + i)))) m->thetad[i] = exp(p[N * q + 3 + i]);
    const double *pu = p + (size_t)N * (size_t)q + 7;
    const double *pud = pu + (size_t)m->nind * (size_t)q;
    for (int c = 0; c < q && m->nind; c++) {
        memcpy(m->U.data + (size_t)c * (size_t)m->U.ld, pu + (size_t)c * (size_t)m->nind, (size_t)m->nind * sizeof *p);
        memcpy(m->Ud.data + (size_t)c * (size_t)m->Ud.ld, pud + (size_t)c * (size_t)m->nindd, (size_t)m->nindd * sizeof *p);
    }
    return 0;
}

/* Xin / Xout: rows of X without each sequence's last / first row, in sequence order. */
static void gather_pairs(const gpm_gpdm_t *m, double *Xin, double *Xout, int M)
{
    for (int c = 0; c < m->q; c++) {
        const double *xc = m->X.data + (size_t)c * (size_t)m->X.ld;
        double *in = Xin + (size_t)c * (size_t)M, *out = Xout + (size_t)c * (size_t)M;
        int t = 0;
        for (int s = 0; s < m->nseq; s++) {
            int a = m->seq_start[s], b = s + 1 < m->nseq ? m->seq_start[s + 1] : m->N;
            memcpy(in + t, xc + a, (size_t)(b - a - 1) * sizeof *in);
            memcpy(out + t, xc + a + 1, (size_t)(b - a - 1) * sizeof *out);
            t += b - a - 1;
        }
    }
}

/* From A = K^-1 T: in sample T - (K - I/beta) A = A / beta, so |T_i - E[f(x_i)]|^2 = |A_i|^2 / beta^2;
 * held out |T_i - mean_{-i}(x_i)|^2 = |A_i|^2 / (K^-1)_ii^2. */
int gpm_gp_residuals_sq(const gpm_kernel_t *k, double beta, const gpm_mat_t *X, const gpm_mat_t *T, double *fit,
                        double *loo)
{
    int n = X->rows, q = X->cols, d = T->cols, rc;
    double logdet;
    double *K = gpm_malloc((size_t)n * (size_t)n, sizeof(double));
    double *A = gpm_malloc((size_t)n * (size_t)d, sizeof(double));
    if (!K || !A) { free(K); free(A); return GPM_ENOMEM; }
    if ((rc = gpm_kernel_chol(k, X->data, X->ld, n, q, K, n, 0, &logdet, NULL)) < 0) goto done;
    if (LAPACKE_dpotri(LAPACK_COL_MAJOR, 'L', n, K, n) != 0) { rc = gpm_error(GPM_ENUM, "LOO: kernel inverse failed"); goto done; }
    for (int j = 0; j < n; j++)
        for (int i = 0; i < j; i++) K[(size_t)j * (size_t)n + (size_t)i] = K[(size_t)i * (size_t)n + (size_t)j];
    cblas_dgemm(CblasColMajor, CblasNoTrans, CblasNoTrans, n, d, n, 1.0, K, n, T->data, T->ld, 0.0, A, n);
    for (int i = 0; i < n; i++) {
        double kii = K[(size_t)i * (size_t)n + (size_t)i], e = 0;
        for (int c = 0; c < d; c++) e += A[(size_t)c * (size_t)n + (size_t)i] * A[(size_t)c * (size_t)n + (size_t)i];
        if (fit) fit[i] = e / (beta * beta);
        if (loo) loo[i] = e / (kii * kii);
    }
done:
    free(K);
    free(A);
    return rc;
}

int gpm_gp_residuals_sq_approx(const gpm_kernel_t *k, int approx, double beta, const gpm_mat_t *X, const gpm_mat_t *U,
                               int nu, const gpm_mat_t *T, double *fit, double *loo)
{
    if (!approx) return gpm_gp_residuals_sq(k, beta, X, T, fit, loo);
    return gpm_sgp_residuals_sq(k, approx, X->data, X->ld, X->rows, U->data, U->ld, nu, X->cols, T->data, T->ld, T->cols,
                                fit, loo);
}

/* The sum of r over sequence s's rows (pairs 0) or over its dynamics pairs (pairs 1, in
 * gather_pairs' order: pair t of sequence s has input row t + s). */
static double seq_sum(const gpm_gpdm_t *m, int s, int pairs, const double *r)
{
    int a = m->seq_start[s], b = s + 1 < m->nseq ? m->seq_start[s + 1] : m->N;
    if (pairs) { a -= s; b -= s + 1; }
    double e = 0;
    for (int i = a; i < b; i++) e += r[i];
    return e;
}

int gpm_gpdm_holdout_errors(const gpm_gpdm_t *m, double err[4])
{
    int N = m->N, M = m->N - m->nseq, q = m->q, S = m->nseq, rc;
    gpm_mat_t Xin = GPM_MAT_INIT, Xout = GPM_MAT_INIT;
    /* r: one residual a row; v: its denominator (|y_i|^2, |x_{t+1} - x_t|^2) */
    double *r = gpm_malloc((size_t)N, sizeof *r), *v = gpm_malloc((size_t)N, sizeof *v);
    if (!r || !v) { free(r); free(v); return GPM_ENOMEM; }
    if ((rc = gpm_mat_init(&Xin, M, q)) < 0 || (rc = gpm_mat_init(&Xout, M, q)) < 0) goto done;
    gather_pairs(m, Xin.data, Xout.data, M);
    gpm_kernel_t ko = {GPM_KERNEL_RBF, {m->theta[0], m->theta[1], m->theta[2], 0}};
    gpm_kernel_t kd = {GPM_KERNEL_LIN_RBF, {m->thetad[0], m->thetad[1], m->thetad[2], m->thetad[3]}};
    double er = 0, vr = 0, es = 0, vs = 0;
    err[2] = err[3] = 0;
    /* a sparse fit is scored by its own approximation (sgp.h, O(N M^2)) */
    if ((rc = gpm_gp_residuals_sq_approx(&ko, m->approx, m->theta[2], &m->X, &m->U, m->nind, &m->Y, NULL, r)) < 0) goto done;
    for (int i = 0; i < N; i++) er += r[i];
    for (int d = 0; d < m->D; d++) vr += cblas_ddot(N, m->Y.data + (size_t)d * (size_t)m->Y.ld, 1, m->Y.data + (size_t)d * (size_t)m->Y.ld, 1);
    for (int i = 0; i < N; i++) {
        v[i] = 0;
        for (int d = 0; d < m->D; d++) v[i] += GPM_AT(&m->Y, i, d) * GPM_AT(&m->Y, i, d);
    }
    for (int s = 0; s < S; s++) err[2] += seq_sum(m, s, 0, r) / seq_sum(m, s, 0, v) / S;
    if ((rc = gpm_gp_residuals_sq_approx(&kd, m->approx, m->thetad[3], &Xin, &m->Ud, m->nindd, &Xout, NULL, r)) < 0)
        goto done;
    for (int i = 0; i < M; i++) es += r[i];
    /* each step's square once, into the pooled and the per-row denominators (each summed in its
     * old order) */
    for (int i = 0; i < M; i++) v[i] = 0;
    for (int c = 0; c < q; c++)
        for (int i = 0; i < M; i++) {
            double st = GPM_AT(&Xout, i, c) - GPM_AT(&Xin, i, c);
            vs += st * st;
            v[i] += st * st;
        }
    for (int s = 0; s < S; s++) err[3] += seq_sum(m, s, 1, r) / seq_sum(m, s, 1, v) / S;
    if (!(er > 0 && vr > 0 && es > 0 && vs > 0) || !isfinite(er + vr + es + vs)) {
        rc = gpm_error(GPM_ENUM, "held-out score: degenerate errors (reconstruction %g over %g, one-step %g over %g)", er, vr, es, vs);
        goto done;
    }
    err[0] = er / vr;
    err[1] = es / vs;
done:
    free(r);
    free(v);
    gpm_mat_destroy(&Xin);
    gpm_mat_destroy(&Xout);
    return rc;
}

int gpm_gpdm_holdout_score(const gpm_gpdm_t *m, double *score)
{
    double err[4];
    int rc = gpm_gpdm_holdout_errors(m, err);
    if (rc == 0) *score = log(err[0]) + log(err[1]);
    return rc;
}

/* (pair_gamma/2) sum_k |x_a - x_b|^2 / s^2 over the constraint pairs, s^2 = (1/N) sum_i |x_i - xbar|^2
 * the latent spread, and its gradient. Dividing by the spread makes the pull scale-free: without
 * it the cheapest way to bring pairs together is to shrink the whole latent space, which the
 * kernels' widths then undo, and every held-out error grows. */
static int pair_prior(const gpm_gpdm_t *m, double *f, double *grad)
{
    const int N = m->N, q = m->q;
    if (m->pair_gamma < 0.0 || !isfinite(m->pair_gamma))
        return gpm_error(GPM_EUSAGE, "GPDM: pair prior weight must be >= 0, found %g", m->pair_gamma);
    double mean[16] = {0}, s2 = 0, d2 = 0;
    if (q > 16) return gpm_error(GPM_EUSAGE, "GPDM: the pair prior supports q <= 16");
    for (int c = 0; c < q; c++) {
        for (int i = 0; i < N; i++) mean[c] += GPM_AT(&m->X, i, c);
        mean[c] /= N;
        for (int i = 0; i < N; i++) s2 += (GPM_AT(&m->X, i, c) - mean[c]) * (GPM_AT(&m->X, i, c) - mean[c]);
    }
    s2 /= N;
    if (!(s2 > 0)) return gpm_error(GPM_ENUM, "GPDM: the latent points have no spread");
    for (int k = 0; k < m->npairs; k++) {
        int a = m->pairs[k][0], b = m->pairs[k][1];
        if (a < 0 || a >= N || b < 0 || b >= N) return gpm_error(GPM_EUSAGE, "GPDM: pair %d outside [0, %d)", k, N);
        for (int c = 0; c < q; c++) {
            double d = GPM_AT(&m->X, a, c) - GPM_AT(&m->X, b, c);
            d2 += d * d;
            if (grad) {
                grad[(size_t)c * (size_t)N + (size_t)a] += m->pair_gamma * d / s2;
                grad[(size_t)c * (size_t)N + (size_t)b] -= m->pair_gamma * d / s2;
            }
        }
    }
    *f += 0.5 * m->pair_gamma * d2 / s2;
    if (grad) {
        double g = -m->pair_gamma * d2 / ((double)N * s2 * s2);
        for (int c = 0; c < q; c++)
            for (int i = 0; i < N; i++) grad[(size_t)c * (size_t)N + (size_t)i] += g * (GPM_AT(&m->X, i, c) - mean[c]);
    }
    return 0;
}

int gpm_gpdm_objective(gpm_gpdm_t *m, double *f, double *grad)
{
    int rc = ws_alloc(m);
    if (rc < 0) return rc;
    struct gpm_gpdm_ws *w = m->ws;
    const int N = m->N, D = m->D, q = m->q, M = w->M, S = m->nseq;
    const double lambda = m->lambda;
    const double *X = m->X.data;
    const int ldx = m->X.ld;
    if (!isfinite(lambda) || lambda < 0.0) return gpm_error(GPM_EUSAGE, "GPDM: lambda must be >= 0, found %g", lambda);
    if (!gpm_mat_all_finite(&m->X)) return gpm_error(GPM_ENUM, "GPDM: latent points are not finite");
    gpm_kernel_t ky = {GPM_KERNEL_RBF, {m->theta[0], m->theta[1], m->theta[2], 0.0}};
    gpm_kernel_t kx = {GPM_KERNEL_LIN_RBF, {m->thetad[0], m->thetad[1], m->thetad[2], m->thetad[3]}};
    double ldY, ldX;
    lapack_int info;

    /* Observation term with W at its closed-form minimiser. */
    const int sparse = m->approx != GPM_APPROX_DENSE;
    const double *A = w->A; /* K_Y^-1 Y */
    if (sparse) {
        if ((rc = gpm_sgp_factor(w->so, &ky, m->approx, X, ldx, m->U.data, m->U.ld, m->Y.data, m->Y.ld, &ldY)) < 0)
            return gpm_error_wrap(rc, "observation kernel");
        A = gpm_sgp_alpha(w->so);
    } else {
        if ((rc = gpm_kernel_chol(&ky, X, ldx, N, q, w->KY, N, grad != NULL, &ldY, NULL)) < 0)
            return gpm_error_wrap(rc, "observation kernel");
        if (grad) {
            info = LAPACKE_dpotri_work(LAPACK_COL_MAJOR, 'L', N, w->KY, N);
            if (info != 0) return gpm_error(GPM_ENUM, "observation kernel: dpotri failed (info=%d)", (int)info);
            cblas_dsymm(CblasColMajor, CblasLeft, CblasLower, N, D, 1.0, w->KY, N, m->Y.data, m->Y.ld, 0.0, w->A, N);
        } else {
            for (int d = 0; d < D; d++)
                memcpy(w->A + (size_t)d * (size_t)N, m->Y.data + (size_t)d * (size_t)m->Y.ld, (size_t)N * sizeof(double));
            info = LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'L', N, D, w->KY, N, w->A, N);
            if (info != 0) return gpm_error(GPM_ENUM, "observation kernel: dpotrs failed (info=%d)", (int)info);
        }
    }
    double sum_lnw2 = 0.0;
    for (int d = 0; d < D; d++) {
        double yky = cblas_ddot(N, m->Y.data + (size_t)d * (size_t)m->Y.ld, 1, A + (size_t)d * (size_t)N, 1);
        double w2 = N / (yky + 1.0 / m->kappa2);
        if (!(w2 > 0.0) || !isfinite(w2)) return gpm_error(GPM_ENUM, "GPDM: scale w_%d is not finite (y'K^-1y = %g)", d + 1, yky);
        m->W[d] = sqrt(w2);
        sum_lnw2 += log(w2);
    }
    double LY = 0.5 * D * ldY + 0.5 * N * D - 0.5 * N * sum_lnw2;

    /* Dynamics term over the sequence-internal pairs. */
    gather_pairs(m, w->Xin, w->Xout, M);
    const double *Bk = w->B; /* K_X^-1 Xout */
    if (sparse) {
        if ((rc = gpm_sgp_factor(w->sd, &kx, m->approx, w->Xin, M, m->Ud.data, m->Ud.ld, w->Xout, M, &ldX)) < 0)
            return gpm_error_wrap(rc, "dynamics kernel");
        Bk = gpm_sgp_alpha(w->sd);
    } else {
        if ((rc = gpm_kernel_chol(&kx, w->Xin, M, M, q, w->KX, M, grad != NULL, &ldX, NULL)) < 0)
            return gpm_error_wrap(rc, "dynamics kernel");
        memcpy(w->B, w->Xout, (size_t)M * (size_t)q * sizeof(double));
        if (grad) {
            info = LAPACKE_dpotri_work(LAPACK_COL_MAJOR, 'L', M, w->KX, M);
            if (info != 0) return gpm_error(GPM_ENUM, "dynamics kernel: dpotri failed (info=%d)", (int)info);
            cblas_dsymm(CblasColMajor, CblasLeft, CblasLower, M, q, 1.0, w->KX, M, w->Xout, M, 0.0, w->B, M);
        } else {
            info = LAPACKE_dpotrs_work(LAPACK_COL_MAJOR, 'L', M, q, w->KX, M, w->B, M);
            if (info != 0) return gpm_error(GPM_ENUM, "dynamics kernel: dpotrs failed (info=%d)", (int)info);
        }
    }
    double tr = cblas_ddot(M * q, w->Xout, 1, Bk, 1), x1 = 0.0;
    for (int s = 0; s < S; s++)
        for (int c = 0; c < q; c++) {
            double v = X[(size_t)c * (size_t)ldx + (size_t)m->seq_start[s]];
            x1 += v * v;
        }
    double LX = 0.5 * q * ldX + 0.5 * tr + 0.5 * x1;

    double prior = 0.0;
    for (int i = 0; i < 3; i++) prior += log(m->theta[i]);
    for (int i = 0; i < 4; i++) prior += log(m->thetad[i]);
    double cst = 0.5 * D * N * LN_2PI - D * log(2.0) + 0.5 * D * (LN_2PI + log(m->kappa2)) +
                 lambda * (0.5 * q * (N - S) + 0.5 * S * q) * LN_2PI;
    double fv = LY + lambda * LX + prior + cst;
    if (m->topo) {
        if (m->topo_gamma < 0.0 || !isfinite(m->topo_gamma))
            return gpm_error(GPM_EUSAGE, "GPDM: topological prior weight must be >= 0, found %g", m->topo_gamma);
        if (m->topo->N != N) return gpm_error(GPM_EUSAGE, "GPDM: topological prior for %d rows, the problem has %d", m->topo->N, N);
    }
    if (!isfinite(fv)) return gpm_error(GPM_ENUM, "GPDM: objective is not finite");

    if (grad) {
        const int nq = N * q, np = gpm_gpdm_nparams(m);
        memset(grad, 0, (size_t)np * sizeof *grad);
        if (sparse) {
            double *gu = grad + (size_t)nq + 7, *gud = gu + (size_t)m->nind * (size_t)q, sl[64];
            if ((rc = gpm_sgp_grad(w->so, 0.5 * D, m->W, grad, N, gu, m->nind, grad + nq)) < 0) return rc;
            for (int c = 0; c < q; c++) sl[c] = sqrt(lambda);
            memset(w->dXin, 0, (size_t)M * (size_t)q * sizeof(double));
            if ((rc = gpm_sgp_grad(w->sd, 0.5 * q * lambda, sl, w->dXin, M, gud, m->nindd, grad + nq + 3)) < 0) return rc;
        } else {
            for (int d = 0; d < D; d++) cblas_dscal(N, m->W[d], w->A + (size_t)d * (size_t)N, 1);
            /* dL/dK_Y = D/2 K^-1 - 1/2 A A', written over K^-1 */
            cblas_dsyrk(CblasColMajor, CblasLower, CblasNoTrans, N, D, -0.5, w->A, N, 0.5 * D, w->KY, N);
            gpm_kernel_grad(&ky, X, ldx, N, q, w->KY, N, w->s, grad, N, grad + nq);
            /* lambda dL/dK_X = lambda (q/2 K^-1 - 1/2 B B') */
            cblas_dsyrk(CblasColMajor, CblasLower, CblasNoTrans, M, q, -0.5 * lambda, w->B, M, 0.5 * q * lambda, w->KX, M);
            memset(w->dXin, 0, (size_t)M * (size_t)q * sizeof(double));
            gpm_kernel_grad(&kx, w->Xin, M, M, q, w->KX, M, w->s, w->dXin, M, grad + nq + 3);
        }
        for (int c = 0; c < q; c++) {
            double *gc = grad + (size_t)c * (size_t)N;
            const double *din = w->dXin + (size_t)c * (size_t)M, *bc = Bk + (size_t)c * (size_t)M;
            int t = 0;
            for (int s = 0; s < S; s++) {
                int a = m->seq_start[s], b = s + 1 < S ? m->seq_start[s + 1] : N;
                for (int r = a; r < b - 1; r++, t++) {
                    gc[r] += din[t];
                    gc[r + 1] += lambda * bc[t];
                }
                gc[a] += lambda * X[(size_t)c * (size_t)ldx + (size_t)a];
            }
        }
        if (m->topo && (rc = gpm_gpdm_llr_prior(m->topo, m->topo_gamma, &m->X, &fv, grad)) < 0) return rc;
        if (m->npairs > 0 && (rc = pair_prior(m, &fv, grad)) < 0) return rc;
        for (int i = 0; i < 7; i++) grad[nq + i] += 1.0;
        for (int i = 0; i < 7; i++)
            if ((m->hold | GPM_GPDM_HOLD_THETA2) & (1u << i)) grad[nq + i] = 0.0; /* held at its value (theta2 always) */
        for (int i = 0; i < np; i++)
            if (!isfinite(grad[i])) return gpm_error(GPM_ENUM, "GPDM: gradient entry %d is not finite", i + 1);
    }
    else {
        if (m->topo && (rc = gpm_gpdm_llr_prior(m->topo, m->topo_gamma, &m->X, &fv, NULL)) < 0) return rc;
        if (m->npairs > 0 && (rc = pair_prior(m, &fv, NULL)) < 0) return rc;
    }
    *f = fv;
    return 0;
}

/* ---- topological (locally-linear reconstruction) prior ---- */

void gpm_gpdm_llr_destroy(gpm_gpdm_llr_t *l)
{
    if (!l) return;
    free(l->off);
    free(l->idx);
    free(l->w);
    memset(l, 0, sizeof *l);
}

int gpm_gpdm_llr_build(const gpm_mat_t *Y, int k, double reg, int npairs, const int (*pairs)[2], gpm_gpdm_llr_t *out)
{
    int N = Y->rows, D = Y->cols, rc = 0;
    memset(out, 0, sizeof *out);
    if (N < 2 || k < 1 || k >= N) return gpm_error(GPM_EUSAGE, "LLR prior: need 1 <= k < N, found k = %d, N = %d", k, N);
    if (!(reg > 0.0) || !isfinite(reg)) return gpm_error(GPM_EUSAGE, "LLR prior: regulariser must be > 0, found %g", reg);
    if (npairs < 0 || (npairs > 0 && !pairs)) return gpm_error(GPM_EUSAGE, "LLR prior: bad constraint pair list");
    for (int p = 0; p < npairs; p++)
        if (pairs[p][0] < 0 || pairs[p][0] >= N || pairs[p][1] < 0 || pairs[p][1] >= N || pairs[p][0] == pairs[p][1])
            return gpm_error(GPM_EUSAGE, "LLR prior: constraint pair %d (%d, %d) is not two distinct rows in [0, %d)", p + 1,
                             pairs[p][0], pairs[p][1], N);
    int *extra = gpm_calloc((size_t)N, sizeof *extra);
    gpm_keyed_t *nb = gpm_malloc((size_t)N, sizeof *nb);
    int *set = gpm_malloc((size_t)N, sizeof *set);
    int *mark = gpm_calloc((size_t)N, sizeof *mark);
    out->off = gpm_calloc((size_t)N + 1, sizeof *out->off);
    double *C = NULL, *rhs = NULL;
    if (!extra || !nb || !set || !mark || !out->off) {
        rc = GPM_ENOMEM;
        goto done;
    }
    for (int p = 0; p < npairs; p++) {
        extra[pairs[p][0]]++;
        extra[pairs[p][1]]++;
    }
    size_t total = 0;
    int maxn = 0;
    for (int i = 0; i < N; i++) {
        int n = k + extra[i] < N - 1 ? k + extra[i] : N - 1; /* an upper bound; duplicates shrink it */
        out->off[i + 1] = out->off[i] + n;
        total += (size_t)n;
        if (n > maxn) maxn = n;
    }
    out->idx = gpm_malloc(total, sizeof *out->idx);
    out->w = gpm_malloc(total, sizeof *out->w);
    C = gpm_malloc((size_t)maxn * (size_t)maxn, sizeof *C);
    rhs = gpm_malloc((size_t)maxn, sizeof *rhs);
    if (!out->idx || !out->w || !C || !rhs) {
        rc = GPM_ENOMEM;
        goto done;
    }
    int pos = 0;
    for (int i = 0; i < N; i++) {
        int m = 0, n = 0;
        for (int j = 0; j < N; j++) {
            if (j == i) continue;
            double s = 0.0;
            for (int d = 0; d < D; d++) {
                double t = GPM_AT(Y, j, d) - GPM_AT(Y, i, d);
                s += t * t;
            }
            nb[m].key = s;
            nb[m++].idx = j;
        }
        qsort(nb, (size_t)m, sizeof *nb, gpm_cmp_keyed);
        for (int t = 0; t < k; t++) {
            set[n++] = nb[t].idx;
            mark[nb[t].idx] = i + 1;
        }
        for (int p = 0; p < npairs; p++) {
            int a = pairs[p][0], b = pairs[p][1], o = a == i ? b : b == i ? a : -1;
            if (o >= 0 && mark[o] != i + 1) {
                set[n++] = o;
                mark[o] = i + 1;
            }
        }
        /* local Gram matrix of the neighbours' offsets, regularised */
        double tr = 0.0;
        for (int b = 0; b < n; b++)
            for (int a = b; a < n; a++) {
                double s = 0.0;
                for (int d = 0; d < D; d++)
                    s += (GPM_AT(Y, set[a], d) - GPM_AT(Y, i, d)) * (GPM_AT(Y, set[b], d) - GPM_AT(Y, i, d));
                C[(size_t)b * (size_t)n + (size_t)a] = s;
                if (a == b) tr += s;
            }
        double r = tr > 0.0 ? reg * tr / n : reg;
        for (int a = 0; a < n; a++) {
            C[(size_t)a * (size_t)n + (size_t)a] += r;
            rhs[a] = 1.0;
        }
        lapack_int info = LAPACKE_dposv_work(LAPACK_COL_MAJOR, 'L', n, 1, C, n, rhs, n);
        double sw = 0.0;
        for (int a = 0; a < n; a++) sw += rhs[a];
        if (info != 0 || !isfinite(sw) || sw == 0.0) {
            rc = gpm_error(GPM_ENUM, "LLR prior: local reconstruction of row %d failed (info=%d)", i, (int)info);
            goto done;
        }
        out->off[i] = pos;
        for (int a = 0; a < n; a++) {
            out->idx[pos] = set[a];
            out->w[pos++] = rhs[a] / sw;
        }
    }
    out->off[N] = pos;
    out->N = N;
done:
    free(extra);
    free(nb);
    free(set);
    free(mark);
    free(C);
    free(rhs);
    if (rc < 0) gpm_gpdm_llr_destroy(out);
    return rc;
}

int gpm_gpdm_llr_prior(const gpm_gpdm_llr_t *l, double gamma, const gpm_mat_t *X, double *f, double *gradX)
{
    if (X->rows != l->N) return gpm_error(GPM_EUSAGE, "LLR prior: built for %d rows, X has %d", l->N, X->rows);
    int N = l->N, q = X->cols;
    double s = 0.0;
    for (int c = 0; c < q; c++) {
        const double *xc = X->data + (size_t)c * (size_t)X->ld;
        double *gc = gradX ? gradX + (size_t)c * (size_t)N : NULL;
        for (int i = 0; i < N; i++) {
            double r = xc[i];
            for (int p = l->off[i]; p < l->off[i + 1]; p++) r -= l->w[p] * xc[l->idx[p]];
            s += r * r;
            if (gc) {
                gc[i] += gamma * r;
                for (int p = l->off[i]; p < l->off[i + 1]; p++) gc[l->idx[p]] -= gamma * l->w[p] * r;
            }
        }
    }
    *f += 0.5 * gamma * s;
    return 0;
}

/* ---- fit ---- */

#define PAST GPM_GPDM_PAST

typedef struct {
    gpm_gpdm_t *m;
    const gpm_gpdm_opts_t *o;
    int nev, nfail, iters, done, k0, log_every, stop_tol, stop_target;
    double t0, last_good, best_f;
    double *best_p;
    /* stopping on held-out frames: on when ho_p is set */
    int ho_iter, ho_wait, stop_holdout, ho_rc;
    double ho_best;
    double *ho_p;
    double past[PAST];
    int np;
} fitctx_t;

static lbfgsfloatval_t fit_evaluate(void *inst, const lbfgsfloatval_t *x, lbfgsfloatval_t *g, const int n,
                                    const lbfgsfloatval_t step)
{
    fitctx_t *c = inst;
    double f;
    c->nev++;
    if (gpm_gpdm_set_params(c->m, x) < 0 || gpm_gpdm_objective(c->m, &f, g) < 0) {
        /* A finite, clearly worse value makes the line search back off without NaN arithmetic. */
        c->nfail++;
        memset(g, 0, (size_t)n * sizeof *g);
        gpm_log(GPM_LOG_DEBUG, "gpdm: evaluation failed at step %g: %s", step, gpm_last_error());
        return c->last_good + 1e3 * (1.0 + fabs(c->last_good));
    }
    c->last_good = f;
    if (f < c->best_f) {
        c->best_f = f;
        memcpy(c->best_p, x, (size_t)n * sizeof *x);
    }
    return f;
}

static int fit_progress(void *inst, const lbfgsfloatval_t *x, const lbfgsfloatval_t *g, const lbfgsfloatval_t fx,
                        const lbfgsfloatval_t xnorm, const lbfgsfloatval_t gnorm, const lbfgsfloatval_t step,
                        int n, int kseg, int ls)
{
    fitctx_t *c = inst;
    const gpm_gpdm_opts_t *o = c->o;
    int k = c->done + kseg; /* iterations over all segments */
    c->iters = k;
    if (o->verbosity >= 2 || (o->verbosity >= 1 && (k % c->log_every == 0 || k == o->iters))) {
        double el = gpm_wall_seconds() - c->t0;
        gpm_log(GPM_LOG_INFO, "gpdm: iteration %d/%d objective %.10g |grad| %.4g elapsed %.2f s ETA %.2f s", k,
                o->iters, fx, gnorm, el, el / (k - c->k0) * (o->iters - k));
    }
    if (fx <= o->f_stop) {
        c->stop_target = 1;
        return 1;
    }
    if (o->tol > 0.0 && k > PAST && c->past[k % PAST] - fx < o->tol * (fabs(fx) > 1.0 ? fabs(fx) : 1.0)) {
        c->stop_tol = 1;
        return 1;
    }
    c->past[k % PAST] = fx;
    if (c->ho_p && k % o->holdout_every == 0) {
        double err[4];
        if ((c->ho_rc = gpm_gpdm_set_params(c->m, x)) < 0 || (c->ho_rc = gpm_gpdm_holdout_errors(c->m, err)) < 0) return 1;
        double sc = log(err[0]) + log(err[1]); /* gpm_gpdm_holdout_score's */
        if (o->verbosity >= 1)
            gpm_log(GPM_LOG_DEBUG, "gpdm: iteration %d held-out score %.6g (reconstruction %.6g, one-step %.6g; per sequence %.6g, %.6g)", k,
                    sc, err[0], err[1], err[2], err[3]);
        if (sc < c->ho_best) {
            c->ho_best = sc;
            c->ho_iter = k;
            c->ho_wait = 0;
            memcpy(c->ho_p, x, (size_t)n * sizeof *x);
        } else if (++c->ho_wait >= o->holdout_patience) {
            c->stop_holdout = 1;
            return 1;
        }
    }
    return 0;
}

static const char *lbfgs_reason(int st)
{
    switch (st) {
    case LBFGS_SUCCESS: return "gradient tolerance reached";
    case LBFGS_ALREADY_MINIMIZED: return "already at a minimum";
    case LBFGSERR_MAXIMUMITERATION: return "iteration limit";
    case LBFGSERR_ROUNDING_ERROR: return "line search: rounding errors";
    case LBFGSERR_MINIMUMSTEP: return "line search: step below minimum";
    case LBFGSERR_MAXIMUMSTEP: return "line search: step above maximum";
    case LBFGSERR_MAXIMUMLINESEARCH: return "line search: too many trials";
    case LBFGSERR_WIDTHTOOSMALL: return "line search: interval too small";
    case LBFGSERR_INCREASEGRADIENT: return "not a descent direction";
    default: return "stopped by the optimiser";
    }
}

void gpm_gpdm_state_destroy(gpm_gpdm_state_t *st)
{
    if (!st) return;
    free(st->p);
    memset(st, 0, sizeof *st);
}

static void fnv(unsigned long long *h, const void *p, size_t n)
{
    const unsigned char *b = p;
    for (size_t i = 0; i < n; i++) *h = (*h ^ b[i]) * 1099511628211ULL;
}

unsigned long long gpm_gpdm_fingerprint(const gpm_gpdm_t *m, const gpm_gpdm_opts_t *o)
{
    unsigned long long h = 14695981039346656037ULL;
    int hdr[10] = {m->N, m->D, m->q, m->nseq, o->memory, o->balanced, (int)o->objective, (int)m->hold, m->approx, m->nind};
    fnv(&h, hdr, sizeof hdr);
    fnv(&h, m->seq_start, (size_t)m->nseq * sizeof *m->seq_start);
    for (int d = 0; d < m->D; d++) fnv(&h, m->Y.data + (size_t)d * (size_t)m->Y.ld, (size_t)m->N * sizeof(double));
    for (int c = 0; c < m->q; c++) fnv(&h, m->X.data + (size_t)c * (size_t)m->X.ld, (size_t)m->N * sizeof(double));
    for (int c = 0; c < m->q && m->nind; c++) {
        fnv(&h, m->U.data + (size_t)c * (size_t)m->U.ld, (size_t)m->nind * sizeof(double));
        fnv(&h, m->Ud.data + (size_t)c * (size_t)m->Ud.ld, (size_t)m->nindd * sizeof(double));
    }
    double v[8] = {m->theta[0], m->theta[1], m->theta[2], m->thetad[0], m->thetad[1], m->thetad[2], m->thetad[3],
                   gpm_gpdm_opts_lambda(o, m->D)};
    fnv(&h, v, sizeof v);
    double t[3] = {o->tol, o->gtol, o->f_stop};
    fnv(&h, t, sizeof t);
    return h;
}

int gpm_gpdm_fit(gpm_gpdm_t *m, const gpm_gpdm_opts_t *o, gpm_gpdm_fit_t *res)
{
    gpm_gpdm_fit_t r;
    int rc = gpm_gpdm_opts_check(o);
    if (rc < 0) return rc;
    if (o->q != m->q) return gpm_error(GPM_EUSAGE, "GPDM: settings ask for %d latent dimensions, the problem has %d", o->q, m->q);
    memset(&r, 0, sizeof r);
    m->lambda = gpm_gpdm_opts_lambda(o, m->D);
    if (o->objective == GPM_GPDM_OBJ_FIXED) {
        memcpy(m->theta, o->theta_fixed, sizeof m->theta);
        memcpy(m->thetad, o->thetad_fixed, sizeof m->thetad);
        m->hold |= GPM_GPDM_HOLD_ALL;
    }
    double t0 = gpm_wall_seconds(), c0 = gpm_cpu_seconds();
    int np = gpm_gpdm_nparams(m);
    unsigned long long fp = o->restart_every > 0 ? gpm_gpdm_fingerprint(m, o) : 0;
    const gpm_gpdm_state_t *rs = o->resume;
    if (rs && (rs->fingerprint != fp || rs->restart_every != o->restart_every || rs->np != np))
        return gpm_error(GPM_EDATA, "GPDM: the checkpoint is of another fit (problem, start, settings or "
                         "--checkpoint-every %d differ)", rs->restart_every);
    lbfgsfloatval_t *x = lbfgs_malloc(np);
    double *g = gpm_malloc((size_t)np, sizeof *g);
    double *best = gpm_malloc((size_t)np, sizeof *best);
    int holdout = o->holdout_every > 0 && o->restart_every == 0 && o->iters > 0;
    double *ho_p = holdout ? gpm_malloc((size_t)np, sizeof *ho_p) : NULL;
    r.holdout_iteration = -1;
    if (!x || !g || !best || (holdout && !ho_p)) {
        rc = x ? GPM_ENOMEM : gpm_error(GPM_ENOMEM, "out of memory for %d L-BFGS parameters", np);
        goto done;
    }
    double f0;
    if (rs) {
        f0 = rs->f_start;
        memcpy(x, rs->p, (size_t)np * sizeof *x);
        if ((rc = gpm_gpdm_set_params(m, x)) < 0) goto done;
    } else {
        if ((rc = gpm_gpdm_objective(m, &f0, g)) < 0) {
            gpm_error_wrap(rc, "GPDM start point");
            goto done;
        }
        gpm_gpdm_get_params(m, x);
    }
    r.f_start = r.f_end = f0;
    r.stop = "no iterations requested";
    if (o->iters > 0) {
        fitctx_t c;
        memset(&c, 0, sizeof c);
        c.m = m;
        c.o = o;
        c.t0 = t0;
        c.last_good = c.best_f = f0;
        c.best_p = best;
        c.np = np;
        c.log_every = o->iters >= 20 ? o->iters / 20 : 1;
        memcpy(best, x, (size_t)np * sizeof *x);
        if (holdout) {
            /* the start is a candidate too */
            if ((rc = gpm_gpdm_holdout_score(m, &c.ho_best)) < 0) goto done;
            c.ho_p = ho_p;
            memcpy(ho_p, x, (size_t)np * sizeof *x);
        }
        if (rs) {
            c.done = c.iters = c.k0 = rs->iterations;
            c.nev = rs->evaluations;
            c.best_f = rs->best_f;
            c.last_good = rs->last_good;
            memcpy(c.past, rs->past, sizeof c.past);
            gpm_log(GPM_LOG_INFO, "gpdm: resuming after iteration %d, objective %.10g", c.done, c.best_f);
        }
        lbfgs_parameter_t lp;
        lbfgs_parameter_init(&lp);
        lp.m = o->memory;
        lp.epsilon = o->gtol;
        int st = LBFGSERR_MAXIMUMITERATION;
        /* One L-BFGS run, or segments of restart_every iterations, each restarted from the best
         * point so far with an empty memory (see gpm_gpdm_state_t for why). */
        while (c.done < o->iters && st == LBFGSERR_MAXIMUMITERATION && !c.stop_target && !c.stop_tol && !c.stop_holdout) {
            int seg = o->restart_every > 0 ? o->restart_every : o->iters;
            lp.max_iterations = seg < o->iters - c.done ? seg : o->iters - c.done;
            memcpy(x, best, (size_t)np * sizeof *x);
            double fx = c.best_f;
            c.iters = c.done;
            st = lbfgs(np, x, &fx, fit_evaluate, fit_progress, &c, &lp);
            c.done = c.iters;
            if (o->restart_every > 0 && o->checkpoint && c.done < o->iters && st == LBFGSERR_MAXIMUMITERATION &&
                !c.stop_target && !c.stop_tol) {
                gpm_gpdm_state_t cs = {fp, o->restart_every, c.done, c.nev, f0, c.best_f, c.last_good, {0}, np, best};
                memcpy(cs.past, c.past, sizeof cs.past);
                if ((rc = o->checkpoint(&cs, o->checkpoint_ctx)) < 0) goto done;
            }
        }
        if (c.ho_rc < 0) {
            rc = gpm_error_wrap(c.ho_rc, "GPDM held-out check at iteration %d", c.iters);
            goto done;
        }
        r.lbfgs_status = st;
        r.iterations = c.iters;
        r.evaluations = c.nev;
        r.stop = c.stop_target    ? "objective target reached"
                 : c.stop_tol     ? "objective tolerance reached"
                 : c.stop_holdout ? "held-out errors stopped improving"
                                  : lbfgs_reason(st);
        if (c.nfail) gpm_log(GPM_LOG_DEBUG, "gpdm: %d failed evaluations were rejected", c.nfail);
        memcpy(x, holdout ? ho_p : best, (size_t)np * sizeof *x);
        if (holdout) {
            r.holdout_iteration = c.ho_iter;
            r.holdout_score = c.ho_best;
        }
        if ((rc = gpm_gpdm_set_params(m, x)) < 0 || (rc = gpm_gpdm_objective(m, &r.f_end, g)) < 0) {
            gpm_error_wrap(rc, "GPDM end point");
            goto done;
        }
    } else if (rs && (rc = gpm_gpdm_objective(m, &r.f_end, g)) < 0) {
        goto done;
    }
    r.gnorm_end = cblas_dnrm2(np, g, 1);
    r.wall_s = gpm_wall_seconds() - t0;
    r.cpu_s = gpm_cpu_seconds() - c0;
    if (o->verbosity >= 1)
        gpm_log(GPM_LOG_INFO, "gpdm: %d iterations, %d evaluations, objective %.10g -> %.10g, |grad| %.4g, %.3f s (CPU %.3f s; %s)",
                r.iterations, r.evaluations, r.f_start, r.f_end, r.gnorm_end, r.wall_s, r.cpu_s, r.stop);
    if (res) *res = r;
done:
    if (x) lbfgs_free(x);
    free(g);
    free(best);
    free(ho_p);
    return rc;
}

/* ---- dynamics rollout ---- */

int gpm_gpdm_rollout(const gpm_gpdm_t *m, const double *x0, int steps, gpm_mat_t *out)
{
    int rc;
    out->data = NULL;
    out->rows = out->cols = out->ld = 0;
    if (steps < 1) return gpm_error(GPM_EUSAGE, "rollout: steps must be >= 1, found %d", steps);
    int M = m->N - m->nseq, q = m->q;
    gpm_mat_t Xin = GPM_MAT_INIT, Xout = GPM_MAT_INIT;
    gpm_gp_t *gp = NULL;
    double *work = NULL, *xt = NULL;
    if ((rc = gpm_mat_init(&Xin, M, q)) < 0 || (rc = gpm_mat_init(&Xout, M, q)) < 0) goto done;
    gather_pairs(m, Xin.data, Xout.data, M);
    gpm_kernel_t kx = {GPM_KERNEL_LIN_RBF, {m->thetad[0], m->thetad[1], m->thetad[2], m->thetad[3]}};
    if ((rc = m->approx ? gpm_gp_init_sparse(&gp, &kx, m->approx, &Xin, &Xout, &m->Ud) : gpm_gp_init(&gp, &kx, &Xin, &Xout)) < 0)
        goto done;
    if ((rc = gpm_mat_init(out, steps, q)) < 0) goto done;
    work = gpm_malloc((size_t)M, sizeof *work);
    xt = gpm_malloc((size_t)q * 2, sizeof *xt);
    if (!work || !xt) {
        rc = GPM_ENOMEM;
        goto done;
    }
    for (int c = 0; c < q; c++) {
        if (!isfinite(x0[c])) {
            rc = gpm_error(GPM_EUSAGE, "rollout: start point is not finite");
            goto done;
        }
        xt[c] = x0[c];
        GPM_AT(out, 0, c) = x0[c];
    }
    for (int t = 1; t < steps; t++) {
        gpm_gp_predict1(gp, xt, 1, xt + q, NULL, work);
        for (int c = 0; c < q; c++) {
            xt[c] = xt[q + c];
            GPM_AT(out, t, c) = xt[c];
        }
    }
done:
    if (rc < 0) gpm_mat_destroy(out);
    gpm_gp_destroy(gp);
    gpm_mat_destroy(&Xin);
    gpm_mat_destroy(&Xout);
    free(work);
    free(xt);
    return rc;
}
